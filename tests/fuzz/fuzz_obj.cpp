// libFuzzer harness: any bytes as an OBJ file. The reader must answer with a soup or an
// InputError, and a soup it accepts must build or be refused with an Error, never crash.
#include <cstdint>
#include <string>

#include "malha/io/mesh_io.hpp"
#include "malha/topology/surface.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const malha::PolygonSoup soup = malha::io::parse_obj(text, "fuzz.obj");
    malha::BuildOptions weld;
    weld.weld_tolerance = -1.0;
    (void)malha::build_surface(soup, weld);
  } catch (const malha::Error&) {
  }
  return 0;
}
