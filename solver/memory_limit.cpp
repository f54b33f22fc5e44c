#include "malha/solver/memory_limit.hpp"

#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>

#include "malha/topology/error.hpp"

namespace malha {

double memory_limit() {
  if (const char* env = std::getenv("MALHA_MAX_MEMORY_BYTES")) {
    char* end = nullptr;
    const double v = std::strtod(env, &end);
    if (end == env || *end != '\0' || !(v > 0))
      throw Error("MALHA_MAX_MEMORY_BYTES: " + quote_token(env) + " is not a positive number");
    return v;
  }
  std::ifstream meminfo("/proc/meminfo");
  std::string key, unit;
  double kb = 0;
  while (meminfo >> key >> kb >> unit)
    if (key == "MemAvailable:") return kb * 1024;
  return std::numeric_limits<double>::infinity();
}

}  // namespace malha
