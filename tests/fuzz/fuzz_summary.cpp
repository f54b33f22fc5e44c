// libFuzzer harness: any bytes as a run's summary.json. `malha view`, `render` and `export`
// read a run directory through read_run(): it must answer with the run or an Error, never read
// past an edited field or allocate for a forged frame count. The directory holds five frames of
// a small sheet in OBJ and OFF, so that summaries which name them get past the file checks.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "apps/malha/run_reader.hpp"
#include "malha/io/mesh_io.hpp"
#include "malha/topology/mesh_generators.hpp"

namespace {

std::string run_directory() {
  static const std::string dir = [] {
    const auto d = std::filesystem::temp_directory_path() / ("malha-fuzz-summary-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    malha::GridSpec spec;
    spec.rows = spec.cols = 4;
    const malha::PolygonSoup sheet = malha::exported_grid(spec, false).soup;
    for (int k = 0; k < 5; ++k)
      for (const char* ext : {"obj", "off"}) {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%05d.%s", k, ext);
        malha::io::write_mesh((d / name).string(), sheet);
      }
    return d.string();
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string dir = run_directory();
  {
    std::ofstream f(dir + "/summary.json", std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const malha::app::RunFrames run = malha::app::read_run(dir);
    for (long k = 0; k < run.frames; ++k) (void)run.frame_path(k);
  } catch (const malha::Error&) {
  }
  return 0;
}
