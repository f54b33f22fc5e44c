// A deforming sheet against sphere obstacles of 10^3 .. 10^6 samples, in contact and away
// from it. The cost of collision per step should follow the contact region, not the sample
// count; away from contact it should be a minor part of a step.
#include <benchmark/benchmark.h>

#include <cmath>

#include "malha/solver/simulation.hpp"

namespace {

using namespace malha;

void BM_CollisionStep(benchmark::State& state) {
  const double samples = static_cast<double>(state.range(0));
  const bool contact = state.range(1) != 0;
  const double radius = 0.3, spacing = std::sqrt(4 * 3.14159265358979 * radius * radius / samples);
  // The sheet rests on the sphere (contact) or hangs 2 m above it.
  ProblemOptions o;
  GridSpec g;
  g.rows = g.cols = 17;
  o.surface = g;
  o.material.density = 0.02;
  o.material.damping = 0.2;
  o.dt = 0.005;
  for (long c : {0L, 16L}) {
    FixedOptions f;
    f.at.m = f.at.n = c;
    o.fixed.push_back(f);
  }
  ObstacleOptions sphere;
  sphere.shape = ObstacleShape::sphere;
  sphere.center = {0, contact ? -0.35 : -2.5, 0};
  sphere.radius = radius;
  sphere.contact.epsilon = 0.03;
  sphere.spacing = spacing;
  o.obstacles.push_back(sphere);
  Simulation sim(build_problem(o));
  const Problem& s = sim.problem();
  State x = s.initial_state();
  for (int k = 0; k < 200; ++k) sim.advance(x);  // settle onto the sphere
  const double c0 = sim.collision_seconds();
  const RunStatistics t0 = sim.statistics();
  const long sub0 = sim.extra_substeps();
  long steps = 0;
  for (auto _ : state) {
    sim.advance(x);
    ++steps;
  }
  const RunStatistics& t1 = sim.statistics();
  const double elastic = t1.assembly + t1.factorization + t1.solve - t0.assembly - t0.factorization - t0.solve;
  const double collision = sim.collision_seconds() - c0;
  state.counters["samples"] = static_cast<double>(sim.collisions().obstacles()[0].num_input_samples());
  state.counters["kept"] = static_cast<double>(sim.collisions().obstacles()[0].num_samples());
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
