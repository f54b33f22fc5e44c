// Initial conditions (solver/initial_conditions.hpp) and what they let the tests check: a
// free surface keeps its momentum, a spinning one its angular momentum (exactly with the
// explicit scheme, at the integrators' own order otherwise), and a scene turned rigidly, its
// start included, runs turned.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <tuple>

#include "malha/io/mesh_io.hpp"
#include "malha/io/scene.hpp"
#include "malha/solver/simulation.hpp"
#include "tests/solver/problems.hpp"

namespace malha {
namespace {

Eigen::RowVector3d momentum(const Problem& p, const State& s) { return p.mass.transpose() * s.V; }

Eigen::RowVector3d angular_momentum(const Problem& p, const State& s) {
  Eigen::RowVector3d L = Eigen::RowVector3d::Zero();
  for (Eigen::Index i = 0; i < s.R.rows(); ++i) L += p.mass[i] * s.R.row(i).cross(s.V.row(i));
  return L;
}

State run_for(const std::shared_ptr<const Problem>& p, long steps) {
  Simulation sim(p);
  State x = p->initial_state();
  for (long k = 0; k < steps; ++k) sim.advance(x);
  return x;
}

const char* const kIntegrators[] = {"explicit", "paper", "implicit", "quasi_newton"};

// A free 9 x 9 sheet, no gravity and no damping, with the integrator's own settings.
std::string free_sheet(const std::string& integrator, double dt, const std::string& initial, const std::string& material = "") {
  return R"({"surface": {"kind": "plane", "rows": 9, "cols": 9}, "gravity": [0, 0, 0],
    "material": {"eta": 0.3, "density": 0.02, "damping": 0)" + material + R"(}, "integrator": ")" + integrator +
         R"(", "dt": )" + std::to_string(dt) + R"(, "initial": )" + initial + "}";
}

// |L(T) - L(0)| / |L(0)| after 0.5 s of a sheet spinning about a tilted axis and drifting.
double angular_momentum_drift(const std::string& integrator, double dt, bool bending, const char* scheme = nullptr) {
  std::string json = free_sheet(integrator, dt, R"({"angular_velocity": [0.5, 2, 0.3], "velocity": [0.1, 0, 0]})",
                                bending ? R"(, "xi": 0.001)" : "");
  if (scheme) json.insert(json.rfind('}'), std::string(R"(, "time_scheme": ")") + scheme + "\"");
  const auto p = testing::problem_from_json(json);
  const State s0 = p->initial_state(), s = run_for(p, std::lround(0.5 / dt));
  EXPECT_LT((momentum(*p, s) - momentum(*p, s0)).norm(), 1e-11 * momentum(*p, s0).norm()) << "momentum";
  return (angular_momentum(*p, s) - angular_momentum(*p, s0)).norm() / angular_momentum(*p, s0).norm();
}

TEST(InitialConditions, AFreeSpinningSheetKeepsItsMomentaAsEachIntegratorShould) {
  // Linear momentum to rounding with every integrator (internal forces sum to zero). Angular
  // momentum: exactly with the explicit scheme and stretch alone (measured 1.4e-16); with
  // bending its force, taken at the state's own normals, is not quite a rotation's gradient and
  // turns the sheet by a torque (2.2e-6 of L in 0.5 s, whatever dt). The implicit schemes lose
  // it at their order: backward Euler and the paper's scheme 7.4e-3 -> 3.7e-3 (order 1.00,
  // 0.99), BDF2 1.13e-4 -> 2.84e-5 (order 1.99), implicit and quasi-Newton alike.
  EXPECT_LT(angular_momentum_drift("explicit", 0.004, false), 1e-14);
  EXPECT_NEAR(angular_momentum_drift("explicit", 0.004, true), 2.24e-6, 0.1e-6);
  struct Case {
    const char* integrator;
    const char* scheme;
    double coarse, order;
  };
  for (const Case& c : {Case{"paper", nullptr, 7.305e-3, 0.99}, Case{"implicit", nullptr, 7.427e-3, 1.00},
                        Case{"implicit", "bdf2", 1.129e-4, 1.99}, Case{"quasi_newton", "bdf2", 1.127e-4, 1.99}}) {
    SCOPED_TRACE(std::string(c.integrator) + " " + (c.scheme ? c.scheme : ""));
    const double coarse = angular_momentum_drift(c.integrator, 0.004, true, c.scheme);
    const double fine = angular_momentum_drift(c.integrator, 0.002, true, c.scheme);
    EXPECT_NEAR(coarse, c.coarse, 0.02 * c.coarse);
    EXPECT_NEAR(std::log2(coarse / fine), c.order, 0.15);
  }
}

std::string json_vec(const Eigen::Vector3d& v) {
  char out[128];
  std::snprintf(out, sizeof out, "[%.17g, %.17g, %.17g]", v.x(), v.y(), v.z());
  return out;
}

// A bent, spinning, falling sheet for 0.3 s, and the same scene turned by Q: its start (a
// shape file of the turned rest), its velocities and gravity. The largest gap between the
// turned run's nodes and the first run's turned, over the sheet's size.
double turned_gap(const std::string& integrator, double dt) {
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, -2, 2).normalized()).toRotationMatrix();
  const Eigen::Vector3d g(0, -9.8, 0), v(0.2, 0.1, 0), w(0.3, 1.5, -0.4);
  auto scene = [&](const Eigen::Matrix3d& T, const std::string& shape) {
    return R"({"surface": {"kind": "plane", "rows": 9, "cols": 9}, "gravity": )" + json_vec(T * g) +
           R"(, "material": {"eta": 0.3, "xi": 0.001, "density": 0.02, "damping": 0.05}, "integrator": ")" + integrator +
           R"(", "dt": )" + std::to_string(dt) + R"(, "initial": {"velocity": )" + json_vec(T * v) + R"(, "angular_velocity": )" +
           json_vec(T * w) + shape + "}}";
  };
  const auto a = testing::problem_from_json(scene(Eigen::Matrix3d::Identity(), ""));
  const std::string file = (std::filesystem::temp_directory_path() / "malha_initial_turned.obj").string();
  io::write_mesh(file, a->output_frame(a->rest * Q.transpose()));
  const auto b = testing::problem_from_json(scene(Q, R"(, "shape": ")" + file + "\""));
  const long steps = std::lround(0.3 / dt);
  const State ra = run_for(a, steps), rb = run_for(b, steps);
  const double size = (a->rest.colwise().maxCoeff() - a->rest.colwise().minCoeff()).norm();
  EXPECT_GT((ra.R - a->rest).cwiseAbs().maxCoeff(), 0.1 * size) << "it moved";
  return (rb.R - ra.R * Q.transpose()).cwiseAbs().maxCoeff() / size;
}

TEST(InitialConditions, ASceneTurnedWithItsStartRunsTurned) {
  // Each integrator at its default tolerance; measured 5.5e-16 (explicit), 2.6e-10 (paper),
  // 1.5e-8 (implicit), 1.9e-15 (quasi-Newton) of the size: rounding, and the stopping tests of
  // the paper's conjugate gradients and of Newton, which a turned scene meets at other iterates.
  for (const auto& [integrator, dt, bound] : {std::tuple<const char*, double, double>{"explicit", 0.001, 2e-15},
                                              {"paper", 0.005, 8e-10}, {"implicit", 0.005, 5e-8}, {"quasi_newton", 0.005, 6e-15}}) {
    SCOPED_TRACE(integrator);
    EXPECT_LT(turned_gap(integrator, dt), bound);
  }
}

std::string error_of(const std::string& json, const std::string& name = "t.json") {
  try {
    io::build_problem(io::parse_scene(json, name));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(InitialConditions, AShapeMustFitTheSurfaceAndItsFixedPoints) {
  const std::string dir = std::filesystem::temp_directory_path().string();
  const auto sheet = testing::problem_from_json(R"({"surface": {"kind": "plane", "rows": 3, "cols": 3}})");
  const std::string moved = dir + "/malha_initial_moved.obj", small = dir + "/malha_initial_small.obj";
  io::write_mesh(moved, sheet->output_frame(sheet->rest.rowwise() + Eigen::RowVector3d(0, 0.1, 0)));
  PolygonSoup triangle;
  triangle.positions = Eigen::MatrixX3d::Identity(3, 3);
  triangle.add_face({0, 1, 2});
  io::write_mesh(small, triangle);
  const std::string plate = R"({"surface": {"kind": "plane", "rows": 3, "cols": 3}, )";
  EXPECT_EQ(error_of(plate + R"("initial": {"shape": ")" + small + R"("}})"),
            "t.json: initial.shape: has 3 vertices (" + small + ") for 9 in the surface's frame layout");
  EXPECT_EQ(error_of(plate + R"("fixed": [{"node": [0, 0]}], "initial": {"shape": ")" + moved + R"("}})"),
            "t.json: initial.shape: moves vertex 0, which is fixed, from where its path starts");
  EXPECT_EQ(error_of(plate + R"("initial": {"shape": ")" + moved + R"("}})"), "") << "free: a start 0.1 m up";
  EXPECT_NE(error_of(plate + R"("initial": {"shape": "absent.obj"}})").find("absent.obj"), std::string::npos);
  // A welded seam's copies are one node: a shape that tears them apart is refused.
  const std::string seams = std::string(MALHA_DATA_DIR) + "/uv_sphere_seams.obj";
  PolygonSoup torn = io::read_mesh(seams);
  const auto sphere = testing::problem_from_json(R"({"surface": {"mesh": ")" + seams + R"("}})");
  ASSERT_LT(sphere->rest.rows(), torn.positions.rows());
  std::vector<int> copies(static_cast<std::size_t>(sphere->rest.rows()), 0);
  Eigen::Index second = -1;
  for (Eigen::Index v = 0; v < torn.positions.rows() && second < 0; ++v)
    if (++copies[sphere->output_dof[static_cast<std::size_t>(v)]] == 2) second = v;
  torn.positions(second, 0) += 0.01;
  const std::string torn_file = dir + "/malha_initial_torn.obj";
  io::write_mesh(torn_file, torn);
  const std::string msg = error_of(R"({"surface": {"mesh": ")" + seams + R"("}, "initial": {"shape": ")" + torn_file + R"("}})");
  EXPECT_NE(msg.find("initial.shape: entries"), std::string::npos) << msg;
  EXPECT_NE(msg.find("are one node (a welded seam) and differ"), std::string::npos) << msg;
}

TEST(InitialConditions, APerNodeVelocityAddsToTheUniformOne) {
  // A 2 x 2 sheet: node 3 (the last) gets 1 m/s more along z on top of the uniform 0.2 along
  // y; every node moves at 0.5 along x. Then, free and undamped, the sheet carries exactly the
  // momentum the field gave it while its elastic forces shake node 3's push through it.
  const auto p = testing::problem_from_json(R"({"surface": {"kind": "plane", "rows": 2, "cols": 2}, "gravity": [0, 0, 0],
    "material": {"damping": 0}, "integrator": "explicit", "dt": 0.001, "initial": {"velocity": {"per_node": [[0.5, 0.2, 0],
    [0.5, 0.2, 0], [0.5, 0.2, 0], [0.5, 0.2, 1]]}}})");
  const State s = p->initial_state();
  const Eigen::Index last = p->grid->vertex(1, 1).idx();
  for (Eigen::Index i = 0; i < 4; ++i) {
    EXPECT_EQ(s.V(i, 0), 0.5);
    EXPECT_EQ(s.V(i, 2), i == last ? 1.0 : 0.0);
  }
  const State later = run_for(p, 200);
  const Eigen::RowVector3d given = momentum(*p, s);
  EXPECT_NEAR(given.z(), p->mass[last], 1e-15);
  EXPECT_LT((momentum(*p, later) - given).norm(), 1e-14);
  EXPECT_GT((later.V.col(2).array() - later.V(last, 2)).abs().maxCoeff(), 0.01) << "the push spread to other nodes";
}

}  // namespace
}  // namespace malha
