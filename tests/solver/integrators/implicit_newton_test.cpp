// The implicit integrators (Newton's method and L-BFGS on backward Euler's or BDF2's
// incremental potential) against the paper's lagged scheme and each other.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "malha/solver/simulation.hpp"
#include "tests/solver/problems.hpp"

namespace malha {
namespace {

// Figure 1's light sheet (density 0.02) held at two corners.
std::string sheet(const char* integrator, double dt, const char* extra = "") {
  return std::string(R"({"surface": {"kind": "plane", "rows": 13, "cols": 13},
    "material": {"density": 0.02, "damping": 0.04)") + extra + R"(}, "dt": )" + std::to_string(dt) +
         R"(, "integrator": ")" + integrator + R"(", "fixed": [{"node": [12, 0]}, {"node": [12, 12]}]})";
}

using testing::Result;
using testing::run;

// Every implicit integrator with each time scheme.
struct Implicit {
  const char* integrator;
  const char* scheme;
  const char* initial_hessian = nullptr;  // quasi-Newton's, when not its default
};
class ImplicitIntegrators : public ::testing::TestWithParam<Implicit> {
 protected:
  // The scene's integrator and time scheme keys for this parameter.
  std::string keys() const {
    std::string k = std::string(GetParam().integrator) + R"(", "time_scheme": ")" + GetParam().scheme;
    if (GetParam().initial_hessian) k += std::string(R"(", "initial_hessian": ")") + GetParam().initial_hessian;
    return k;
  }
};
INSTANTIATE_TEST_SUITE_P(All, ImplicitIntegrators,
                         ::testing::Values(Implicit{"implicit", "backward_euler"}, Implicit{"implicit", "bdf2"},
                                           Implicit{"quasi_newton", "backward_euler"}, Implicit{"quasi_newton", "bdf2"},
                                           Implicit{"quasi_newton", "backward_euler", "newton"},
                                           Implicit{"quasi_newton", "bdf2", "newton"}),
                         [](const auto& p) {
                           return std::string(p.param.integrator) + "_" + p.param.scheme +
                                  (p.param.initial_hessian ? std::string("_") + p.param.initial_hessian : "");
                         });

TEST_P(ImplicitIntegrators, StableAtThePapersTimeStepWhereTheLaggedSchemeDiverges) {
  EXPECT_THROW(run(sheet("paper", 0.03), 3.0), SolverError);
  const Result r = run(sheet(keys().c_str(), 0.03), 3.0);
  EXPECT_TRUE(r.state.R.allFinite());
  const double ke = 0.5 * (r.setup->mass.array() * r.state.V.rowwise().squaredNorm().array()).sum();
  // Settling, not ringing: less than 1% of the energy of a fall of one sheet size (1 m).
  EXPECT_LT(ke, 0.01 * r.setup->mass.sum() * 9.8 * 1.0);
}

TEST_P(ImplicitIntegrators, StableOnTheStiffSheetAtTenTimesThePapersLimit) {
  // data/scenes/stiff_sheet_64.json at 24 x 24 (eta = 100, xi = 0.001, density 1): the paper's
  // scheme diverges at dt = 0.02, about 12 times its limit (0.4 h sqrt(mu / eta) = 0.0017 at
  // this size); the implicit ones let the sheet fall and hang, the fixed corners where they
  // were and no node farther from the sheet's rest centre than 1.4 of its diagonal.
  auto stiff = [](const std::string& integrator) {
    return std::string(R"({"surface": {"kind": "plane", "rows": 24, "cols": 24},
      "material": {"eta": 100, "xi": 0.001, "density": 1, "damping": 1}, "dt": 0.02, "integrator": ")") +
           integrator + R"(", "fixed": [{"node": [23, 0]}, {"node": [23, 23]}]})";
  };
  EXPECT_THROW(run(stiff("paper"), 0.6), SolverError);
  const Result r = run(stiff(keys()), 0.6);
  ASSERT_TRUE(r.state.R.allFinite());
  EXPECT_LT((r.state.R.rowwise() - r.setup->rest.colwise().mean()).rowwise().norm().maxCoeff(), 1.4 * std::sqrt(2.0));
  EXPECT_LT(r.state.R.col(1).minCoeff(), -0.3) << "the sheet did not fall";
  for (const FixedPoint& p : r.setup->fixed.points()) EXPECT_EQ(r.state.R.row(p.dof), r.setup->rest.row(p.dof));
}

TEST_P(ImplicitIntegrators, SettlesWhereThePapersSchemeSettles) {
  // Both schemes solve the same static problem in the end; the paper's needs its small dt.
  // Hung along its whole top edge the sheet is in tension everywhere, so the equilibrium is
  // unique (a compressed membrane without bending has a whole family of wrinkled ones).
  auto hung = [](const char* integrator, double dt) {
    std::string fixed;
    for (int k = 0; k < 13; ++k) fixed += std::string(k ? ", " : "") + "{\"node\": [12, " + std::to_string(k) + "]}";
    return std::string(R"({"surface": {"kind": "plane", "rows": 13, "cols": 13},
      "material": {"density": 0.02, "damping": 0.04}, "dt": )") + std::to_string(dt) + R"(, "integrator": ")" +
           integrator + R"(", "fixed": [)" + fixed + "]}";
  };
  const Result a = run(hung("paper", 0.005), 8.0), b = run(hung(keys().c_str(), 0.03), 8.0);
  const double diff = (a.state.R - b.state.R).rowwise().norm().maxCoeff();
  EXPECT_LT(diff, 1e-3) << "equilibria differ by " << diff;
  for (const FixedPoint& p : b.setup->fixed.points()) EXPECT_EQ(b.state.R.row(p.dof), b.setup->rest.row(p.dof));
}

TEST_P(ImplicitIntegrators, TimeStepRefinementHasTheSchemesOrder) {
  // A 9 x 9 sheet hung along its top edge (in tension everywhere: one smooth solution; held at
  // two corners a membrane wrinkles and the differences are not asymptotic), the bottom edge's
  // middle node at t = 0.6 s. Tight step tolerance: the iteration's error must stay below the
  // differences measured.
  auto at = [this](double dt) {
    std::string fixed;
    for (int k = 0; k < 9; ++k) fixed += std::string(k ? ", " : "") + "{\"node\": [8, " + std::to_string(k) + "]}";
    const Result r = run(R"({"surface": {"kind": "plane", "rows": 9, "cols": 9}, "material": {"damping": 0.2}, "dt": )" +
                             std::to_string(dt) + R"(, "step_tolerance": 1e-11, "integrator": ")" + keys() + R"(", "fixed": [)" + fixed + "]}",
                         0.6);
    return Eigen::RowVector3d(r.state.R.row(r.setup->grid->vertex(0, 4).idx()));
  };
  const Eigen::RowVector3d a = at(0.004), b = at(0.002), c = at(0.001);
  const double e1 = (a - b).norm(), e2 = (b - c).norm(), order = std::log2(e1 / e2);
  RecordProperty("time_order", std::to_string(order));
  std::printf("%s %s: time order %.3f (differences %.3g, %.3g)\n", GetParam().integrator, GetParam().scheme, order, e1, e2);
  const bool bdf2 = std::string(GetParam().scheme) == "bdf2";
  EXPECT_NEAR(order, bdf2 ? 2.0 : 1.0, 0.05) << "differences " << e1 << ", " << e2;
}

TEST_P(ImplicitIntegrators, DampedFreeMotionLosesEnergyMonotonically) {
  const std::shared_ptr<const Problem> s = testing::problem_from_json(R"({
    "surface": {"kind": "plane", "rows": 9, "cols": 9}, "integrator": ")" + keys() + R"(", "dt": 0.05,
    "material": {"density": 0.02, "damping": 0.01}, "gravity": [0, 0, 0] })", "t.json");
  Simulation sim(s);
  State x = s->initial_state();
  x.R.col(0) *= 1.3;
  auto energy = [&](const State& y) {
    return testing::kinetic_energy(*s, y.V) + s->elastic->stretch_energy(y.R);
  };
  double e = energy(x);
  const double e0 = e;
  for (int k = 0; k < 60; ++k) {
    sim.advance(x);
    ASSERT_LE(energy(x), e * (1 + 1e-9)) << "energy rose at step " << k;
    e = energy(x);
  }
  EXPECT_LT(e, 0.5 * e0);
}

TEST_P(ImplicitIntegrators, DropOntoASphereKeepsTheEnergyBalance) {
  // Figure 5's sheet dropped onto a sphere with friction: contact forces are penalty springs
  // held at each substep's start. BDF2 used to create energy there until the balance stopped the
  // run at the first contact (step 73 at dt = 0.005); steps under contact are now backward
  // Euler, which removes energy, and the run goes on.
  const std::string json = R"({"surface": {"kind": "plane", "rows": 17, "cols": 17},
    "material": {"eta": 0.3, "density": 0.02, "damping": 0.04}, "dt": 0.005, "integrator": ")" + keys() +
                           R"(", "fixed": [{"node": [0, 0]}],
    "obstacles": [{"kind": "sphere", "center": [0.0, -0.35, 0.0], "radius": 0.3, "epsilon": 0.02, "friction": 0.5}]})";
  const auto p = testing::problem_from_json(json, "t.json");
  Simulation sim(p);
  State s = p->initial_state();
  for (int k = 0; k < 300; ++k) ASSERT_NO_THROW(sim.advance(s)) << "step " << k + 1;
  EXPECT_GT(sim.extra_substeps(), 0) << "the sheet never reached the sphere";
  const EnergyLedger& e = sim.energy().ledger();
  // The integrator removed energy (numerical damping), never created any beyond rounding.
  EXPECT_LT(e.residual, 1e-6) << "created " << e.residual << " J";
}

// A tight tolerance converges in contact: near the minimum a Newton or L-BFGS step lowers the
// potential by less than its rounding, and the line search used to halve such steps until the
// step gave up (27 of 100 Newton steps unconverged at 1e-11, 3.6 s where it now takes 0.34 s).
// Converged, the two minimizers agree far below the tolerance's scale (4.3e-9 m measured).
TEST(ImplicitIntegratorsInContact, ATightToleranceConvergesAndBothMinimizersAgree) {
  for (const char* scheme : {"backward_euler", "bdf2"}) {
    Points last[2];
    int k = 0;
    for (const char* integrator : {"implicit", "quasi_newton"}) {
      const std::string json = std::string(R"({"surface": {"kind": "plane", "rows": 17, "cols": 17},
        "material": {"eta": 0.3, "density": 0.02, "damping": 0.04}, "dt": 0.005, "step_tolerance": 1e-11,
        "integrator": ")") + integrator + R"(", "time_scheme": ")" + scheme + R"(", "fixed": [{"node": [0, 0]}],
        "obstacles": [{"kind": "sphere", "center": [0.0, -0.35, 0.0], "radius": 0.3, "epsilon": 0.02, "friction": 0.5}]})";
      const auto p = testing::problem_from_json(json, "t.json");
      Simulation sim(p);
      State s = p->initial_state();
      for (int step = 0; step < 100; ++step) sim.advance(s);
      EXPECT_GT(sim.extra_substeps(), 0) << "the sheet never reached the sphere";
      EXPECT_EQ(sim.statistics().unconverged_steps, 0) << integrator << " " << scheme;
      last[k++] = s.R;
    }
    EXPECT_LT((last[0] - last[1]).cwiseAbs().maxCoeff(), 1e-8) << scheme;
  }
}

// "solver_error_per_second": e stops a step of length dt once its full step is below e dt, so
// the steps' summed residuals (the summary's solver_error_estimate) stay below e T when every
// step converges; that
// estimate is then compared with the distance the stopping actually left, measured against a
// run converged to 1e-12, on the contact scene above for 0.5 s. An estimate: the error was
// 0.04 to 2.1 times it on Figures 1 and 5 (apps/bench/solver_error.sh's scenes), 0.024 to 0.19
// times it here.
TEST(ImplicitIntegratorsInContact, SolverErrorPerSecondBoundsTheEstimateWhichTracksTheError) {
  auto run = [](const char* integrator, const std::string& tolerance, RunStatistics& stats) {
    const std::string json = std::string(R"({"surface": {"kind": "plane", "rows": 17, "cols": 17},
      "material": {"eta": 0.3, "density": 0.02, "damping": 0.04}, "dt": 0.005, )") + tolerance + R"(,
      "integrator": ")" + integrator + R"(", "time_scheme": "bdf2", "fixed": [{"node": [0, 0]}],
      "obstacles": [{"kind": "sphere", "center": [0.0, -0.35, 0.0], "radius": 0.3, "epsilon": 0.02, "friction": 0.5}]})";
    const auto p = testing::problem_from_json(json, "t.json");
    Simulation sim(p);
    State s = p->initial_state();
    for (int step = 0; step < 100; ++step) sim.advance(s);
    stats = sim.statistics();
    return s.R;
  };
  const double T = 0.5;
  for (const char* integrator : {"implicit", "quasi_newton"}) {
    RunStatistics exact_stats, stats;
    const Points exact = run(integrator, R"("step_tolerance": 1e-12)", exact_stats);
    double previous = 0;
    for (const double e : {1e-4, 1e-5}) {
      const Points R = run(integrator, R"("solver_error_per_second": )" + std::to_string(e), stats);
      const double error = (R - exact).rowwise().norm().maxCoeff(), estimate = stats.solver_error_sum;
      std::printf("%-12s e %.0e: estimate %.3g m, error %.3g m, error / estimate %.2f\n", integrator, e, estimate, error,
                  error / estimate);
      // Every step converged, so each left less than e dt: the estimate is below e T. That it is
      // not far below says the rate, not the iteration's own exactness, stopped the steps.
      EXPECT_EQ(stats.unconverged_steps, 0);
      EXPECT_GT(estimate, 0.1 * e * T);
      // Measured error / estimate: Newton 0.024 and 0.034 (quadratic convergence leaves far
      // less than its last step), L-BFGS 0.13 and 0.19 (on Figure 5 over 1 s, 1.3 and 2.1).
      const bool newton = std::string(integrator) == "implicit";
      EXPECT_GT(error / estimate, newton ? 0.008 : 0.06);
      EXPECT_LT(error / estimate, newton ? 0.05 : 0.4);
      if (previous > 0) {
        EXPECT_LT(error, 0.5 * previous) << "a tighter rate leaves less";
      }
      previous = error;
    }
  }
}

TEST_P(ImplicitIntegrators, RefusesWhatItCannotIntegrate) {
  auto msg = [](const std::string& json) {
    try {
      testing::problem_from_json(json, "t.json");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string k = keys();
  EXPECT_NE(msg(sheet(k.c_str(), 0.03, R"(, "xi": 0.1, "bending": "paper")")).find("no potential"), std::string::npos);
  EXPECT_EQ(msg(sheet(k.c_str(), 0.03, R"(, "xi": 0.1)")), "") << "the bending energy has a Hessian";
  EXPECT_NE(msg(sheet(k.c_str(), 0.03, R"(, "compression": "tension_field")")).find("tension_field"), std::string::npos);
  // Constant beta is a true energy: the implicit integrators take it.
  EXPECT_EQ(msg(sheet(k.c_str(), 0.03, R"(, "constant_beta": 100)")), "");
}

}  // namespace
}  // namespace malha
