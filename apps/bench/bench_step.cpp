// One time step of the paper's scheme at grid sizes 16x16 .. 256x256, stretch only and with
// bending, split into assembly, factorization and solve, beside a naive baseline in the same
// run: a general sparse LU whose symbolic analysis is redone every step, as the paper's
// implementation (meschach) did. `reuse` 1: conjugate gradients preconditioned by the
// factorization of an earlier step (the default), 0: a factorization every step.
#include <benchmark/benchmark.h>

#include <Eigen/SparseLU>

#include "malha/solver/integrators/paper_scheme.hpp"

namespace {

using namespace malha;

// Eigen's SparseLU, analysed afresh at every factorization.
class ReanalysingLU final : public LinearSolver {
 public:
  LinearSolverKind kind() const override { return LinearSolverKind::eigen_lu; }
  void analyze(const SparseMatrix&) override {}
  FactorStatus factorize(const SparseMatrix& A) override {
    lu_.analyzePattern(A);
    ++analyses_;
    lu_.factorize(A);
    return lu_.info() == Eigen::Success ? FactorStatus::ok : FactorStatus::singular;
  }
  bool solve(const Eigen::MatrixXd& B, Eigen::MatrixXd& X) override {
    X = lu_.solve(B);
    return X.allFinite();
  }

 private:
  Eigen::SparseLU<SparseMatrix> lu_;
};

// An n x n sheet held at two corners.
std::shared_ptr<const Problem> sheet(int n, bool bending) {
  ProblemOptions o;
  GridSpec g;
  g.rows = g.cols = n;
  o.surface = g;
  o.dt = 0.001;  // keeps A positive definite at every size, so every row times the same solver
  if (bending) o.material.constant_beta = 1.0;
  for (long c : {0L, static_cast<long>(n - 1)}) {
    FixedOptions f;
    f.at.m = n - 1;
    f.at.n = c;
    o.fixed.push_back(f);
  }
  return build_problem(o);
}

void run_steps(benchmark::State& state, bool naive) {
  const int n = static_cast<int>(state.range(0));
  const bool bending = state.range(1) != 0;
  const auto kind = static_cast<LinearSolverKind>(state.range(2));
  const bool reuse = state.range(3) != 0;
  const std::shared_ptr<const Problem> p = sheet(n, bending);
  std::unique_ptr<LinearSolver> solver = naive ? std::unique_ptr<LinearSolver>(new ReanalysingLU) : make_linear_solver(kind);
  IntegratorOptions o = p->integrator;
  if (!reuse) o.linear_tolerance = 0;
  PaperScheme st(p, o, std::move(solver));
  State x = p->initial_state();
  for (int k = 0; k < 3; ++k) st.step(x, p->loads.force(x.R));  // loaded state
  const RunStatistics before = st.statistics();
  // Steps go on from each other (a reused factor sees the matrix drift as in a run); every
  // 50 steps the run starts again from the loaded state so it stays in its regime.
  State y = x;
  long taken = 0;
  for (auto _ : state) {
    if (++taken % 50 == 0) y = x;
    st.step(y, p->loads.force(y.R));
    benchmark::DoNotOptimize(y.R.data());
  }
  const RunStatistics& t = st.statistics();
  const double k = static_cast<double>(t.steps - before.steps);
  state.counters["assembly_ms"] = 1e3 * (t.assembly - before.assembly) / k;
  state.counters["factor_ms"] = 1e3 * (t.factorization - before.factorization) / k;
  state.counters["solve_ms"] = 1e3 * (t.solve - before.solve) / k;
  state.counters["assembly_share"] = (t.assembly - before.assembly) / (t.assembly + t.factorization + t.solve - before.assembly - before.factorization - before.solve);
  state.counters["analyses"] = t.symbolic_analyses;
  state.counters["factorizations_per_step"] = static_cast<double>(t.factorizations - before.factorizations) / k;
  state.counters["cg_iterations_per_step"] = static_cast<double>(t.iterations - before.iterations) / k;
  state.counters["dofs"] = static_cast<double>(p->num_dofs());
}

void BM_Step(benchmark::State& state) { run_steps(state, false); }
void BM_Step_NaiveLU(benchmark::State& state) { run_steps(state, true); }

// solver: 0 cholmod-supernodal, 1 cholmod-simplicial, 2 umfpack, 3 eigen-ldlt (LinearSolverKind)
void sizes(benchmark::internal::Benchmark* b) {
  for (int bending : {0, 1})
    for (int n : {16, 32, 64, 128, 256})
      for (int solver : {0, 1, 3})
        for (int reuse : {0, 1}) b->Args({n, bending, solver, reuse});
  b->ArgNames({"n", "bending", "solver", "reuse"})->Unit(benchmark::kMillisecond);
}
void baseline(benchmark::internal::Benchmark* b) {
  for (int bending : {0, 1})
    for (int n : {16, 32, 64, 128, 256}) b->Args({n, bending, 4, 0});
  b->ArgNames({"n", "bending", "solver", "reuse"})->Unit(benchmark::kMillisecond);
}

}  // namespace

BENCHMARK(BM_Step)->Apply(sizes);
BENCHMARK(BM_Step_NaiveLU)->Apply(baseline);
BENCHMARK_MAIN();
