#include "malha/io/csv_log.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "malha/io/mesh_io.hpp"

namespace malha::io {

CsvLog::CsvLog(std::string path, const std::string& header, long resumed_step, const std::function<bool(long)>& keep)
    : path_(std::move(path)) {
  std::string text = header;
  std::error_code ec;
  if (resumed_step >= 0 && std::filesystem::exists(path_, ec)) {  // a run from before the log existed has none
    std::istringstream earlier(io::read_file(path_));
    std::string line;
    std::getline(earlier, line);  // the header
    const auto cells = [](const std::string& l) { return std::count(l.begin(), l.end(), ','); };
    const auto columns = cells(header);
    while (std::getline(earlier, line)) {
      // Only whole rows: a row a killed run cut short has fewer cells.
      if (line.empty() || cells(line) != columns) continue;
      const long step = std::strtol(line.c_str(), nullptr, 10);
      if (step <= resumed_step && keep(step)) text += line + "\n";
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

}  // namespace malha::io
