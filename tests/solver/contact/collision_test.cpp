// Collisions against sampled obstacles: resting contact, no tunnelling, sampled versus
// implicit force, orientation independence, friction, and bad obstacle input.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <filesystem>

#include "malha/io/mesh_io.hpp"
#include "malha/solver/simulation.hpp"
#include "tests/solver/contact/box_mesh.hpp"
#include "tests/solver/problems.hpp"
#include "malha/topology/surface.hpp"

namespace malha {
namespace {

std::string data(const std::string& name) { return std::string(MALHA_DATA_DIR) + "/" + name; }

struct RunResult {
  std::shared_ptr<const Problem> setup;
  State state;
  double min_distance = 0;
  long extra_substeps = 0;
};

// Runs a scene, calling `each` after every step.
template <class Each>
RunResult run_scene(const std::string& json, const std::string& file, long steps, Each each) {
  RunResult r{testing::problem_from_json(json, file), State{}, 0, 0};
  Simulation sim(r.setup);
  r.state = r.setup->initial_state();
  for (long k = 0; k < steps; ++k) {
    sim.advance(r.state);
    each(r.state);
  }
  r.min_distance = sim.min_obstacle_distance();
  r.extra_substeps = sim.extra_substeps();
  return r;
}
RunResult run_scene(const std::string& json, long steps) {
  return run_scene(json, "test.json", steps, [](const State&) {});
}

TEST(Collision, Figure5PlaneComesToRestAboveTheSphere) {
  const std::string json = io::read_file(data("scenes/figure5_plane_onto_sphere.json"));
  const RunResult r = run_scene(json, data("scenes/figure5_plane_onto_sphere.json"), 1200, [](const State&) {});
  const Obstacle& sphere = r.setup->obstacles[0];
  const double eps = sphere.parameters().epsilon;
  EXPECT_GT(r.min_distance, 0.0) << "a node went inside the sphere";
  // At rest: kinetic energy gone, the closest node sits about epsilon above the surface.
  const double ke = testing::kinetic_energy(*r.setup, r.state.V);
  EXPECT_LT(ke, 1e-4);
  const double rest_gap = Collisions(r.setup->obstacles).min_distance(r.state.R, r.state.t);
  EXPECT_GT(rest_gap, 0.5 * eps);
  EXPECT_LT(rest_gap, 2.0 * eps);
  // Where gravity says: the node nearest the sphere lies on its upper cap.
  const Eigen::Vector3d c(0.0, -0.35, 0.0);
  Eigen::Index nearest = 0;
  (r.state.R.rowwise() - c.transpose()).rowwise().norm().minCoeff(&nearest);
  const Eigen::Vector3d up = (Eigen::Vector3d(r.state.R.row(nearest).transpose()) - c).normalized();
  EXPECT_GT(up.y(), 0.8) << "contact at direction " << up.transpose();
  for (const FixedPoint& p : r.setup->fixed.points()) EXPECT_EQ(r.state.R.row(p.dof), r.setup->rest.row(p.dof));
}

TEST(Collision, FastSheetDoesNotTunnelThroughAThinPlate) {
  // 40 m/s towards a single layer of samples: 0.2 m (ten epsilons) per scene step.
  const std::string json = R"({
    "surface": {"kind": "plane", "rows": 9, "cols": 9, "width": 0.5, "length": 0.5},
    "material": {"density": 0.02, "damping": 0.04}, "dt": 0.005, "initial_velocity": [0, -40, 0],
    "obstacles": [{"kind": "plane", "point": [0, -0.5, 0], "normal": [0, 1, 0], "size": 2, "epsilon": 0.02}] })";
  double lowest = 1e9;
  const RunResult r = run_scene(json, "t.json", 80, [&](const State& s) { lowest = std::min(lowest, s.R.col(1).minCoeff()); });
  EXPECT_GT(lowest, -0.5) << "a node passed the plate";
  EXPECT_GT(r.min_distance, 0.0);
  EXPECT_GT(r.extra_substeps, 0) << "the steps near the plate were subdivided";
  // Stopped by the plate: after 0.4 s no node is still falling anywhere near 40 m/s.
  EXPECT_GT(r.state.V.col(1).minCoeff(), -2.0) << "fastest downward speed " << -r.state.V.col(1).minCoeff();
}

TEST(Collision, SampledAndImplicitSphereForcesRestAlike) {
  auto scene = [](const char* force) {
    return std::string(R"({
      "surface": {"kind": "plane", "rows": 11, "cols": 11},
      "material": {"density": 0.02, "damping": 0.2}, "dt": 0.005,
      "fixed": [{"node": [0, 0]}, {"node": [10, 10]}],
      "obstacles": [{"kind": "sphere", "center": [0, -0.35, 0], "radius": 0.3, "epsilon": 0.02,
                     "spacing": 0.01, "force": ")") + force + R"("}] })";
  };
  const RunResult a = run_scene(scene("samples"), 600), b = run_scene(scene("terzopoulos"), 600);
  const double diff = (a.state.R - b.state.R).rowwise().norm().maxCoeff();
  EXPECT_LT(diff, 0.02) << "resting shapes differ by " << diff;
  EXPECT_GT(a.min_distance, 0.0);
  EXPECT_GT(b.min_distance, 0.0);
}

TEST(Collision, FlippedObstacleMeshCollidesTheSame) {
  auto scene = [](const std::string& file) {
    return R"({"surface": {"kind": "plane", "rows": 9, "cols": 9},
      "material": {"density": 0.02, "damping": 0.1}, "dt": 0.005, "fixed": [{"node": [0, 0]}],
      "obstacles": [{"kind": "mesh", "file": ")" + file + R"(", "epsilon": 0.03,
                     "path": [[0, 0, -1.2, 0]]}] })";
  };
  const RunResult a = run_scene(scene(data("uv_sphere_seams.obj")), 300);
  const RunResult b = run_scene(scene(testing::flipped_copy("uv_sphere_seams.obj")), 300);
  EXPECT_GT(a.min_distance, 0.0);
  EXPECT_NEAR(a.min_distance, b.min_distance, 1e-9);
  EXPECT_LT((a.state.R - b.state.R).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(Collision, TerzopoulosForceDependsOnTheSurfacesOrientationMalhasDoesNot) {
  // Nodes hovering 1 cm above a plate (contact zone), with the surface's normals pointing away
  // from it (up) or towards it (down, a flipped mesh).
  ContactParameters p;
  Points R(3, 3);
  R << 0, 0.03, 0, 0.1, 0.03, 0.05, -0.07, 0.03, 0.02;
  const Points V = Points::Zero(3, 3), F = Points::Zero(3, 3);
  const Eigen::VectorXd m = Eigen::VectorXd::Ones(3);
  Points up = Points::Zero(3, 3);
  up.col(1).setOnes();
  const Points down = -up;
  p.force = ContactForce::samples;
  const Collisions malha({Obstacle::plane({0, 0, 0}, {0, 1, 0}, 1.0, p)});
  p.force = ContactForce::terzopoulos;
  const Collisions terzopoulos({Obstacle::plane({0, 0, 0}, {0, 1, 0}, 1.0, p)});
  const Points a = malha.forces(R, V, m, F, up, 0, 0.01), b = malha.forces(R, V, m, F, down, 0, 0.01);
  EXPECT_EQ(a, b) << "the sample force ignores the surface's orientation";
  EXPECT_GT(a.col(1).minCoeff(), 0.0) << "and pushes every node away from the plate";
  const Points c = terzopoulos.forces(R, V, m, F, up, 0, 0.01), d = terzopoulos.forces(R, V, m, F, down, 0, 0.01);
  EXPECT_GT(c.col(1).minCoeff(), 0.0);
  EXPECT_LT(d.col(1).maxCoeff(), 0.0) << "Terzopoulos's force pulls a surface facing the obstacle into it";
  // Both forms agree on the magnitude where they see the same distance.
  EXPECT_NEAR(a(0, 1), c(0, 1), 1e-9 * c(0, 1));
}

// Displacement along the slope of a sheet resting on a plate tilted by `degrees` (gravity
// tilted instead), friction coefficient 0.5: tan(26.6 deg) = 0.5.
double slide(double degrees) {
  const double th = degrees * 3.14159265358979 / 180;
  const std::string json = R"({"surface": {"kind": "plane", "rows": 7, "cols": 7, "width": 0.3, "length": 0.3},
    "material": {"density": 0.02, "damping": 0.04}, "dt": 0.005,
    "gravity": [)" + std::to_string(9.8 * std::sin(th)) + ", " + std::to_string(-9.8 * std::cos(th)) + R"(, 0],
    "obstacles": [{"kind": "plane", "point": [0, -0.0295, 0], "normal": [0, 1, 0], "size": 3,
                   "epsilon": 0.02, "friction": 0.5}] })";
  const RunResult r = run_scene(json, 300);
  return (r.state.R.col(0) - r.setup->rest.col(0)).mean();
}

TEST(Collision, FrictionHoldsBelowTheFrictionAngleAndSlidesAbove) {
  const double stuck = slide(15), sliding = slide(40);
  EXPECT_LT(std::abs(stuck), 0.005) << "below the friction angle the sheet moved " << stuck;
  EXPECT_GT(sliding, 0.1) << "above the friction angle the sheet should slide; moved " << sliding;
}

TEST(Collision, RigidMotionMapsPointsAndVelocities) {
  const double pi = 3.14159265358979323846;
  const Eigen::Vector3d pivot(1, 0, 0);
  const RigidMotion m({0, 1}, {Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 2, 0)},
                      {Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, pi / 2)}, pivot);
  const Eigen::Vector3d p(2, 0, 0);
  EXPECT_LT((m.to_world(m.to_local(p, 0.3), 0.3) - p).norm(), 1e-12);
  // At t = 1 a quarter turn about z through the pivot, lifted by 2.
  EXPECT_LT((m.to_world(p, 1.0) - Eigen::Vector3d(1, 3, 0)).norm(), 1e-12);
  EXPECT_LT((m.to_world(p, 5.0) - m.to_world(p, 1.0)).norm(), 1e-12) << "held after the last keyframe";
  // Velocity of a material point: omega x r plus the translation rate.
  const Eigen::Vector3d w = m.to_world(p, 0.5);
  const Eigen::Vector3d expected = Eigen::Vector3d(0, 0, pi / 2).cross(w - (pivot + Eigen::Vector3d(0, 1, 0))) + Eigen::Vector3d(0, 2, 0);
  EXPECT_LT((m.velocity(w, 0.5, 1e-6) - expected).norm(), 1e-4);
}

TEST(Collision, TurntableCarriesASheetByFriction) {
  // A small sheet resting off-axis on a plate that turns half a revolution about y in 2 s.
  auto scene = [](double friction) {
    return R"({"surface": {"kind": "plane", "rows": 5, "cols": 5, "width": 0.2, "length": 0.2},
      "material": {"density": 0.02, "damping": 0.04}, "dt": 0.005,
      "obstacles": [{"kind": "plane", "point": [-0.5, -0.0295, 0], "normal": [0, 1, 0], "size": 3,
                     "epsilon": 0.02, "friction": )" + std::to_string(friction) + R"(,
                     "path": [[0, 0, 0, 0, 0, 0, 0], [2, 0, 0, 0, 0, 3.14159265358979, 0]]}] })";
  };
  // The sheet is centred at x = 0, 0.5 from the turntable's axis at x = -0.5.
  const RunResult carried = run_scene(scene(1.0), 440), slipping = run_scene(scene(0.0), 440);
  const double x_carried = carried.state.R.col(0).mean(), x_slipping = slipping.state.R.col(0).mean();
  EXPECT_LT(x_carried, -0.8) << "half a turn about x = -0.5 takes x = 0 to x = -1";
  EXPECT_GT(x_slipping, -0.1) << "without friction the plate turns under the sheet";
  EXPECT_GT(carried.min_distance, 0.0);
}

TEST(Collision, BadObstacleInputIsAClearError) {
  ContactParameters p;
  p.epsilon = 0;
  EXPECT_THROW(Obstacle::sphere({0, 0, 0}, 1, p), Error);
  p.epsilon = 0.01;
  try {
    Obstacle::plane({0, 0, 0}, {0, 1, 0}, 1.0, p, 0.05);
    FAIL() << "spacing 0.05 for epsilon 0.01 is too sparse";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("too sparse"), std::string::npos) << e.what();
  }
  const Surface cube = build_surface(io::read_mesh(data("cube.off")));
  try {
    Obstacle::mesh(cube.mesh, cube.positions, p, 0, true);
    FAIL() << "the cube's vertices alone are far too sparse for epsilon 0.01";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("too sparse"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Obstacle::mesh(HalfedgeMesh(), Points(0, 3), p), Error);
  // Obstacles too large for their spacing are refused with the count, not sampled sparsely
  // after an overflow (a 1e8 m plate used to get a handful of samples) or until memory runs out.
  for (auto make : {std::function<void()>([&] { Obstacle::plane({0, 0, 0}, {0, 1, 0}, 1e8, p); }),
                    std::function<void()>([&] {
                      ContactParameters tiny;
                      tiny.epsilon = 1e-300;
                      Obstacle::sphere({0, 0, 0}, 1, tiny);
                    })}) {
    try {
      make();
      FAIL() << "a sample count beyond the limit must be refused";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("more than the limit"), std::string::npos) << e.what();
    }
  }
  const std::string msg = [] {
    try {
      testing::problem_from_json(R"({"surface": {}, "obstacles": [{"kind": "sphere", "epsilon": -1}]})", "o.json");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  }();
  EXPECT_NE(msg.find("obstacles[0].epsilon"), std::string::npos) << msg;
}

TEST(Collision, ANodeBesideABoxEdgeIsAsFarAsItIs) {
  // A box whose top face is 0.4 mm below the sheet's plane and whose side is 8 cm beside it:
  // the sample nearest to a node is on the top face's edge, whose tangent plane alone puts the
  // node within 0.4 mm of the box. Its distance is 8 cm, and a sheet sliding fast past the
  // box needs no substeps (it used to be split into thousands).
  const std::string box = testing::box_obj({-0.4, -0.2, -0.3}, {-0.18, -0.0004, 0.3}, "collision_box_beside");
  const std::string json = R"({"surface": {"kind": "plane", "rows": 5, "cols": 5, "width": 0.2, "length": 0.2},
    "gravity": [0, 0, 0], "dt": 0.01, "initial_velocity": [0, 0, 2],
    "obstacles": [{"kind": "mesh", "file": ")" + box + R"(", "epsilon": 0.01}]})";
  const auto problem = testing::problem_from_json(json);
  const Obstacle& o = problem->obstacles[0];
  // (Samples are thinned to one per (epsilon/4)^3 cell, so the nearest may be a millimetre off.)
  EXPECT_NEAR(o.signed_distance({-0.1, 0, 0}, 0), 0.08, 1e-3);
  EXPECT_NEAR(o.sample_distance({-0.1, 0, 0}, 0), 0.08, 1e-3);
  EXPECT_NEAR(o.signed_distance({-0.2, -0.1, 0}, 0), -0.02, 1e-9) << "inside, the nearest face's plane";
  const RunResult r = run_scene(json, 10);
  EXPECT_EQ(r.extra_substeps, 0);
}

}  // namespace
}  // namespace malha

namespace malha {
namespace {

TEST(Collision, NoNodeEverEndsInsideAClosedObstacle) {
  // A free sheet thrown at the sphere at 20 and 40 m/s, with the paper's force and with
  // Terzopoulos's, which pulls a surface that faces the obstacle into it: at every step every
  // node is outside (the safety net's floor is epsilon / 4 outside, whichever side a node came
  // from). Before, Terzopoulos's force left a node 3.5 cm (20 m/s) and 8.1 cm (40 m/s) inside.
  for (const char* force : {"samples", "terzopoulos"})
    for (int speed : {20, 40}) {
      SCOPED_TRACE(std::string(force) + " at " + std::to_string(speed) + " m/s");
      const std::string json = R"({"surface": {"kind": "plane", "rows": 17, "cols": 17},
        "material": {"density": 0.02, "damping": 0.04}, "dt": 0.005, "initial_velocity": [0, -)" +
                               std::to_string(speed) + R"(, 0],
        "obstacles": [{"kind": "sphere", "center": [0, -0.5, 0], "radius": 0.3, "force": ")" + force + R"("}]})";
      const auto p = testing::problem_from_json(json);
      const Collisions exact(p->obstacles);
      double lowest = 1e9;
      const RunResult r = run_scene(json, "t.json", 40, [&](const State& s) { lowest = std::min(lowest, exact.min_distance(s.R, s.t)); });
      EXPECT_GT(lowest, 0.0) << "a node ended a step inside the sphere";
      EXPECT_GT(r.extra_substeps, 0);
    }
}

}  // namespace
}  // namespace malha

namespace malha {
namespace {

TEST(Collision, SubstepsAreCappedAndAFarNodeBehindAPlateNeedsNone) {
  // A sheet a metre behind a plate (on the side its normal points away from), sliding
  // sideways fast: nowhere near it, so no step is subdivided (its signed distance is -1 m; the
  // substep rule used to read that as deep contact and split each step thousands of times).
  const RunResult far = run_scene(R"({"surface": {"kind": "plane", "rows": 5, "cols": 5, "width": 0.2, "length": 0.2},
    "gravity": [0, 0, 0], "dt": 0.03, "initial_velocity": [2, 0, 0],
    "obstacles": [{"kind": "plane", "point": [0, 1, 0], "normal": [0, 1, 0], "size": 2}]})", 10);
  EXPECT_EQ(far.extra_substeps, 0);
  // The 40 m/s sheet of FastSheetDoesNotTunnelThroughAThinPlate needs about 40 substeps per
  // step at the plate: with max_substeps 5 the run stops and says why.
  const std::string json = R"({
    "surface": {"kind": "plane", "rows": 9, "cols": 9, "width": 0.5, "length": 0.5}, "max_substeps": 5,
    "material": {"density": 0.02, "damping": 0.04}, "dt": 0.005, "initial_velocity": [0, -40, 0],
    "obstacles": [{"kind": "plane", "point": [0, -0.5, 0], "normal": [0, 1, 0], "size": 2, "epsilon": 0.02}] })";
  try {
    run_scene(json, 80);
    FAIL() << "the cap must stop the run";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("more than max_substeps = 5"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace malha
