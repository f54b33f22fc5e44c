// One time step of the paper's scheme at grid sizes 16x16 .. 256x256, stretch only and with
// bending, split into assembly, factorization and solve, beside a naive baseline in the same
// run: a general sparse LU whose symbolic analysis is redone every step, as the paper's
// implementation (meschach) did.
#include <benchmark/benchmark.h>

#include <Eigen/SparseLU>

#include "apps/malha/scene_setup.hpp"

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

app::SimulationSetup sheet(int n, bool bending) {
  const std::string last = std::to_string(n - 1);
  // A small dt keeps A positive definite at every size, so every row times the same solver.
  return app::build_simulation(io::parse_scene(
      R"({"surface": {"kind": "plane", "rows": )" + std::to_string(n) + R"(, "cols": )" + std::to_string(n) +
          R"(}, "dt": 0.001, "material": {"eta": 0.3)" + (bending ? R"(, "constant_beta": 1.0)" : "") +
          R"(}, "fixed": [{"node": [)" + last + R"(, 0]}, {"node": [)" + last + ", " + last + "]}]}",
      "bench"));
}

void run_steps(benchmark::State& state, bool naive) {
  const int n = static_cast<int>(state.range(0));
  const bool bending = state.range(1) != 0;
  const auto kind = static_cast<LinearSolverKind>(state.range(2));
  const app::SimulationSetup s = sheet(n, bending);
  std::unique_ptr<LinearSolver> solver = naive ? std::unique_ptr<LinearSolver>(new ReanalysingLU) : make_linear_solver(kind);
  SemiImplicitStepper st(*s.model, s.mass, s.damping, s.fixed, s.options, std::move(solver));
  State x{s.rest, Points::Zero(s.rest.rows(), 3), 0.0};
  for (int k = 0; k < 3; ++k) st.step(x, s.forces.evaluate(x.R, s.mass, s.faces));  // loaded state
  const StepTimings before = st.timings();
  for (auto _ : state) {
    State y = x;
    st.step(y, s.forces.evaluate(y.R, s.mass, s.faces));
    benchmark::DoNotOptimize(y.R.data());
  }
  const StepTimings& t = st.timings();
  const double k = static_cast<double>(t.steps - before.steps);
  state.counters["assembly_ms"] = 1e3 * (t.assembly - before.assembly) / k;
  state.counters["factor_ms"] = 1e3 * (t.factorization - before.factorization) / k;
  state.counters["solve_ms"] = 1e3 * (t.solve - before.solve) / k;
  state.counters["assembly_share"] = (t.assembly - before.assembly) / (t.assembly + t.factorization + t.solve - before.assembly - before.factorization - before.solve);
  state.counters["analyses"] = st.symbolic_analyses();
  state.counters["dofs"] = static_cast<double>(s.mesh.num_vertices());
}

void BM_Step(benchmark::State& state) { run_steps(state, false); }
void BM_Step_NaiveLU(benchmark::State& state) { run_steps(state, true); }

// solver: 0 cholmod-supernodal, 1 cholmod-simplicial, 2 umfpack, 3 eigen-ldlt (LinearSolverKind)
void sizes(benchmark::internal::Benchmark* b) {
  for (int bending : {0, 1})
    for (int n : {16, 32, 64, 128, 256})
      for (int solver : {0, 1, 3}) b->Args({n, bending, solver});
  b->ArgNames({"n", "bending", "solver"})->Unit(benchmark::kMillisecond);
}
void baseline(benchmark::internal::Benchmark* b) {
  for (int bending : {0, 1})
    for (int n : {16, 32, 64, 128, 256}) b->Args({n, bending, 4});
  b->ArgNames({"n", "bending", "solver"})->Unit(benchmark::kMillisecond);
}

}  // namespace

BENCHMARK(BM_Step)->Apply(sizes);
BENCHMARK(BM_Step_NaiveLU)->Apply(baseline);
BENCHMARK_MAIN();
