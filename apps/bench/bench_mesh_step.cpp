// One time step on imported closed meshes of 10^3 to 10^6 vertices (the irregular sphere of
// malha generate, valences 3 to 11+), stretch only, with hinge bending and with the energy
// form on second differences (the default, Morley's shared edge slopes), for the paper's
// scheme, the quasi-Newton integrator and the explicit one, split into assembly, factorization
// and solve. The sphere is inflated by a pressure and hung from its top vertex, and taken a few
// steps into the run before timing so that every step sees a loaded, moving surface.
//   build/bench_mesh_step --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>

#include "malha/solver/simulation.hpp"
#include "malha/topology/mesh_generators.hpp"

namespace {

using namespace malha;

// Rings of the irregular sphere for about `vertices` vertices (it has about 4 (rings + 1)^2 / pi).
int rings_for(long vertices) { return static_cast<int>(std::lround(std::sqrt(3.14159265 * static_cast<double>(vertices) / 4.0))) - 1; }

// bending: 0 none, 1 hinges, 2 the energy form on second differences.
std::shared_ptr<const Problem> sphere(long vertices, int bending, IntegratorKind kind) {
  ProblemOptions o;
  MeshSurfaceOptions m;
  m.soup = irregular_sphere(rings_for(vertices), 0.5, 1);
  m.file = "irregular_sphere";
  o.surface = std::move(m);
  o.material.eta = {1.0, 1.0, 1.0};
  o.material.density = 0.05;
  o.material.damping = 0.2;
  if (bending) o.material.xi = {0.001, 0.001, 0.001};
  if (bending == 1) o.material.bending = BendingForm::hinges;
  o.pressure = 0.5;
  FixedOptions top;
  top.at.by = NodeRef::By::nearest;
  top.at.near = {0, 0.5, 0};
  o.fixed.push_back(top);
  o.integrator = kind;
  // Every integrator at a step it is stable with: the paper's scheme and the explicit one at
  // a tenth of the edge's wave-crossing time h sqrt(density / eta) (the explicit scheme fails
  // from about 0.2 of it here); the explicit one with bending also at 0.01 h^2 sqrt(density /
  // xi), below its bending limit (measured between 5e-4 and 1e-3 s at 10^3 vertices, between
  // 3e-5 and 6e-5 s at 10^4; h here is the nominal edge, the irregular mesh has shorter ones);
  // the quasi-Newton one at the scenes' 5 ms.
  const double h = std::sqrt(8 * 3.14159265 * 0.25 / (std::sqrt(3.0) * static_cast<double>(vertices)));
  o.dt = 0.1 * h * std::sqrt(o.material.density / o.material.eta[0]);
  if (kind == IntegratorKind::explicit_euler && bending) o.dt = std::min(o.dt, 0.01 * h * h * std::sqrt(o.material.density / o.material.xi[0]));
  // The energy form's stiffest mode is stiffer on an irregular mesh (short edges, a stencil
  // of about 12 nodes): half that.
  if (kind == IntegratorKind::explicit_euler && bending == 2) o.dt *= 0.5;
  if (kind == IntegratorKind::quasi_newton) o.dt = 0.005;
  return build_problem(o);
}

void BM_MeshStep(benchmark::State& state) {
  const long vertices = state.range(0);
  const int bending = static_cast<int>(state.range(1));
  const auto kind = static_cast<IntegratorKind>(state.range(2));
  const std::shared_ptr<const Problem> p = sphere(vertices, bending, kind);
  Simulation sim(p);
  State x = p->initial_state();
  for (int k = 0; k < 3; ++k) sim.advance(x);
  const RunStatistics before = sim.statistics();
  for (auto _ : state) {
    sim.advance(x);
    benchmark::DoNotOptimize(x.R.data());
  }
  const RunStatistics& t = sim.statistics();
  const double k = static_cast<double>(t.steps - before.steps);
  state.counters["vertices"] = static_cast<double>(p->num_dofs());
  state.counters["assembly_ms"] = 1e3 * (t.assembly - before.assembly) / k;
  state.counters["factor_ms"] = 1e3 * (t.factorization - before.factorization) / k;
  state.counters["solve_ms"] = 1e3 * (t.solve - before.solve) / k;
  state.counters["factorizations_per_step"] = static_cast<double>(t.factorizations - before.factorizations) / k;
  state.counters["iterations_per_step"] = static_cast<double>(t.iterations - before.iterations) / k;
  state.counters["dt_ms"] = 1e3 * p->integrator.dt;
}

// integrator: IntegratorKind (0 paper, 1 implicit, 2 quasi_newton, 3 explicit).
void sizes(benchmark::internal::Benchmark* b) {
  for (long v : {1000L, 10000L, 100000L, 1000000L})
    for (int bending : {0, 1, 2})
      for (int kind : {static_cast<int>(IntegratorKind::paper), static_cast<int>(IntegratorKind::quasi_newton),
                       static_cast<int>(IntegratorKind::explicit_euler)})
        b->Args({v, bending, kind});
  b->ArgNames({"vertices", "bending", "integrator"})->Unit(benchmark::kMillisecond)->MinTime(1.0);
}

}  // namespace

BENCHMARK(BM_MeshStep)->Apply(sizes);
BENCHMARK_MAIN();
