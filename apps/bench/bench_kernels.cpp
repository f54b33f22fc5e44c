// Each evaluation kernel beside the machine's floor, measured in the same run: a copy loop and
// a multiply-add loop over as many points as the surface has, so that each kernel's line reads
// as a multiple of what the memory and the arithmetic allow. Kernels: stretch and bending
// (energy and gradient in one pass, the frozen-normal form), vertex normals, hinge bending on
// the irregular sphere, and one whole scene step of each integrator, at 16^2, 64^2 and 256^2
// (meshes: 10^3 to 10^6 vertices), on 1 and on every thread.
//   build/bench_kernels --benchmark_counters_tabular=true
// bytes_per_eval is what one evaluation must read and write at least: the per-element data,
// the positions and the gradient (a kernel's floor is that over the copy loop's bandwidth).
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "malha/solver/discretization/geometry.hpp"
#include "malha/solver/integrators/dof_map.hpp"
#include "malha/solver/linear/linear_solver.hpp"
#include "malha/solver/parallel.hpp"
#include "malha/solver/simulation.hpp"
#include "malha/topology/mesh_generators.hpp"

namespace {

using namespace malha;

std::shared_ptr<const Problem> sheet(int n, double xi, IntegratorKind kind) {
  ProblemOptions o;
  GridSpec g;
  g.rows = g.cols = n;
  o.surface = g;
  o.material.eta = {100, 100, 100};
  o.material.xi = {xi, xi, xi};
  o.integrator = kind;
  o.time_scheme = kind == IntegratorKind::quasi_newton ? TimeScheme::bdf2 : TimeScheme::backward_euler;
  // The stiff sheet's step for the implicit ones; below the stability limit for the explicit
  // one and the paper's lagged scheme (which diverges at 0.0025).
  const double h = 1.0 / (n - 1);
  o.dt = kind == IntegratorKind::explicit_euler ? 0.2 * h * std::sqrt(1.0 / 100.0) : kind == IntegratorKind::paper ? 0.0005 : 0.0025;
  if (kind == IntegratorKind::explicit_euler && xi > 0) o.dt = std::min(o.dt, 0.2 * h * h / std::sqrt(xi));
  o.step_tolerance = 1e-6;
  for (long c : {0L, static_cast<long>(n - 1)}) {
    FixedOptions f;
    f.at.m = n - 1;
    f.at.n = c;
    o.fixed.push_back(f);
  }
  return build_problem(o);
}

// The rest shape moved by a small deterministic perturbation: every row strained and bent.
Points perturbed(const Points& rest, double scale) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-scale, scale);
  Points R = rest;
  for (Eigen::Index i = 0; i < R.size(); ++i) R.data()[i] += u(rng);
  return R;
}

void set_threads_arg(benchmark::State& state, int arg) {
  set_threads(state.range(arg) == 0 ? available_threads() : 1);
  state.counters["threads"] = threads();
}

void BM_Copy(benchmark::State& state) {
  const auto n = static_cast<Eigen::Index>(state.range(0));
  Points a = Points::Random(n, 3), b(n, 3);
  for (auto _ : state) {
    b = a;
    benchmark::DoNotOptimize(b.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 2 * 24 * n);
}

void BM_MultiplyAdd(benchmark::State& state) {
  const auto n = static_cast<Eigen::Index>(state.range(0));
  Points a = Points::Random(n, 3), b = Points::Random(n, 3);
  for (auto _ : state) {
    b += 1.0000001 * a;
    benchmark::DoNotOptimize(b.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * 3 * 24 * n);
  state.counters["flops"] = benchmark::Counter(static_cast<double>(state.iterations()) * 6.0 * static_cast<double>(n),
                                               benchmark::Counter::kIsRate);
}

void grid_sizes(benchmark::internal::Benchmark* b) {
  for (int n : {16, 64, 256})
    for (int all : {1, 0}) b->Args({n, all});
  b->ArgNames({"n", "one_thread"})->Unit(benchmark::kMicrosecond);
}
void floor_sizes(benchmark::internal::Benchmark* b) {
  for (int n : {16, 64, 256}) b->Args({n * n});
  b->ArgNames({"points"})->Unit(benchmark::kMicrosecond);
}

void BM_Stretch(benchmark::State& state) {
  const auto p = sheet(static_cast<int>(state.range(0)), 0, IntegratorKind::paper);
  set_threads_arg(state, 1);
  const StretchTerm& t = p->elastic->stretch();
  const Points R = perturbed(p->rest, 1e-3);
  Points G = Points::Zero(R.rows(), 3);
  for (auto _ : state) benchmark::DoNotOptimize(t.add_step_energy_and_gradient(R, Points(), G));
  state.counters["rows"] = static_cast<double>(p->elastic->operators().num_rows());
  state.counters["flops"] = benchmark::Counter(t.evaluation_flops() * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  set_threads(0);
}

void BM_Bending(benchmark::State& state) {
  const auto p = sheet(static_cast<int>(state.range(0)), 0.001, IntegratorKind::paper);
  set_threads_arg(state, 1);
  const BendingTerm& t = *p->elastic->bending();
  const Points R = perturbed(p->rest, 1e-3);
  const Points frozen = t.freeze(R);
  Points G = Points::Zero(R.rows(), 3);
  for (auto _ : state) benchmark::DoNotOptimize(t.add_step_energy_and_gradient(R, frozen, G));
  state.counters["flops"] = benchmark::Counter(t.evaluation_flops() * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  set_threads(0);
}

void BM_VertexNormals(benchmark::State& state) {
  const auto p = sheet(static_cast<int>(state.range(0)), 0, IntegratorKind::paper);
  const Points R = perturbed(p->rest, 1e-3);
  const VertexFaces incident = vertex_faces(p->faces, static_cast<std::size_t>(R.rows()));
  for (auto _ : state) benchmark::DoNotOptimize(vertex_normals(p->faces, incident, R).data());
}

// One scene step of each integrator (IntegratorKind: 0 paper, 1 implicit, 2 quasi_newton,
// 3 explicit), bending at xi = 0.001, after a few steps so the sheet is loaded and moving.
void BM_SceneStep(benchmark::State& state) {
  const auto kind = static_cast<IntegratorKind>(state.range(1));
  const auto p = sheet(static_cast<int>(state.range(0)), 0.001, kind);
  set_threads_arg(state, 2);
  Simulation sim(p);
  State x = p->initial_state();
  for (int k = 0; k < 3; ++k) sim.advance(x);
  const RunStatistics before = sim.statistics();
  for (auto _ : state) sim.advance(x);
  const RunStatistics& t = sim.statistics();
  const double k = static_cast<double>(t.steps - before.steps);
  state.counters["iterations_per_step"] = static_cast<double>(t.iterations - before.iterations) / k;
  state.counters["solve_ms"] = 1e3 * (t.solve - before.solve) / k;
  set_threads(0);
}
void step_sizes(benchmark::internal::Benchmark* b) {
  for (int n : {16, 64})
    for (int kind : {3, 0, 2, 1})
      for (int all : {1, 0}) b->Args({n, kind, all});
  b->Args({256, 3, 1})->Args({256, 3, 0});
  b->ArgNames({"n", "integrator", "one_thread"})->Unit(benchmark::kMicrosecond);
}

// One back-substitution with three right-hand sides on the quasi-Newton initial Hessian
// M/h^2 + C/h + S (h of BDF2 at the stiff sheet's dt), the solve every L-BFGS iteration makes.
// factor_entries is the factor's size after CHOLMOD's ordering; bytes_per_solve what reading
// it twice (forward and back) and the right-hand sides moves at least.
void BM_BackSubstitution(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto kind = static_cast<LinearSolverKind>(state.range(1));
  const auto p = sheet(n, 0.001, IntegratorKind::quasi_newton);
  const DofMap dofs(p->fixed);
  SparseMatrix A = p->elastic->rest_stiffness();
  const double h = 2.0 * 0.0025 / 3.0;
  const std::vector<int>& diag = p->elastic->diagonal_index();
  for (std::size_t i = 0; i < diag.size(); ++i)
    A.valuePtr()[diag[i]] += p->mass[static_cast<Eigen::Index>(i)] / (h * h) + p->damping[static_cast<Eigen::Index>(i)] / h;
  EliminatedSystem reduced(A, dofs);
  reduced.reduce(A.valuePtr());
  const std::unique_ptr<LinearSolver> solver = make_linear_solver(kind);
  solver->analyze(reduced.matrix());
  if (solver->factorize(reduced.matrix()) != FactorStatus::ok) state.SkipWithError("not positive definite");
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(reduced.matrix().rows(), 3);
  Eigen::MatrixXd X;
  for (auto _ : state) {
    solver->solve(B, X);
    benchmark::DoNotOptimize(X.data());
  }
  const double entries = solver->factor_entries();
  state.counters["factor_entries"] = entries;
  state.counters["bytes_per_solve"] = 2 * 12 * entries + 2 * 24 * static_cast<double>(B.rows());
  state.counters["flops"] =
      benchmark::Counter(2 * 2 * 3 * entries * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
void solve_sizes(benchmark::internal::Benchmark* b) {
  for (int n : {16, 64, 256})
    for (auto k : {LinearSolverKind::cholmod_simplicial, LinearSolverKind::cholmod_supernodal}) b->Args({n, static_cast<int>(k)});
  b->ArgNames({"n", "solver"})->Unit(benchmark::kMicrosecond);
}

// Hinge bending on the irregular sphere (about 4 (rings + 1)^2 / pi vertices).
void BM_Hinges(benchmark::State& state) {
  ProblemOptions o;
  MeshSurfaceOptions m;
  const int rings = static_cast<int>(std::lround(std::sqrt(3.14159265 * static_cast<double>(state.range(0)) / 4.0))) - 1;
  m.soup = irregular_sphere(rings, 0.5, 1);
  m.file = "irregular_sphere";
  o.surface = std::move(m);
  o.material.xi = {0.001, 0.001, 0.001};
  const auto p = build_problem(o);
  const ElasticTerm& t = *p->elastic->mesh_bending();
  const Points R = perturbed(p->rest, 1e-4);
  const Points frozen = t.freeze(R);
  Points G = Points::Zero(R.rows(), 3);
  for (auto _ : state) benchmark::DoNotOptimize(t.add_step_energy_and_gradient(R, frozen, G));
  state.counters["vertices"] = static_cast<double>(p->num_dofs());
}

}  // namespace

BENCHMARK(BM_Copy)->Apply(floor_sizes);
BENCHMARK(BM_MultiplyAdd)->Apply(floor_sizes);
BENCHMARK(BM_Stretch)->Apply(grid_sizes);
BENCHMARK(BM_Bending)->Apply(grid_sizes);
BENCHMARK(BM_VertexNormals)->Arg(16)->Arg(64)->Arg(256)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SceneStep)->Apply(step_sizes);
BENCHMARK(BM_BackSubstitution)->Apply(solve_sizes);
BENCHMARK(BM_Hinges)->Arg(1000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
