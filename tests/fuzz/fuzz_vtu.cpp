// libFuzzer harness: any bytes as a .vtu frame, read as `malha view`, `render` and `export` read
// a run written only as VTU. The reader must answer with a surface or an InputError, never read
// past the file, inflate past a block or allocate what an edited count claims.
#include <cstdint>
#include <string>

#include "malha/io/vtu_reader.hpp"
#include "malha/topology/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const malha::PolygonSoup s = malha::io::parse_vtu_surface(std::string(reinterpret_cast<const char*>(data), size), "fuzz.vtu");
    for (const std::uint32_t v : s.face_vertices)
      if (v >= static_cast<std::uint64_t>(s.positions.rows())) __builtin_trap();  // the reader promised in-range indices
  } catch (const malha::InputError&) {
  }
  return 0;
}
