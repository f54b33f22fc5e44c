#pragma once
// Malha's small exception family. Every bad input ends in one of these, never a crash.
#include <stdexcept>
#include <string>

namespace malha {

/// Base of all errors Malha reports for bad input or impossible requests.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A mesh whose connectivity Malha cannot represent or was asked to refuse
/// (non-orientable, empty, indices out of range).
class TopologyError : public Error {
 public:
  using Error::Error;
};

/// Malformed input text: the message is always `FILE:LINE: what is wrong`
/// (LINE is omitted when the problem is the file as a whole, e.g. it cannot be opened).
class InputError : public Error {
 public:
  InputError(const std::string& file, long line, const std::string& what)
      : Error(line > 0 ? file + ":" + std::to_string(line) + ": " + what : file + ": " + what),
        file_(file),
        line_(line) {}
  const std::string& file() const { return file_; }
  long line() const { return line_; }

 private:
  std::string file_;
  long line_;
};

}  // namespace malha
