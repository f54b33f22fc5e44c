// A sampled plane is as smooth as a plane: with the default ("smooth") contact force a sheet
// on a slope obeys Coulomb's law, holding below the friction angle and sliding at
// g (sin theta - mu cos theta) above it. The paper's nearest-sample force, kept by name, sees
// the lattice of sample spheres as bumps that act as friction. On a sampled sphere the blend is
// the sphere: turning the sample lattice leaves a drape where it was.
#include <gtest/gtest.h>

#include <array>
#include <string>
#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Core>

#include "malha/solver/contact/obstacle.hpp"
#include "malha/solver/simulation.hpp"
#include "tests/solver/problems.hpp"

namespace malha {
namespace {

constexpr double kPi = 3.14159265358979323846, kG = 9.8;

// Mean slide down the slope of a 0.3 m sheet resting on a plate (gravity tilted by `degrees`
// instead, toward `heading` degrees from x in the plate), no air damping: its displacement at
// 0.2, 0.5 and 0.8 s, and at 0.8 s across the slope.
std::array<double, 4> slide(double degrees, double friction, const char* force, double heading = 0) {
  const double th = degrees * kPi / 180, ph = heading * kPi / 180;
  const Eigen::RowVector3d down(std::cos(ph), 0, std::sin(ph)), across(-std::sin(ph), 0, std::cos(ph));
  const std::string json = R"({"surface": {"kind": "plane", "rows": 7, "cols": 7, "width": 0.3, "length": 0.3},
    "material": {"density": 0.02, "damping": 0}, "dt": 0.005,
    "gravity": [)" + std::to_string(kG * std::sin(th) * down.x()) + ", " + std::to_string(-kG * std::cos(th)) + ", " +
                           std::to_string(kG * std::sin(th) * down.z()) + R"(],
    "obstacles": [{"kind": "plane", "point": [0, -0.0292, 0], "normal": [0, 1, 0], "size": 4, "force": ")" + force +
                           R"(", "epsilon": 0.02, "friction": )" + std::to_string(friction) + "}]}";
  const auto p = testing::problem_from_json(json);
  Simulation sim(p);
  State x = p->initial_state();
  std::array<double, 4> out{};
  for (int k = 1, at = 0; at < 3; ++k) {
    sim.advance(x);
    if (k != 40 + 60 * at) continue;
    const Eigen::RowVector3d moved = (x.R - p->rest).colwise().mean();
    out[static_cast<std::size_t>(at++)] = moved.dot(down);
    out[3] = moved.dot(across);
  }
  EXPECT_GT(sim.min_obstacle_distance(), 0.0) << "never through the plate";
  return out;
}

// The acceleration along the slope from three equally spaced displacements.
double acceleration(const std::array<double, 4>& s) { return (s[2] - 2 * s[1] + s[0]) / (0.3 * 0.3); }

TEST(SampledPlane, ASheetOnASlopeObeysCoulombAtTheDefaults) {
  // Measured: frictionless at 3 degrees 1.0000 of g sin theta (along the samples' rows and
  // across them at 30 degrees); at 20 degrees with mu = 0.5 (friction angle 26.6) held to the
  // bit; at 35 degrees 0.9977 of g (sin theta - mu cos theta).
  for (double heading : {0.0, 30.0}) {
    SCOPED_TRACE(heading);
    const auto free_slide = slide(3, 0, "smooth", heading);
    EXPECT_NEAR(acceleration(free_slide) / (kG * std::sin(3 * kPi / 180)), 1.0, 0.02);
    EXPECT_LT(std::abs(free_slide[3]), 1e-6) << "straight down the slope, not along the lattice";
  }
  EXPECT_LT(std::abs(slide(20, 0.5, "smooth")[2]), 1e-3) << "held below the friction angle";
  const double th = 35 * kPi / 180;
  EXPECT_NEAR(acceleration(slide(35, 0.5, "smooth")) / (kG * (std::sin(th) - 0.5 * std::cos(th))), 1.0, 0.05);
}

TEST(SampledPlane, ThePapersNearestSampleForceIsRough) {
  // The same slopes with "force": "samples": the sheet's nodes settle into the hollows between
  // sample spheres (measured: frictionless 0.0118 of g sin theta; creeping 1.8 mm in 0.8 s when
  // it should hold; sliding at 0.467 of Coulomb's rate).
  EXPECT_LT(acceleration(slide(3, 0, "samples")) / (kG * std::sin(3 * kPi / 180)), 0.05);
  EXPECT_GT(std::abs(slide(20, 0.5, "samples")[2]), 1e-3);
  const double th = 35 * kPi / 180;
  EXPECT_LT(acceleration(slide(35, 0.5, "samples")) / (kG * (std::sin(th) - 0.5 * std::cos(th))), 0.6);
}

TEST(SampledObstacle, ASampledSpheresBlendIsTheSphere) {
  // Figure 5's sphere (R = 0.3, epsilon = 0.02, samples at the default spacing) queried at 2000
  // points from epsilon / 2 inside it to 0.8 of the contact's reach outside: the blend's signed
  // distance and normal against the sphere's own.
  ContactParameters c;
  c.epsilon = 0.02;
  const Eigen::Vector3d center(0, -0.35, 0);
  const double R = 0.3;
  const Obstacle sphere = Obstacle::sphere(center, R, c);
  std::mt19937 rng(5);
  std::normal_distribution<double> n;
  std::uniform_real_distribution<double> u(-0.5 * c.epsilon, 0.8 * (c.epsilon + c.cutoff()));
  double worst_distance = 0, worst_normal = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d dir = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    const double off = u(rng);
    const SampleContact hit = sphere.nearest(center + (R + off) * dir, 0);
    ASSERT_TRUE(hit.found);
    worst_distance = std::max(worst_distance, std::abs(hit.signed_distance - off));
    worst_normal = std::max(worst_normal, (hit.normal - dir).norm());
  }
  std::printf("largest distance error %.3g m, normal error %.3g\n", worst_distance, worst_normal);
  EXPECT_LT(worst_distance, 1e-12);
  EXPECT_LT(worst_normal, 1e-12);
}

// Figure 5's sheet, free, dropped for 3 s onto its sampled sphere, whose samples are turned
// about its centre by `turn` (radians about a fixed axis; the sphere stays the same sphere).
Points drape(const char* force, double turn, double nudge = 0) {
  const std::string json = R"({"surface": {"kind": "plane", "rows": 17, "cols": 17},
    "material": {"eta": 0.3, "density": 0.02, "damping": 0.04}, "dt": 0.005, "initial": {"velocity": [)" +
                           std::to_string(nudge) + R"(, 0, 0]},
    "obstacles": [{"kind": "sphere", "center": [0, -0.35, 0], "radius": 0.3, "epsilon": 0.02, "friction": 0.5,
                   "force": ")" + force + R"(", "path": [[0, 0, 0, 0, )" + std::to_string(0.7 * turn) + ", " +
                           std::to_string(0.4 * turn) + ", " + std::to_string(-0.3 * turn) + "]]}]}";
  const auto p = testing::problem_from_json(json);
  Simulation sim(p);
  State x = p->initial_state();
  for (int k = 0; k < 600; ++k) sim.advance(x);
  return x.R;
}

double rms(const Points& a, const Points& b) { return std::sqrt((a - b).rowwise().squaredNorm().mean()); }

TEST(SampledObstacle, TurningASpheresSamplesMovesADrapeLittle) {
  // Measured: the turned lattice moves the drape by 4e-11 m RMS with the blend (an algebraic
  // sphere fitted to the samples, exact on a sphere, over a radius wide enough that no node
  // within the force's reach sees a sparse neighbourhood): rounding, where a 1e-6 m/s nudge of
  // the initial velocity moves it 1.4 um; 17.7 mm with the paper's force. The blend of tangent
  // planes it replaced left a bias of order |p| (rho / R)^2 / 2 that moved with the samples:
  // 5.7 mm.
  const Points smooth = drape("smooth", 0), samples = drape("samples", 0);
  const double turned = rms(smooth, drape("smooth", 1)), nudged = rms(smooth, drape("smooth", 0, 1e-6));
  std::printf("turned lattice %.3g m, nudge %.3g m\n", turned, nudged);
  EXPECT_LT(turned, 1e-9);
  EXPECT_NEAR(nudged, 1.41e-6, 0.3e-6);
  EXPECT_NEAR(rms(samples, drape("samples", 1)), 1.77e-2, 0.2e-2);
}

}  // namespace
}  // namespace malha
