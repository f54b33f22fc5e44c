#include "malha/solver/memory_limit.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "malha/topology/error.hpp"

namespace malha {

namespace {

constexpr double kNone = std::numeric_limits<double>::infinity();

// The first number in a file (a cgroup's limit or usage); none for "max", absent or huge.
double number_in(const std::string& path) {
  std::ifstream in(path);
  std::string word;
  if (!(in >> word) || word == "max") return kNone;
  char* end = nullptr;
  const double v = std::strtod(word.c_str(), &end);
  return end != word.c_str() && v > 0 && v < 1e18 ? v : kNone;
}

// A "Key: N kB" line of a /proc file, in bytes; none when absent. Line by line: other lines
// need not hold numbers (/proc/self/status starts with "Name:").
double proc_kb(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) != 0) continue;
    std::istringstream fields(line.substr(key.size()));
    double kb = 0;
    return fields >> kb ? kb * 1024 : kNone;
  }
  return kNone;
}

// What the process's memory cgroup has left (v2's memory.max, v1's memory.limit_in_bytes,
// less what the group uses), looked up at the group's own path and, inside a container whose
// group is mounted as the root, at the root.
double cgroup_left() {
  std::ifstream in("/proc/self/cgroup");
  std::string line, v2, v1;
  while (std::getline(in, line)) {
    if (line.rfind("0::", 0) == 0) v2 = line.substr(3);
    const auto colon = line.find(':'), second = line.find(':', colon + 1);
    if (colon != std::string::npos && second != std::string::npos) {
      std::stringstream controllers(line.substr(colon + 1, second - colon - 1));
      std::string c;
      while (std::getline(controllers, c, ','))
        if (c == "memory") v1 = line.substr(second + 1);
    }
  }
  double left = kNone;
  auto take = [&](const std::string& dir, const char* max_file, const char* used_file) {
    const double max = number_in(dir + "/" + max_file);
    if (max == kNone) return false;
    const double used = number_in(dir + "/" + used_file);
    left = std::min(left, std::max(0.0, max - (used == kNone ? 0.0 : used)));
    return true;
  };
  if (!v1.empty() && !take("/sys/fs/cgroup/memory" + v1, "memory.limit_in_bytes", "memory.usage_in_bytes"))
    take("/sys/fs/cgroup/memory", "memory.limit_in_bytes", "memory.usage_in_bytes");
  if (!v2.empty() && !take("/sys/fs/cgroup" + v2, "memory.max", "memory.current")) take("/sys/fs/cgroup", "memory.max", "memory.current");
  return left;
}

// The address space the process may still map: its RLIMIT_AS less what it maps now.
double address_space_left() {
  rlimit r{};
  if (getrlimit(RLIMIT_AS, &r) != 0 || r.rlim_cur == RLIM_INFINITY) return kNone;
  const double mapped = proc_kb("/proc/self/status", "VmSize:");
  return std::max(0.0, static_cast<double>(r.rlim_cur) - (mapped == kNone ? 0.0 : mapped));
}

}  // namespace

double memory_limit() {
  if (const char* env = std::getenv("MALHA_MAX_MEMORY_BYTES")) {
    char* end = nullptr;
    const double v = std::strtod(env, &end);
    if (end == env || *end != '\0' || !(v > 0))
      throw Error("MALHA_MAX_MEMORY_BYTES: " + quote_token(env) + " is not a positive number");
    return v;
  }
  return std::min({proc_kb("/proc/meminfo", "MemAvailable:"), cgroup_left(), address_space_left()});
}

}  // namespace malha
