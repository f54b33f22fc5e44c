// The paper's time stepping with fixed points: exactness of elimination, the row method's
// predicted drift, closed seams, symmetry, energy decay, convergence, and solver agreement.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "malha/solver/discretization/geometry.hpp"
#include "malha/solver/integrators/paper_scheme.hpp"
#include "tests/solver/problems.hpp"

namespace malha {
namespace {

using ProblemPtr = std::shared_ptr<const Problem>;

ProblemPtr setup(const std::string& json) { return testing::problem_from_json(json); }

State initial(const ProblemPtr& s) { return State{s->rest, Points::Zero(s->rest.rows(), 3), 0.0}; }

void run(const ProblemPtr& s, PaperScheme& st, State& x, int steps) {
  for (int k = 0; k < steps; ++k) st.step(x, s->loads.force(x.R));
}

const char* kSheet = R"({
  "surface": {"kind": "plane", "rows": 9, "cols": 9},
  "fixed": [{"node": [8, 0]}, {"node": [8, 8]}], "steps": 40 })";

TEST(PaperScheme, EliminationHoldsFixedPointsExactly) {
  const ProblemPtr s = setup(kSheet);
  PaperScheme st(s, s->integrator);
  State x = initial(s);
  for (int k = 0; k < 40; ++k) {
    run(s, st, x, 1);
    for (const FixedPoint& p : s->fixed.points()) ASSERT_EQ(x.R.row(p.dof), s->rest.row(p.dof)) << "step " << k;
  }
  EXPECT_GT((x.R - s->rest).cwiseAbs().maxCoeff(), 0.1) << "the free nodes fell";
  EXPECT_EQ(st.statistics().symbolic_analyses, 1);
}

TEST(PaperScheme, PaperRowMethodLagsItsPathExactlyAsPredicted) {
  // One corner is lifted along a path, the other held. Row i, in displacement form:
  // (K_ii + L_i)(r_i - r_i,t) = L_i (target - r_i,t) with L_i = m/dt^2 + c/(2 dt): the lifted
  // corner follows its path, lagging by K_ii / (K_ii + L_i) of each step's motion; the held one
  // stays exactly.
  const ProblemPtr s = setup(R"({"surface": {"kind": "plane", "rows": 9, "cols": 9},
    "fixed": [{"node": [8, 0], "path": [[0, 0, 0, 0], [0.6, 0, 0.3, 0]]}, {"node": [8, 8]}]})");
  IntegratorOptions o = s->integrator;
  o.constraints = ConstraintMethod::paper_rows;
  o.solver = LinearSolverKind::umfpack;
  PaperScheme st(s, o);
  State x = initial(s);
  const double dt = o.dt;
  double worst_lag = 0;
  for (int k = 0; k < 20; ++k) {
    double step_lag = 0;
    const SparseMatrix K = s->elastic->stiffness(x.R);
    const Points before = x.R;
    run(s, st, x, 1);
    for (const FixedPoint& p : s->fixed.points()) {
      const double kii = K.coeff(p.dof, p.dof);
      const double L = s->mass[p.dof] / (dt * dt) + s->damping[p.dof] / (2 * dt);
      const Eigen::RowVector3d target = p.path.at(x.t), from = before.row(p.dof);
      const Eigen::RowVector3d predicted = from + L / (kii + L) * (target - from);
      EXPECT_LT((x.R.row(p.dof) - predicted).norm(), 1e-12 * (1 + target.norm()));
      if (!p.path.moves()) {
        EXPECT_EQ(x.R.row(p.dof), target) << "a fixed target is held exactly";
      }
      step_lag = std::max(step_lag, (x.R.row(p.dof) - target).norm());
    }
    // The summary's drift figure measures the same thing.
    EXPECT_DOUBLE_EQ(s->fixed.max_drift(x.R, x.t), step_lag);
    worst_lag = std::max(worst_lag, step_lag);
  }
  EXPECT_GT(worst_lag, 1e-6) << "the kept diagonal lets the moving corner lag";
}

TEST(PaperScheme, PaperRowMethodDoesNotDependOnWhereTheOriginIs) {
  // Read literally for the position, the rows drift toward the origin: the same sheet 100 m
  // away diverged in 4 steps. In displacement form it is the same run, shifted.
  auto at = [](double x0) {
    // The fixed corners held 100 m along x by a one-keyframe path, the sheet moved with them.
    const std::string offset = "[[0, " + std::to_string(x0) + ", 0, 0]]";
    const ProblemPtr s = setup(R"({"surface": {"kind": "plane", "rows": 9, "cols": 9}, "constraints": "paper_rows",
      "fixed": [{"node": [8, 0], "path": )" + offset + R"(}, {"node": [8, 8], "path": )" + offset + "}]}");
    PaperScheme st(s, s->integrator);
    State x = s->initial_state();
    for (Eigen::Index i = 0; i < x.R.rows(); ++i)
      if (!s->fixed.is_fixed(static_cast<std::uint32_t>(i))) x.R(i, 0) += x0;
    for (int k = 0; k < 40; ++k) st.step(x, s->loads.force(x.R));
    x.R.col(0).array() -= x0;
    return x.R;
  };
  const Points here = at(0), far = at(100);
  EXPECT_GT((here - initial(setup(kSheet)).R).cwiseAbs().maxCoeff(), 0.1) << "the sheet fell";
  EXPECT_LT((here - far).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(PaperScheme, PrescribedPathIsFollowedExactly) {
  const ProblemPtr s = setup(R"({
    "surface": {"kind": "plane", "rows": 7, "cols": 7},
    "fixed": [{"node": [6, 0], "path": [[0, 0, 0, 0], [0.3, 0, 0.2, 0]]}, {"node": [6, 6]}] })");
  PaperScheme st(s, s->integrator);
  State x = initial(s);
  run(s, st, x, 5);  // t = 0.15: half way up
  const FixedPoint& p = s->fixed.points()[0];
  EXPECT_EQ(x.R.row(p.dof), p.path.at(x.t));
  EXPECT_NEAR(x.R(p.dof, 1) - s->rest(p.dof, 1), 0.1, 1e-12);
}

struct SeamCase {
  const char* kind;
  const char* fixed;
};

class ClosedSurfaces : public ::testing::TestWithParam<SeamCase> {};

TEST_P(ClosedSurfaces, WeldedStaysClosedUnweldedOpens) {
  const SeamCase c = GetParam();
  auto scene = [&](const char* seams) {
    return std::string(R"({"surface": {"kind": ")") + c.kind + R"(", "rows": 9, "cols": 12, "seams": ")" + seams +
           R"("}, "fixed": [{"node": )" + c.fixed + "}]}";
  };
  const ProblemPtr w = setup(scene("welded"));
  const ProblemPtr t = setup(scene("terzopoulos"));
  EXPECT_TRUE(w->seam_pairs.empty());
  EXPECT_FALSE(t->seam_pairs.empty());
  PaperScheme sw(w, w->integrator);
  PaperScheme stz(t, t->integrator);
  State xw = initial(w), xt = initial(t);
  for (int k = 0; k < 60; ++k) {
    run(w, sw, xw, 1);
    run(t, stz, xt, 1);
  }
  // Welded, the seam's nodes are one DOF: the grid's columns N and 0 (and a sphere's pole row)
  // name the same vertex, and the first differences across the seam reach it, so the closed
  // surface has no boundary and no seam pair to open.
  const GridSurface& g = *w->grid;
  for (int m = 0; m < g.node_rows; ++m) ASSERT_EQ(g.vertex(m, g.node_cols - 1), g.vertex(m, 0)) << "row " << m;
  EXPECT_TRUE(w->seam_pairs.empty());
  const bool sphere = std::string(c.kind) == "sphere";
  EXPECT_EQ(w->mesh.boundary_loops().size(), sphere ? 0u : 2u) << "a sphere is closed, a cylinder has its two rims";
  // Some a2 difference spans the seam: it joins column N-1 to column 0's DOF when welded; the
  // unwelded grid's differences stop at column N, a DOF of its own.
  auto spans_seam = [](const Problem& p) {
    const GridSurface& gs = *p.grid;
    const int m = gs.node_rows / 2, last = gs.node_cols - 2;
    const RowSparseMatrix& D2 = p.elastic->operators().D[1];
    for (int q = 0; q < D2.outerSize(); ++q) {
      bool first = false, before_seam = false;
      for (RowSparseMatrix::InnerIterator it(D2, q); it; ++it) {
        first = first || it.col() == gs.vertex(m, 0).idx();
        before_seam = before_seam || it.col() == gs.vertex(m, last).idx();
      }
      if (first && before_seam) return true;
    }
    return false;
  };
  EXPECT_TRUE(spans_seam(*w));
  EXPECT_FALSE(spans_seam(*t));
  EXPECT_GT((xw.R - w->rest).cwiseAbs().maxCoeff(), 0.1) << "the welded surface moved";
  const double gap_t = t->max_seam_gap(xt.R);
  EXPECT_GT(gap_t, 0.1) << "Terzopoulos's unwelded seam opens under load";
}

INSTANTIATE_TEST_SUITE_P(Kinds, ClosedSurfaces,
                         ::testing::Values(SeamCase{"cylinder", "[8, 0]"}, SeamCase{"sphere", "[0, 0]"}),
                         [](const auto& p) { return std::string(p.param.kind); });

class MirrorSymmetry : public ::testing::TestWithParam<const char*> {};

TEST_P(MirrorSymmetry, SymmetricSheetStaysMirrorSymmetric) {
  const ProblemPtr s = setup(std::string(R"({
    "surface": {"kind": "plane", "rows": 9, "cols": 11}, "material": {"compression": ")") + GetParam() + R"("},
    "fixed": [{"node": [8, 0]}, {"node": [8, 10]}] })");
  PaperScheme st(s, s->integrator);
  State x = initial(s);
  run(s, st, x, 80);
  const GridSurface& g = *s->grid;
  double worst = 0, moved = 0;
  for (int m = 0; m < g.node_rows; ++m)
    for (int n = 0; n < g.node_cols; ++n) {
      const Eigen::RowVector3d a = x.R.row(g.vertex(m, n).idx());
      const Eigen::RowVector3d b = x.R.row(g.vertex(m, g.node_cols - 1 - n).idx());
      worst = std::max({worst, std::abs(a.x() + b.x()), std::abs(a.y() - b.y()), std::abs(a.z() - b.z())});
      moved = std::max(moved, (a - Eigen::RowVector3d(s->rest.row(g.vertex(m, n).idx()))).norm());
    }
  EXPECT_GT(moved, 0.1);
  EXPECT_LT(worst, 1e-9 * (1 + moved)) << "mirror symmetry x -> -x broken by " << worst;
}

INSTANTIATE_TEST_SUITE_P(Compression, MirrorSymmetry, ::testing::Values("paper", "tension_field"));

TEST(PaperScheme, DampedFreeMotionLosesEnergyMonotonically) {
  const ProblemPtr s = setup(R"({
    "surface": {"kind": "plane", "rows": 9, "cols": 9},
    "material": {"damping": 2.0}, "gravity": [0, 0, 0] })");
  PaperScheme st(s, s->integrator);
  State x = initial(s);
  x.R.col(0) *= 1.15;  // released from a stretched state
  auto energy = [&](const State& y) {
    return 0.5 * (s->mass.array() * y.V.rowwise().squaredNorm().array()).sum() + s->elastic->stretch_energy(y.R);
  };
  double e = energy(x);
  const double e0 = e;
  for (int k = 0; k < 150; ++k) {
    run(s, st, x, 1);
    const double en = energy(x);
    ASSERT_LE(en, e * (1 + 1e-12)) << "energy rose at step " << k;
    e = en;
  }
  EXPECT_LT(e, 0.2 * e0);
}

// The bottom-edge midpoint of a sheet hung along its top edge, at time T.
Eigen::RowVector3d hanging_sheet(int n, double dt, double T) {
  std::string fixed;
  for (int k = 0; k < n; ++k) fixed += (k ? ", " : "") + std::string("{\"node\": [") + std::to_string(n - 1) + ", " + std::to_string(k) + "]}";
  const ProblemPtr s = setup(R"({"surface": {"kind": "plane", "rows": )" + std::to_string(n) +
                                       R"(, "cols": )" + std::to_string(n) + R"(}, "dt": )" + std::to_string(dt) +
                                       R"(, "material": {"damping": 0.2}, "fixed": [)" + fixed + "]}");
  PaperScheme st(s, s->integrator);
  State x = initial(s);
  run(s, st, x, static_cast<int>(std::lround(T / dt)));
  return x.R.row(s->grid->vertex((n - 1) / 2, (n - 1) / 4).idx());
}

TEST(PaperScheme, GridRefinementConverges) {
  const double dt = 0.002, T = 1.5;
  const Eigen::RowVector3d a = hanging_sheet(5, dt, T), b = hanging_sheet(9, dt, T), c = hanging_sheet(17, dt, T);
  const double e1 = (a - b).norm(), e2 = (b - c).norm();
  const double order = std::log2(e1 / e2);
  RecordProperty("grid_order", std::to_string(order));
  RecordProperty("grid_differences", std::to_string(e1) + " " + std::to_string(e2));
  // Measured 1.87 (differences 0.315, 0.086); the README states it.
  EXPECT_NEAR(order, 1.87, 0.15) << "differences " << e1 << ", " << e2;
}

TEST(PaperScheme, TimeStepRefinementConverges) {
  // The lagged weights make the scheme first order in time.
  const double T = 0.6;
  const Eigen::RowVector3d a = hanging_sheet(9, 0.002, T), b = hanging_sheet(9, 0.001, T), c = hanging_sheet(9, 0.0005, T);
  const double e1 = (a - b).norm(), e2 = (b - c).norm();
  const double order = std::log2(e1 / e2);
  RecordProperty("time_order", std::to_string(order));
  RecordProperty("time_differences", std::to_string(e1) + " " + std::to_string(e2));
  // Measured 0.94 (differences 2.3e-3, 1.2e-3); the README states it.
  EXPECT_NEAR(order, 0.94, 0.15) << "differences " << e1 << ", " << e2;
}

TEST(PaperScheme, NodalForceChangesMomentumByExactlyItsImpulse) {
  // Elastic forces are internal (every difference operator annihilates constants), so with no
  // damping the total momentum grows by exactly F t: with exact solves (a reused factor's
  // conjugate gradients leave a residual, LinearTolerance below).
  const ProblemPtr s = setup(R"({
    "surface": {"kind": "plane", "rows": 7, "cols": 7}, "gravity": [0, 0, 0], "linear_tolerance": 0,
    "material": {"damping": 0}, "forces": [{"node": [3, 0], "force": [0.5, 2.0, -1.0]}] })");
  PaperScheme st(s, s->integrator);
  State x = initial(s);
  run(s, st, x, 25);
  const Eigen::RowVector3d momentum = (s->mass.asDiagonal() * x.V).colwise().sum();
  const Eigen::RowVector3d impulse = Eigen::RowVector3d(0.5, 2.0, -1.0) * x.t;
  EXPECT_LT((momentum - impulse).norm(), 1e-10 * impulse.norm()) << momentum << " vs " << impulse;
  EXPECT_GT((x.R - s->rest).cwiseAbs().maxCoeff(), 0.01) << "the pushed node dragged the sheet";
}

TEST(PaperScheme, PressureInflatesAClosedSphere) {
  const ProblemPtr s = setup(R"({
    "surface": {"kind": "sphere", "rows": 9, "cols": 12}, "gravity": [0, 0, 0], "pressure": 0.5 })");
  PaperScheme st(s, s->integrator);
  State x = initial(s);
  const double v0 = enclosed_volume(s->faces, x.R);
  run(s, st, x, 20);
  const double v1 = enclosed_volume(s->faces, x.R);
  EXPECT_GT(v1, 1.05 * v0) << "volume " << v0 << " -> " << v1;
  EXPECT_LT((x.R.colwise().mean()).norm(), 1e-9) << "a uniform pressure does not move the centre";
}

TEST(PaperScheme, LinearSolversAgreeOnTheSameStep) {
  const ProblemPtr s = setup(kSheet);
  State x0 = initial(s);
  {
    PaperScheme warm(s, s->integrator);
    run(s, warm, x0, 10);  // a loaded, non-trivial state
  }
  std::vector<Points> results;
  for (LinearSolverKind k : {LinearSolverKind::cholmod_supernodal, LinearSolverKind::cholmod_simplicial,
                             LinearSolverKind::umfpack, LinearSolverKind::eigen_ldlt, LinearSolverKind::eigen_lu}) {
    IntegratorOptions o = s->integrator;
    o.solver = k;
    PaperScheme st(s, o);
    State x = x0;
    run(s, st, x, 1);
    EXPECT_EQ(st.statistics().active_solver, k) << "no fallback on a positive definite system";
    results.push_back(x.R);
  }
  for (std::size_t i = 1; i < results.size(); ++i)
    EXPECT_LT((results[i] - results[0]).cwiseAbs().maxCoeff(), 1e-10) << "solver " << i;
}

// One step from a sheet compressed to half its size: K's negative weights beat M/dt^2, so
// Cholesky must find the matrix not positive definite and hand over to LU.
void expect_fallback(const ProblemPtr& s, LinearSolverKind kind) {
  IntegratorOptions o = s->integrator;
  o.solver = kind;
  PaperScheme st(s, o);
  State x = initial(s);
  x.R *= 0.5;
  try {
    run(s, st, x, 1);
  } catch (const SolverError&) {
    // Diverging later is allowed; the switch must have happened and be reported.
  }
  EXPECT_EQ(st.statistics().active_solver, LinearSolverKind::umfpack);
  EXPECT_EQ(st.statistics().fallback_step, 0);
}

TEST(PaperScheme, IndefiniteSystemFallsBackToLuAndSaysSo) {
  const ProblemPtr s = setup(R"({
    "surface": {"kind": "plane", "rows": 9, "cols": 9},
    "material": {"density": 0.001, "damping": 0}, "gravity": [0, 0, 0], "dt": 0.1 })");
  for (LinearSolverKind kind : {LinearSolverKind::cholmod_supernodal, LinearSolverKind::cholmod_simplicial,
                                LinearSolverKind::eigen_ldlt}) {
    SCOPED_TRACE(to_string(kind));
    expect_fallback(s, kind);
  }
}

TEST(PaperScheme, NonFiniteInputStopsWithAClearError) {
  const ProblemPtr s = setup(kSheet);
  PaperScheme st(s, s->integrator);
  State x = initial(s);
  Points F = s->loads.force(x.R);
  F(3, 1) = std::nan("");
  try {
    st.step(x, F);
    FAIL() << "a NaN force must stop the run";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("step 1"), std::string::npos) << e.what();
  }
}

TEST(PaperScheme, SingularFactorizationIsAStatus) {
  SparseMatrix A(2, 2);
  A.insert(0, 0) = 1.0;
  A.insert(1, 0) = 1.0;
  A.insert(0, 1) = 1.0;
  A.insert(1, 1) = 1.0;  // rank one
  A.makeCompressed();
  auto lu = make_linear_solver(LinearSolverKind::umfpack);
  lu->analyze(A);
  EXPECT_EQ(lu->factorize(A), FactorStatus::singular);
  auto chol = make_linear_solver(LinearSolverKind::cholmod_supernodal);
  chol->analyze(A);
  A.coeffRef(1, 1) = -1.0;
  EXPECT_EQ(chol->factorize(A), FactorStatus::not_positive_definite);
}

}  // namespace
}  // namespace malha

namespace malha {
namespace {

TEST(PaperScheme, FactorizationMemoryIsCheckedFromTheSymbolicAnalysis) {
  // CHOLMOD's symbolic analysis says how large the factor will be; beyond the memory limit the
  // integrator is refused before the numeric factorization allocates it.
  const auto p = testing::problem_from_json(R"({"surface": {"kind": "plane", "rows": 33, "cols": 33},
    "fixed": [{"node": [32, 0]}]})");
  for (LinearSolverKind kind : {LinearSolverKind::cholmod_simplicial, LinearSolverKind::cholmod_supernodal,
                                LinearSolverKind::umfpack, LinearSolverKind::eigen_ldlt}) {
    auto solver = make_linear_solver(kind);
    SparseMatrix A = p->elastic->pattern();
    A.coeffs().setOnes();
    solver->analyze(A);
    // At least the matrix's own lower triangle, and less than dense. UMFPACK's is its peak
    // memory estimate with workspace (measured 2.6 MB here, 0.27 of a dense 8 N^2 bytes); the
    // Cholesky factors are their entries (below 0.1 N^2).
    const double n = static_cast<double>(A.rows());
    EXPECT_GE(solver->factor_bytes(), 6.0 * static_cast<double>(A.nonZeros())) << to_string(kind);
    if (kind == LinearSolverKind::umfpack) EXPECT_LT(solver->factor_bytes(), 0.4 * 8 * n * n);
    else EXPECT_LT(solver->factor_entries(), 0.1 * n * n) << to_string(kind);
  }
  ::setenv("MALHA_MAX_MEMORY_BYTES", "1000", 1);
  for (LinearSolverKind kind : {LinearSolverKind::cholmod_supernodal, LinearSolverKind::umfpack, LinearSolverKind::eigen_ldlt}) {
    IntegratorOptions o = p->integrator;
    o.solver = kind;
    try {
      PaperScheme st(p, o);
      FAIL() << to_string(kind) << ": a factor beyond the limit must be refused";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("from its symbolic analysis"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(to_string(kind)), std::string::npos) << e.what();
    }
  }
  ::unsetenv("MALHA_MAX_MEMORY_BYTES");
  EXPECT_NO_THROW(PaperScheme(p, p->integrator));
}

}  // namespace
}  // namespace malha
