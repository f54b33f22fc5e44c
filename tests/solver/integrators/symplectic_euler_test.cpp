// The explicit baseline (symplectic Euler): its order, its step limit, its energy behaviour,
// and every integrator agreeing with it at a small step on Figure 1's scene.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "malha/solver/integrators/symplectic_euler.hpp"
#include "malha/solver/simulation.hpp"
#include "tests/solver/problems.hpp"

namespace malha {
namespace {

using testing::Result;
using testing::run;

// Figure 1's light sheet (eta 0.3, density 0.02) held at two corners.
std::string figure1(const std::string& keys, double dt) {
  return R"({"surface": {"kind": "plane", "rows": 13, "cols": 13}, "material": {"eta": 0.3, "density": 0.02, "damping": 0.04},
    "dt": )" + std::to_string(dt) + ", " + keys + R"(, "fixed": [{"node": [12, 0]}, {"node": [12, 12]}]})";
}

TEST(SymplecticEuler, TimeStepRefinementIsFirstOrder) {
  // The smooth scene of the other integrators' order tests: a 9 x 9 sheet hung along its top
  // edge, the bottom edge's middle node at t = 0.6 s.
  auto at = [](double dt) {
    std::string fixed;
    for (int k = 0; k < 9; ++k) fixed += std::string(k ? ", " : "") + "{\"node\": [8, " + std::to_string(k) + "]}";
    const Result r = run(R"({"surface": {"kind": "plane", "rows": 9, "cols": 9}, "material": {"damping": 0.2}, "dt": )" +
                             std::to_string(dt) + R"(, "integrator": "explicit", "fixed": [)" + fixed + "]}",
                         0.6);
    return Eigen::RowVector3d(r.state.R.row(r.setup->grid->vertex(0, 4).idx()));
  };
  const Eigen::RowVector3d a = at(0.001), b = at(0.0005), c = at(0.00025);
  const double e1 = (a - b).norm(), e2 = (b - c).norm(), order = std::log2(e1 / e2);
  RecordProperty("time_order", std::to_string(order));
  std::printf("explicit: time order %.3f (differences %.3g, %.3g)\n", order, e1, e2);
  EXPECT_NEAR(order, 1.0, 0.15) << "differences " << e1 << ", " << e2;
}

TEST(SymplecticEuler, DivergesPastItsStepLimitAndIsReportedAsSuch) {
  // Measured by bisection over 6 s: the limit is 0.326 h sqrt(mu / eta) on Figure 1's sheet
  // (h = 1/12, mu = 0.02, eta = 0.3); the README's stability map states it. 10% either side.
  const double unit = (1.0 / 12) * std::sqrt(0.02 / 0.3);
  EXPECT_NO_THROW(run(figure1(R"("integrator": "explicit")", 0.30 * unit), 6.0));
  try {
    run(figure1(R"("integrator": "explicit")", 0.36 * unit), 6.0);
    FAIL() << "the explicit scheme ran past its step limit without a word";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("step "), std::string::npos) << e.what();
  }
}

TEST(SymplecticEuler, ANonFiniteLoadStopsTheStepAndLeavesTheState) {
  // The step's finiteness is one accumulated v * 0 (0 unless some velocity is inf or NaN):
  // either in one entry must stop the step, in any of the three columns, with the state as it was.
  const auto p = testing::problem_from_json(
      R"({"surface": {"kind": "plane", "rows": 9, "cols": 9}, "dt": 0.0005, "integrator": "explicit"})");
  for (double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL})
    for (Eigen::Index c = 0; c < 3; ++c) {
      SymplecticEuler explicit_step(p, p->integrator);
      State x = p->initial_state();
      const State before = x;
      Points F = Points::Zero(x.R.rows(), 3);
      F(40, c) = bad;
      try {
        explicit_step.step(x, F);
        FAIL() << "a load of " << bad << " in column " << c << " went through";
      } catch (const SolverError& e) {
        EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos) << e.what();
      }
      EXPECT_EQ(x.R, before.R);
      EXPECT_EQ(x.V, before.V);
      EXPECT_EQ(x.t, before.t);
    }
}

TEST(SymplecticEuler, UndampedMotionKeepsItsEnergyBounded) {
  // Symplectic: the energy the scheme makes oscillates at O(dt) without drifting. A stretched
  // sheet with no damping and no gravity, released: measured 6.1e-4 and 7.7e-4 of the
  // initial energy at worst in the first and second halves of 4 s.
  const auto p = testing::problem_from_json(
      R"({"surface": {"kind": "plane", "rows": 9, "cols": 9}, "material": {"damping": 0}, "gravity": [0, 0, 0],
          "dt": 0.0005, "integrator": "explicit"})");
  Simulation sim(p);
  State s = p->initial_state();
  s.R.col(0) *= 1.1;
  sim.begin(s);
  const double e0 = p->elastic->energy(s.R);
  double first = 0, second = 0;
  const int steps = 8000;
  for (int k = 0; k < steps; ++k) {
    sim.advance(s);
    const double r = std::abs(sim.energy().ledger().residual);
    (k < steps / 2 ? first : second) = std::max(k < steps / 2 ? first : second, r);
  }
  std::printf("explicit undamped: worst energy residual %.3g / %.3g of the initial energy (first / second half)\n",
              first / e0, second / e0);
  EXPECT_LT(second, 2e-3 * e0);
  EXPECT_LT(second, 1.5 * first) << "the energy error grows: not bounded";
}

TEST(Integrators, AgreeAtASmallStepOnFigure1) {
  // Every integrator converges to the same motion: at dt = 2.5e-4 over 0.4 s none is more than
  // 1 mm (1e-3 of the sheet's size) from quasi-Newton BDF2 (measured: 0.68 mm for backward
  // Euler, 0.58 mm for the paper's scheme, 0.23 mm for explicit, 6e-9 m for Newton BDF2).
  const double dt = 0.00025, T = 0.4;
  const Result ref = run(figure1(R"("integrator": "quasi_newton", "time_scheme": "bdf2", "step_tolerance": 1e-10)", dt), T);
  const char* const others[] = {R"("integrator": "explicit")", R"("integrator": "paper")",
                                R"("integrator": "implicit", "step_tolerance": 1e-10)",
                                R"("integrator": "implicit", "time_scheme": "bdf2", "step_tolerance": 1e-10)",
                                R"("integrator": "quasi_newton", "step_tolerance": 1e-10)"};
  for (const char* keys : others) {
    const Result r = run(figure1(keys, dt), T);
    const double worst = (r.state.R - ref.state.R).rowwise().norm().maxCoeff();
    std::printf("%s: worst node %.3g m from quasi-Newton BDF2\n", keys, worst);
    EXPECT_LT(worst, 1e-3) << keys;
  }
}

TEST(MakeIntegrator, RefusesAKindItHasNoIntegratorFor) {
  // Before, any kind it did not know ran the paper's scheme in its place.
  const auto p = testing::problem_from_json(figure1(R"("integrator": "explicit")", 0.001));
  IntegratorOptions o = p->integrator;
  o.kind = static_cast<IntegratorKind>(17);
  try {
    make_integrator(p, o);
    FAIL() << "an unknown kind was taken";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "integrator: kind 17 has no integrator");
  }
}

}  // namespace
}  // namespace malha
