// The energy balance (solver/MODEL.md section 6): it closes on well-resolved runs, it shows the
// energy the lagged scheme creates and backward Euler removes, and a run that creates more
// energy than it had is stopped, not reported as finite.
#include <gtest/gtest.h>

#include "malha/io/scene.hpp"
#include "malha/solver/simulation.hpp"
#include "tests/solver/problems.hpp"

namespace malha {
namespace {

// A free 9 x 9 sheet released from 10% stretch, no damping, no gravity.
struct Released {
  long steps_run;
  std::string error;
  double residual, initial;
};
Released release(const char* integrator, double dt, double T) {
  const auto p = testing::problem_from_json(std::string(R"({"surface": {"kind": "plane", "rows": 9, "cols": 9},
    "material": {"damping": 0, "density": 0.2}, "gravity": [0, 0, 0], "dt": )") + std::to_string(dt) + R"(, "integrator": ")" + integrator + R"("})");
  Simulation sim(p);
  State x = p->initial_state();
  x.R.col(0) *= 1.1;
  sim.begin(x);
  const double e0 = sim.energy().ledger().stretch;
  Released r{0, "", 0, e0};
  try {
    for (long k = 0; k < std::lround(T / dt); ++k) {
      sim.advance(x);
      ++r.steps_run;
    }
  } catch (const SolverError& e) {
    r.error = e.what();
  }
  r.residual = sim.energy().ledger().residual;
  return r;
}

TEST(EnergyBalance, TheLaggedSchemeCreatesEnergyAndIsStopped) {
  // Inside the stability limit bench_stability reports, the undamped paper scheme gains energy
  // at a rate first order in dt: the balance sees it and stops the run once it has created
  // more than the sheet's own energy.
  // (bench_stability: stable to dt >= 0.0438 for this sheet.)
  const Released stopped = release("paper", 0.01, 80.0);
  EXPECT_NE(stopped.error.find("energy balance"), std::string::npos) << stopped.error;
  EXPECT_GT(stopped.residual, 0.9 * stopped.initial);
  RecordProperty("paper_dt_0.01_stopped_after_steps", std::to_string(stopped.steps_run));
  EXPECT_NEAR(0.01 * static_cast<double>(stopped.steps_run), 37.6, 1.0) << "measured: stopped at t = 37.6 s";
  // Over the first 30 s: 1.35e-3 J created at dt = 0.01, 3.96e-4 J at 0.005 (measured order
  // 1.77: faster than first order, since the created energy itself grows as it goes).
  const Released coarse = release("paper", 0.01, 30.0), fine = release("paper", 0.005, 30.0);
  EXPECT_EQ(coarse.error + fine.error, "");
  RecordProperty("created_in_30s", std::to_string(coarse.residual) + " " + std::to_string(fine.residual));
  EXPECT_GT(fine.residual, 0.0);
  EXPECT_NEAR(std::log2(coarse.residual / fine.residual), 1.77, 0.15) << coarse.residual << " vs " << fine.residual;
}

TEST(EnergyBalance, BackwardEulerRemovesEnergyAndTheBalanceSaysHowMuch) {
  const Released r = release("implicit", 0.01, 10.0);
  EXPECT_EQ(r.error, "");
  // Numerical damping alone (the scene has none): measured 95.3% of the sheet's energy in 10 s.
  EXPECT_NEAR(r.residual / r.initial, -0.953, 0.02);
}

TEST(EnergyBalance, ClosesOnAWellResolvedDampedRun) {
  // Figure 1's sheet at a fifth of its step: the residual is a small fraction of the energy
  // that went through the run (gravity's work, damping).
  const auto p = testing::problem_from_json(R"({"surface": {"kind": "plane", "rows": 9, "cols": 9},
    "material": {"density": 0.02, "damping": 0.04}, "dt": 0.001, "fixed": [{"node": [8, 0]}, {"node": [8, 8]}]})");
  Simulation sim(p);
  State x = p->initial_state();
  for (int k = 0; k < 3000; ++k) sim.advance(x);
  const EnergyLedger& e = sim.energy().ledger();
  EXPECT_TRUE(sim.energy().checked());
  EXPECT_GT(e.damping_dissipated, 0.01);
  EXPECT_LT(std::abs(e.residual), 0.05 * std::abs(e.gravity)) << "residual " << e.residual << " of " << e.gravity;
}

TEST(EnergyBalance, HighSpeedBounceIsStoppedWhenItGainsEnergyAfterLeaving) {
  // Figure 5 thrown at the sphere at 20 m/s with the paper's nearest-sample force: after the
  // bounce the lagged scheme pumps energy into the free sheet (0.03 J -> 2.2 J over 5 s before
  // the balance existed). Now the run stops with exit 3 and says why. (With the default smooth
  // force, exact on the sphere, the sheet does not bounce off: it drapes and comes to rest.)
  std::string json = io::read_file(std::string(MALHA_DATA_DIR) + "/scenes/figure5_plane_onto_sphere.json");
  const std::string friction = R"("friction": 0.5})";
  ASSERT_NE(json.find(friction), std::string::npos);
  json.replace(json.find(friction), friction.size(), R"("friction": 0.5, "force": "samples"})");
  json.insert(json.rfind('}'), R"(, "initial_velocity": [0, -20, 0])");
  const auto p = testing::problem_from_json(json);
  Simulation sim(p);
  State x = p->initial_state();
  std::string error;
  try {
    for (int k = 0; k < 1200; ++k) sim.advance(x);
  } catch (const SolverError& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("energy balance"), std::string::npos) << error;
}

TEST(EnergyBalance, AGrossBlowUpWithoutAPotentialIsStopped) {
  // Figure 1's sheet with tension-field stretch (no potential, so the balance is not checked
  // closely) under the paper's scheme at dt = 0.05: it stretched to 3.4 times its size (bounding
  // diagonal 5.0 against 1.5 at dt = 0.005), held 4660 J of stretch energy for 0.74 J of gravity's
  // work, and exited 0. Energy created beyond all that flowed through the run now stops it; at
  // dt = 0.005 the same scene runs its 6 s.
  auto run = [](double dt, long steps) {
    const auto p = testing::problem_from_json(R"({"surface": {"kind": "plane", "rows": 13, "cols": 13},
      "material": {"eta": 0.3, "density": 0.02, "damping": 0.04, "compression": "tension_field"}, "dt": )" +
                                              std::to_string(dt) + R"(, "fixed": [{"node": [12, 0]}, {"node": [12, 12]}]})");
    Simulation sim(p);
    State s = p->initial_state();
    for (long k = 0; k < steps; ++k) sim.advance(s);
    EXPECT_FALSE(sim.energy().checked());
    return s;
  };
  try {
    run(0.05, 400);
    FAIL() << "the blow-up ran to the end";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("flowed through the run"), std::string::npos) << e.what();
  }
  const State fine = run(0.005, 1200);
  const Eigen::RowVector3d extent = fine.R.colwise().maxCoeff() - fine.R.colwise().minCoeff();
  EXPECT_LT(extent.norm(), 2.0);
}

TEST(EnergyBalance, ATensionFieldSheetCompressedByItsHandlesRunsOn) {
  // The other side of the gross check: handles pushing a tension-field sheet's edges 0.6 of its
  // length together. Compressed, the tension field stores nothing (its energy is the projected
  // stress against the strain), so no energy appears that the handles' work does not explain:
  // measured 0 J stored, 4.3e-4 J of handle work, -1.9e-5 J residual after 2 s.
  std::string fixed;
  for (int j = 0; j < 13; ++j)
    fixed += std::string(j ? ", " : "") + "{\"node\": [0, " + std::to_string(j) + "], \"path\": [[0, 0, 0, 0], [2, 0, 0, 0.3]]}, " +
             "{\"node\": [12, " + std::to_string(j) + "], \"path\": [[0, 0, 0, 0], [2, 0, 0, -0.3]]}";
  const auto p = testing::problem_from_json(R"({"surface": {"kind": "plane", "rows": 13, "cols": 13},
    "material": {"eta": 0.3, "density": 0.02, "damping": 0.04, "compression": "tension_field"}, "gravity": [0, 0, 0],
    "dt": 0.002, "fixed": [)" + fixed + "]}");
  Simulation sim(p);
  State s = p->initial_state();
  for (int k = 0; k < 1000; ++k) ASSERT_NO_THROW(sim.advance(s)) << "step " << k + 1;
  const EnergyLedger& e = sim.energy().ledger();
  EXPECT_LT(e.stretch, 1e-6);
  EXPECT_GT(e.handle_work, 1e-4);
  EXPECT_LT(std::abs(e.residual), 0.1 * e.handle_work);
}

// The ledger books the elastic energies and forces a step evaluated anyway
// (Integrator::elastic_at): they must be what a separate evaluation gives at the state it
// books, and the moving handles' work what their push over each substep adds up to.
struct LedgerCase {
  const char* name;
  std::string json;
};
class LedgerEntries : public ::testing::TestWithParam<LedgerCase> {};
std::string figure(const char* name) { return io::read_file(std::string(MALHA_DATA_DIR) + "/scenes/" + name); }
// A sheet with bending whose corner is dragged along a path: handle work every step.
std::string dragged(const char* integrator) {
  return std::string(R"({"surface": {"kind": "plane", "rows": 9, "cols": 9}, "material": {"xi": 0.002, "density": 0.05},
    "dt": 0.002, "integrator": ")") + integrator + R"(", "fixed": [{"node": [8, 0], "path": [[0, 0, 0, 0], [0.2, 0.3, 0.1, 0]]},
    {"node": [8, 8]}]})";
}
INSTANTIATE_TEST_SUITE_P(All, LedgerEntries,
                         ::testing::Values(LedgerCase{"figure1", figure("figure1_two_fixed_points.json")},
                                           LedgerCase{"figure4", figure("figure4_sphere_stays_closed.json")},
                                           LedgerCase{"figure5", figure("figure5_plane_onto_sphere.json")},
                                           LedgerCase{"dragged_explicit", dragged("explicit")},
                                           LedgerCase{"dragged_paper", dragged("paper")},
                                           LedgerCase{"dragged_quasi_newton", dragged("quasi_newton")}),
                         [](const auto& p) { return std::string(p.param.name); });

TEST_P(LedgerEntries, EqualASeparateEvaluation) {
  const auto p = testing::problem_from_json(GetParam().json, std::string(MALHA_DATA_DIR) + "/scenes/t.json");
  Simulation sim(p);
  State s = p->initial_state();
  double handles = 0;
  const bool contact = !p->obstacles.empty();
  for (int k = 0; k < 100; ++k) {
    const State before = s;
    sim.advance(s);
    const EnergyLedger& e = sim.energy().ledger();
    const double stretch = p->elastic->stretch_energy(s.R), bending = p->elastic->bending_energy(s.R);
    ASSERT_GT(stretch, 0);
    EXPECT_NEAR(e.stretch, stretch, 1e-12 * stretch) << "step " << k;
    EXPECT_NEAR(e.bending, bending, 1e-12 * std::abs(bending) + 1e-300) << "step " << k;
    if (contact) continue;  // substeps: the handles' work is per substep
    // m a + c v + e - F at every handle, e the mean of the elastic forces at both ends.
    const double dt = s.t - before.t;
    const Points e0 = p->elastic->elastic_force(before.R), e1 = p->elastic->elastic_force(s.R);
    const Points F = p->loads.force(before.R);
    for (const FixedPoint& f : p->fixed.points()) {
      if (!f.path.moves()) continue;
      const Eigen::Index i = f.dof;
      const Eigen::RowVector3d v_mean = 0.5 * (before.V.row(i) + s.V.row(i));
      const Eigen::RowVector3d push = p->mass[i] * (s.V.row(i) - before.V.row(i)) / dt + p->damping[i] * v_mean +
                                      0.5 * (e0.row(i) + e1.row(i)) - F.row(i);
      handles += push.dot(s.R.row(i) - before.R.row(i));
    }
    EXPECT_NEAR(e.handle_work, handles, 1e-12 * std::abs(handles) + 1e-300) << "step " << k;
  }
  if (!contact && std::string(GetParam().name).rfind("dragged", 0) == 0) {
    EXPECT_GT(std::abs(handles), 0) << "no handle work: nothing tested";
  }
}

}  // namespace
}  // namespace malha
