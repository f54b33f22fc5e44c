#pragma once
// The shortest decimal text that reads back to the same double (std::to_chars), for the mesh
// frames a run writes by the hundred: snprintf's "%.17g" took 7% of an explicit 64^2 run and
// wrote up to 17 digits where fewer read back the same.
#include <charconv>
#include <string>

namespace malha::io {

inline void append_number(std::string& out, double x) {
  char buf[32];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}

}  // namespace malha::io
