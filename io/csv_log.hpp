#pragma once
// A CSV file a run appends to a row at a time (energy.csv per frame, steps.csv per step), that
// a resumed run continues: it keeps the earlier rows a resumed run would have written itself.
#include <functional>
#include <string>

namespace malha::io {

class CsvLog {
 public:
  /// Writes `header` (one line, with its newline) to a fresh file. Resuming after
  /// `resumed_step` >= 0, keeps the rows of the earlier file whose step (first column) is at
  /// most resumed_step and that `keep` accepts (rows written after the checkpoint, by a run
  /// killed past it, come again).
  CsvLog(std::string path, const std::string& header, long resumed_step, const std::function<bool(long)>& keep);
  /// Buffers one row (with its newline); flush() appends what is buffered.
  void add(const std::string& row);
  void flush();

 private:
  std::string path_, pending_;
};

}  // namespace malha::io
