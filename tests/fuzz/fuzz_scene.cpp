// libFuzzer harness: any bytes as a scene file. The reader must answer with a scene or an
// InputError, and a scene it accepts must build a problem or be refused with an Error. Mesh
// files a scene names resolve beside a directory that does not exist, so none is read.
#include <cstdint>
#include <string>

#include "malha/io/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const malha::io::Scene scene = malha::io::parse_scene(text, "/nonexistent-malha-fuzz/scene.json");
    // Only small problems without obstacles: the fuzzer looks for crashes, not for scenes that
    // take memory or time (a 64 x 64 grid with bending takes 7 s to build under ASan, and its
    // mutants would then be most of what a 10 s run tries).
    const auto* g = std::get_if<malha::GridSpec>(&scene.problem.surface);
    if (g && g->rows * g->cols <= 1024 && scene.problem.obstacles.empty()) (void)malha::io::build_problem(scene);
  } catch (const malha::Error&) {
  }
  return 0;
}
