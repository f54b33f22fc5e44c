#include "apps/malha/csv_log.hpp"

#include <cstdlib>
#include <sstream>

#include "io/mesh_io.hpp"

namespace malha::app {

CsvLog::CsvLog(std::string path, const std::string& header, long resumed_step, const std::function<bool(long)>& keep)
    : path_(std::move(path)) {
  std::string text = header;
  if (resumed_step >= 0) {
    std::istringstream earlier(io::read_file(path_));
    std::string line;
    std::getline(earlier, line);  // the header
    while (std::getline(earlier, line)) {
      const long step = std::strtol(line.c_str(), nullptr, 10);
      if (!line.empty() && step <= resumed_step && keep(step)) text += line + "\n";
    }
  }
  io::write_file_atomically(path_, text);
}

void CsvLog::add(const std::string& row) { pending_ += row; }

void CsvLog::flush() {
  if (pending_.empty()) return;
  io::append_to_file(path_, pending_);
  pending_.clear();
}

}  // namespace malha::app
