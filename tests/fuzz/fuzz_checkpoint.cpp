// libFuzzer harness: any bytes as a checkpoint. The reader must answer with a checkpoint or an
// InputError; one it accepts is resumed as `malha simulate --resume` does (its scene built, its
// state fitted to the surface, a simulation restored from its counters and history) and
// stepped once, which must succeed or end in an Error, never read past an edited field.
#include <cstdint>
#include <string>

#include "malha/io/checkpoint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const malha::io::Checkpoint c = malha::io::parse_checkpoint(text, "/nonexistent-malha-fuzz/checkpoint.json");
    malha::io::Scene scene = malha::io::parse_scene(c.scene_text, "/nonexistent-malha-fuzz/scene.json");
    // Small problems without obstacles, as in fuzz_scene.
    const auto* g = std::get_if<malha::GridSpec>(&scene.problem.surface);
    if (!g || g->rows * g->cols > 1024 || !scene.problem.obstacles.empty()) return 0;
    scene.auto_integrator.reset();
    scene.problem.dt = c.dt;
    const auto problem = malha::io::build_problem(scene);
    if (c.state.R.rows() != static_cast<Eigen::Index>(problem->num_dofs())) return 0;  // SceneRun refuses it
    malha::IntegratorOptions integrator = problem->integrator;
    if (c.simulation.statistics.fallback_step >= 0) integrator.solver = c.simulation.statistics.active_solver;
    malha::Simulation sim(problem, integrator);
    sim.restore(c.simulation);
    malha::State s = c.state;
    sim.advance(s);
  } catch (const malha::Error&) {
  }
  return 0;
}
