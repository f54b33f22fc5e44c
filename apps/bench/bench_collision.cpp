// A deforming sheet against sphere obstacles of 10^3 .. 10^6 samples, in contact and away
// from it. The cost of collision per step should follow the contact region, not the sample
// count; away from contact it should be a minor part of a step.
#include <benchmark/benchmark.h>

#include <cmath>

#include "apps/malha/scene_setup.hpp"

namespace {

using namespace malha;

void BM_CollisionStep(benchmark::State& state) {
  const double samples = static_cast<double>(state.range(0));
  const bool contact = state.range(1) != 0;
  const double radius = 0.3, spacing = std::sqrt(4 * 3.14159265358979 * radius * radius / samples);
  // The sheet rests on the sphere (contact) or hangs 2 m above it.
  const std::string y = contact ? "-0.35" : "-2.5";
  const app::SimulationSetup s = app::build_simulation(io::parse_scene(
      R"({"surface": {"kind": "plane", "rows": 17, "cols": 17},
          "material": {"density": 0.02, "damping": 0.2}, "dt": 0.005,
          "fixed": [{"node": [0, 0]}, {"node": [16, 16]}],
          "obstacles": [{"kind": "sphere", "center": [0, )" + y + R"(, 0], "radius": 0.3, "epsilon": 0.03,
                         "spacing": )" + std::to_string(spacing) + "}]}",
      "bench"));
  Simulation sim = app::make_simulation(s);
  State x = app::initial_state(s);
  for (int k = 0; k < 200; ++k) sim.advance(x);  // settle onto the sphere
  const double c0 = sim.collision_seconds();
  const StepTimings t0 = sim.stepper().timings();
  const long sub0 = sim.extra_substeps();
  long steps = 0;
  for (auto _ : state) {
    sim.advance(x);
    ++steps;
  }
  const StepTimings& t1 = sim.stepper().timings();
  const double elastic = t1.assembly + t1.factorization + t1.solve - t0.assembly - t0.factorization - t0.solve;
  const double collision = sim.collision_seconds() - c0;
  state.counters["samples"] = static_cast<double>(s.collisions.obstacles()[0].num_input_samples());
  state.counters["kept"] = static_cast<double>(s.collisions.obstacles()[0].num_samples());
  state.counters["collision_ms_per_step"] = 1e3 * collision / static_cast<double>(steps);
  state.counters["collision_share"] = collision / (collision + elastic);
  state.counters["substeps_per_step"] = 1.0 + static_cast<double>(sim.extra_substeps() - sub0) / static_cast<double>(steps);
}

}  // namespace

BENCHMARK(BM_CollisionStep)
    ->ArgsProduct({{1000, 10000, 100000, 1000000}, {1, 0}})
    ->ArgNames({"samples", "contact"})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
