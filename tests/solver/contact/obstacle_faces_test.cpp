// Mesh obstacles' faces in the self-contact pass: a sheet on a mesh slab whose samples never
// reach it rests at the thickness with every integrator and creates no energy, and slides on
// it by Coulomb's law with the obstacle's own friction. (obstacle_faces_cgal_test.cpp checks a
// thin blade against CGAL.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "malha/solver/contact/obstacle_faces.hpp"
#include "malha/solver/parallel.hpp"
#include "malha/solver/simulation.hpp"
#include "tests/solver/contact/box_mesh.hpp"
#include "tests/solver/contact/restore_check.hpp"
#include "tests/solver/problems.hpp"

namespace malha {
namespace {

constexpr double kTop = -0.0105;  // the slab's top face, just over h below the sheet

struct Slide {
  State state;
  double min_separation = HUGE_VAL;
  double residual_and_contact = 0;  // the ledger's residual plus contact work
  long close_pairs = 0;
};

// An 11 x 11 sheet 30 cm wide dropped onto a 50 cm slab whose samples (epsilon 4 mm, reach
// 7.2 mm) stop short of h = 1 cm: only the slab's faces hold the sheet. Gravity tilted by
// `degrees` about z; the slab's `friction`; the surface's own friction 0.
std::shared_ptr<const Problem> slab_scene(const std::string& integrator, double dt, double degrees, double friction) {
  const double a = degrees * M_PI / 180, g = 9.8;
  const std::string slab = testing::box_obj({-0.25, -0.05, -0.25}, {0.25, kTop, 0.25}, "obstacle_faces_slab");
  return testing::problem_from_json(
      R"({"surface": {"kind": "plane", "rows": 11, "cols": 11, "width": 0.3, "length": 0.3},
      "material": {"metric": "physical", "eta": 1, "xi": 0.0005, "density": 0.1, "damping": 0},
      "integrator": ")" + integrator + R"(", "dt": )" + std::to_string(dt) + R"(,
      "gravity": [)" + std::to_string(g * std::sin(a)) + ", " + std::to_string(-g * std::cos(a)) + R"(, 0],
      "obstacles": [{"kind": "mesh", "file": ")" + slab + R"(", "epsilon": 0.004, "friction": )" + std::to_string(friction) + R"(}],
      "self_collision": {"thickness": 0.01, "friction": 0}})");
}

Slide slide(const std::string& integrator, double dt, double T, double degrees, double friction) {
  const auto p = slab_scene(integrator, dt, degrees, friction);
  Simulation sim(p);
  Slide s;
  s.state = p->initial_state();
  for (long k = 0; k < std::lround(T / dt); ++k) {
    sim.advance(s.state);
    s.min_separation = std::min(s.min_separation, sim.last_step().min_separation);
    s.close_pairs = std::max(s.close_pairs, sim.last_step().close_pairs);
  }
  const EnergyLedger& e = sim.energy().ledger();
  s.residual_and_contact = e.residual + e.contact_work;
  return s;
}

TEST(ObstacleFaces, ASheetRestsOnAMeshSlabAtTheThicknessWithEveryIntegrator) {
  for (const auto& [integrator, dt] : {std::pair{"explicit", 0.0005}, {"paper", 0.002}, {"quasi_newton", 0.002},
                                       {"implicit", 0.002}}) {
    SCOPED_TRACE(integrator);
    const Slide s = slide(integrator, dt, 0.4, 0, 0);
    const double gap = s.state.R.col(1).mean() - kTop;
    std::printf("%-12s gap %.5f m (h 0.01), least separation %.5f, residual + contact work %.2e J\n", integrator, gap,
                s.min_separation, s.residual_and_contact);
    EXPECT_GT(s.close_pairs, 100) << "the sheet touches the slab";
    EXPECT_GE(s.min_separation, 0.005) << "the guarantee, h / 2";
    EXPECT_NEAR(gap, 0.01, 5e-5);
    EXPECT_LE(s.residual_and_contact, 1e-9) << "no energy created";
  }
}

TEST(ObstacleFaces, ASheetHoldsOnAMeshSlabBelowItsFrictionAngleAndSlidesAbove) {
  // The obstacle's friction 0.3, not self-contact's 0: held at 10 degrees (tan 10 = 0.18),
  // sliding at 25 degrees at g (sin a - mu cos a), and at g sin a without friction.
  const double g = 9.8;
  for (const auto& [degrees, friction] : {std::pair{10.0, 0.3}, {25.0, 0.3}, {10.0, 0.0}}) {
    SCOPED_TRACE(std::to_string(degrees) + " degrees, mu " + std::to_string(friction));
    const double a = degrees * M_PI / 180, expected = std::max(0.0, g * (std::sin(a) - friction * std::cos(a)));
    const Slide early = slide("explicit", 0.0005, 0.1, degrees, friction), late = slide("explicit", 0.0005, 0.3, degrees, friction);
    const double measured = (late.state.V.col(0).mean() - early.state.V.col(0).mean()) / 0.2;
    const double slip = late.state.R.col(0).mean() - early.state.R.col(0).mean();
    std::printf("%4.0f degrees, mu %.1f: acceleration %.4f m/s^2 (Coulomb %.4f), slip %.5f m\n", degrees, friction, measured,
                expected, slip);
    if (expected == 0) {
      EXPECT_LT(std::abs(slip), 1e-5);
    } else {
      EXPECT_NEAR(measured, expected, 0.002);
    }
  }
}

TEST(ObstacleFaces, ARestoredSimulationSlidingOnASlabContinuesWithTheSameBits) {
  // The pass's caches (its near list over the slab's vertices too) are not in a snapshot.
  const State s = testing::expect_restored_run_matches(slab_scene("explicit", 0.0005, 25, 0.3), 200, 200, 100);
  EXPECT_GT(s.V.col(0).mean(), 0.2) << "sliding";
}

TEST(ObstacleFaces, ThePassGivesTheSameBitsOnOneTwoAndFourThreads) {
  if (!threaded_build()) GTEST_SKIP() << "built without OpenMP: one thread only";
  // A 65 x 65 sheet 6.5 mm over a slab whose samples (reach 5.4 mm) stop short of h = 6 mm:
  // some 4k close pairs within a few steps, more than one thread takes alone, for the pass
  // and its broad phase.
  const std::string slab = testing::box_obj({-0.4, -0.05, -0.4}, {0.4, -0.0065, 0.4}, "obstacle_faces_wide_slab");
  const auto p = testing::problem_from_json(
      R"({"surface": {"kind": "plane", "rows": 65, "cols": 65, "width": 0.6, "length": 0.6},
      "material": {"metric": "physical", "eta": 1, "xi": 0.0005, "density": 0.1, "damping": 0},
      "integrator": "quasi_newton", "dt": 0.002, "gravity": [2, -9.8, 1],
      "obstacles": [{"kind": "mesh", "file": ")" + slab + R"(", "epsilon": 0.003, "friction": 0.3}],
      "self_collision": {"thickness": 0.006, "friction": 0.2}})");
  auto run = [&](int threads) {
    set_threads(threads);
    Simulation sim(p);
    State s = p->initial_state();
    long pairs = 0;
    for (int k = 0; k < 12; ++k) {
      sim.advance(s);
      pairs = std::max(pairs, sim.last_step().close_pairs);
    }
    set_threads(1);
    EXPECT_GT(pairs, 4096) << "enough pairs to be split; the sheet at " << s.R.col(1).mean();
    return s;
  };
  const State one = run(1);
  for (int t : {2, 4}) {
    const State many = run(t);
    EXPECT_TRUE(one.R == many.R && one.V == many.V) << t << " threads";
  }
}

TEST(ObstacleFaces, ASolidsStepCarriesItsVerticesWhereItsPathPutsThem) {
  // A slab that turns 0.5 rad about y and moves 10 cm along x in one second: over any interval
  // its step [A | b] takes each vertex from where the path puts it at the start to where it
  // puts it at the end (a zone it holds moves by the same map).
  const std::string slab = testing::box_obj({-0.25, -0.05, -0.25}, {0.25, kTop, 0.25}, "obstacle_faces_slab");
  const auto p = testing::problem_from_json(R"({"surface": {"kind": "plane", "rows": 3, "cols": 3, "width": 0.3, "length": 0.3},
      "obstacles": [{"kind": "mesh", "file": ")" + slab + R"(", "epsilon": 0.004,
                     "path": [[0, 0, 0, 0, 0, 0, 0], [1, 0.1, 0, 0, 0, 0.5, 0]]}]})");
  const Points R = p->rest;
  for (const auto& [t0, t1] : {std::pair{0.0, 0.05}, {0.3, 0.35}, {0.2, 0.9}}) {
    const Points X0 = with_contact_faces(R, p->obstacles, t0), X1 = with_contact_faces(R, p->obstacles, t1);
    ASSERT_EQ(X0.rows(), R.rows() + 8);
    const std::vector<SolidStep> steps = contact_face_steps(p->obstacles, t0, t1);
    ASSERT_EQ(steps.size(), 1u);
    EXPECT_GT((X1 - X0).bottomRows(8).cwiseAbs().maxCoeff(), 0.005) << "it moves";
    for (Eigen::Index v = R.rows(); v < X0.rows(); ++v) {
      const Vec3 x0 = X0.row(v).transpose();
      const Vec3 moved = x0 + steps[0].leftCols<3>() * x0 + steps[0].col(3);
      EXPECT_LT((moved - X1.row(v).transpose()).norm(), 1e-14) << "vertex " << v - R.rows() << " from " << t0 << " to " << t1;
    }
    EXPECT_EQ(X0.topRows(R.rows()), R) << "the surface's rows are R";
  }
}

TEST(ObstacleFaces, AThicknessLargerThanTheStartsGapToAMeshObstacleIsRefusedNamingIt) {
  // The sheet starts 10.5 mm above the slab: h = 2 cm would push it off at the first step.
  const std::string slab = testing::box_obj({-0.25, -0.05, -0.25}, {0.25, kTop, 0.25}, "obstacle_faces_slab");
  try {
    testing::problem_from_json(R"({"surface": {"kind": "plane", "rows": 5, "cols": 5, "width": 0.3, "length": 0.3},
        "obstacles": [{"kind": "mesh", "file": ")" + slab + R"(", "epsilon": 0.004}],
        "self_collision": {"thickness": 0.02}})");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("self_collision.thickness"), std::string::npos) << what;
    EXPECT_NE(what.find("0.0105"), std::string::npos) << what;
    EXPECT_NE(what.find(" of obstacles[0]"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace malha
