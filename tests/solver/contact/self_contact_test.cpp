// Self-contact: the conservative time of approach against the analytic one, the broad phase
// against every pair, impact zones against momentum, and scenes run with every integrator:
// two sheets that stack at the thickness, a sheet dropped fast that does not pass through,
// and Coulomb's law between two sheets. (tests/topology/cgal_oracle_test.cpp checks the
// primitives' distances and the frames against CGAL.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "malha/solver/contact/self_contact.hpp"
#include "tests/solver/contact/restore_check.hpp"
#include "tests/solver/contact/two_sheets.hpp"
#include "tests/solver/problems.hpp"

namespace malha {
namespace {

// ---- the time of approach -------------------------------------------------------------

TEST(ApproachTime, PointTowardAFaceStopsWithinTheBandAboveTheBound) {
  // A point 1 above a triangle's interior moving down by 2: it reaches distance delta at
  // t* = (1 - delta) / 2; the reported time lies where the distance is in [delta, floor].
  const std::array<Vec3, 4> x{Vec3(0.2, 0.2, 1), Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  const std::array<Vec3, 4> dx{Vec3(0, 0, -2), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  const double delta = 0.1, floor = delta + 0.1 * (1 - delta);
  const std::optional<double> t = approach_time(PairKind::point_triangle, x, dx, delta);
  ASSERT_TRUE(t);
  EXPECT_LE(*t, (1 - delta) / 2);
  EXPECT_GE(*t, (1 - floor) / 2);
}

TEST(ApproachTime, SlidingAtAConstantDistanceIsNoApproach) {
  const std::array<Vec3, 4> x{Vec3(0.2, 0.2, 0.5), Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  const std::array<Vec3, 4> dx{Vec3(3, 0, 0), Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  EXPECT_FALSE(approach_time(PairKind::point_triangle, x, dx, 0.1));
  // The same with the triangle carried along with the point (only relative motion counts).
  const std::array<Vec3, 4> along{Vec3(3, 0, -2), Vec3(3, 0, -2), Vec3(3, 0, -2), Vec3(3, 0, -2)};
  EXPECT_FALSE(approach_time(PairKind::point_triangle, x, along, 0.1));
}

TEST(ApproachTime, CrossingEdgesAreCaughtBeforeTheyComeWithinTheBound) {
  // Edge along x at height 1 moving down by 2 over an edge along z: they cross at t = 0.5.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (int k = 0; k < 50; ++k) {
    const std::array<Vec3, 4> x{Vec3(-1, 1 + u(rng), u(rng)), Vec3(1, 1 + u(rng), u(rng)), Vec3(u(rng), 0, -1),
                                Vec3(u(rng), 0, 1)};
    const std::array<Vec3, 4> dx{Vec3(u(rng), -2, u(rng)), Vec3(u(rng), -2, u(rng)), Vec3::Zero(), Vec3::Zero()};
    const double delta = 0.05;
    const std::optional<double> t = approach_time(PairKind::edge_edge, x, dx, delta);
    ASSERT_TRUE(t) << "case " << k;
    // Where it stops the pair is within the band above delta, not anywhere before.
    std::array<Vec3, 4> stop;
    for (int i = 0; i < 4; ++i) stop[i] = x[i] + *t * dx[i];
    const double d0 = closest(PairKind::edge_edge, x).distance;
    EXPECT_LE(closest(PairKind::edge_edge, stop).distance, delta + 0.1 * (d0 - delta) + 1e-12) << "case " << k;
    // Never closer than delta before the reported time (dense sampling).
    for (int s = 0; s <= 200; ++s) {
      const double tau = *t * s / 200;
      std::array<Vec3, 4> y;
      for (int i = 0; i < 4; ++i) y[i] = x[i] + tau * dx[i];
      ASSERT_GE(closest(PairKind::edge_edge, y).distance, delta) << "case " << k << " at " << tau;
    }
  }
}

// ---- the broad phase ------------------------------------------------------------------

TEST(SurfacePairs, CandidatesHoldEveryPairWithinTheMargin) {
  // A crumpled 12 x 12 sheet: every point-triangle and edge-edge pair sharing no node and
  // closer than the margin (all pairs, by brute force) is among the candidates.
  const auto p = testing::problem_from_json(R"({"surface": {"kind": "plane", "rows": 12, "cols": 12}})");
  Points X = p->rest;
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 0.04);
  for (Eigen::Index i = 0; i < X.rows(); ++i) X.row(i) += Eigen::RowVector3d(n(rng), 3 * n(rng), n(rng));
  const SurfaceElements e(p->faces, p->num_dofs(), p->seam_pairs);
  const double margin = 0.06;
  const std::vector<ElementPair> c = e.candidates(X, X, margin);
  std::set<std::array<std::uint32_t, 5>> found;
  for (const ElementPair& q : c) found.insert({static_cast<std::uint32_t>(q.kind), q.nodes[0], q.nodes[1], q.nodes[2], q.nodes[3]});
  EXPECT_EQ(found.size(), c.size()) << "each candidate once";
  auto shares = [](const std::array<std::uint32_t, 4>& v, int split) {
    for (int i = 0; i < split; ++i)
      for (int j = split; j < 4; ++j)
        if (v[i] == v[j]) return true;
    return false;
  };
  long close = 0;
  for (std::uint32_t v = 0; v < X.rows(); ++v)
    for (const auto& t : e.triangles()) {
      const ElementPair q{PairKind::point_triangle, {v, t[0], t[1], t[2]}};
      if (shares(q.nodes, 1) || closest(q.kind, positions(q, X)).distance >= margin) continue;
      ++close;
      EXPECT_TRUE(found.count({0, v, t[0], t[1], t[2]})) << "vertex " << v;
    }
  for (std::size_t a = 0; a < e.edges().size(); ++a)
    for (std::size_t b = a + 1; b < e.edges().size(); ++b) {
      const ElementPair q{PairKind::edge_edge, {e.edges()[a][0], e.edges()[a][1], e.edges()[b][0], e.edges()[b][1]}};
      if (shares(q.nodes, 2) || closest(q.kind, positions(q, X)).distance >= margin) continue;
      ++close;
      EXPECT_TRUE(found.count({1, q.nodes[0], q.nodes[1], q.nodes[2], q.nodes[3]})) << "edges " << a << ", " << b;
    }
  EXPECT_GT(close, 100) << "the crumpled sheet has close pairs to find";
}

// ---- impact zones ---------------------------------------------------------------------

TEST(SelfContact, ImpactZonesStopWhatImpulsesDoNotAndKeepMomentum) {
  // Two sheets, the upper one thrown through the lower in one substep with no impulse
  // rounds: the zones alone must leave every pair at least h / 2 apart along the whole
  // motion, with the momentum the motion had.
  const std::string file = testing::two_sheets(5, 0.4, 0.05, 0.03);
  const auto p = testing::problem_from_json(R"({"surface": {"mesh": ")" + file + R"("}})");
  SelfContactParameters c;
  c.thickness = 0.01;
  c.impulse_rounds = 0;
  SelfContact contact(SurfaceElements(p->faces, p->num_dofs(), p->seam_pairs), c, p->mass.cwiseInverse());
  const Points X0 = p->rest;
  Points V = Points::Zero(X0.rows(), 3);
  for (Eigen::Index i = 25; i < 50; ++i) V(i, 1) = -20 - 0.1 * static_cast<double>(i % 5);  // the upper sheet, not rigidly
  const double dt = 0.005;
  Points X1 = X0 + dt * V;
  auto angular = [&](const Points& v) {
    Vec3 L = Vec3::Zero();
    for (Eigen::Index i = 0; i < X0.rows(); ++i) L += p->mass[i] * Vec3(X0.row(i)).cross(Vec3(v.row(i)));
    return L;
  };
  const Eigen::RowVector3d momentum = p->mass.transpose() * V;
  const Vec3 L0 = angular(V);
  ASSERT_GT(L0.norm(), 1e-6) << "the motion turns (its speeds vary across the sheet)";
  const SelfContactReport r = contact.filter(X0, X1, V, dt);
  EXPECT_GT(r.zone_rounds, 0);
  EXPECT_GT(r.zone_nodes, 0);
  EXPECT_LT(((p->mass.transpose() * V) - momentum).norm(), 1e-12 * momentum.norm());
  EXPECT_LT((angular(V) - L0).norm(), 1e-12 * L0.norm()) << "angular momentum about the origin, at X0";
  // Along the motion, sampled densely, against every pair.
  const std::vector<ElementPair> all = contact.elements().candidates(X0, X1, 1.0);
  for (int s = 0; s <= 100; ++s) {
    const Points X = X0 + (s / 100.0) * (X1 - X0);
    for (const ElementPair& q : all) ASSERT_GE(closest(q.kind, positions(q, X)).distance, 0.5 * c.thickness) << "at " << s;
  }
}

TEST(SelfContact, AMotionNothingCanChangeFailsTheStepNamingThePair) {
  // Every node fixed (inverse mass 0) and driven through the other sheet: no impulse or zone
  // can act, and the pass says which elements it could not keep apart.
  const std::string file = testing::two_sheets(5, 0.4, 0.05, 0.03);
  const auto p = testing::problem_from_json(R"({"surface": {"mesh": ")" + file + R"("}})");
  SelfContactParameters c;
  c.thickness = 0.01;
  c.max_zone_rounds = 5;
  SelfContact contact(SurfaceElements(p->faces, p->num_dofs(), p->seam_pairs), c, Eigen::VectorXd::Zero(p->num_dofs()));
  Points V = Points::Zero(p->num_dofs(), 3);
  V.bottomRows(25).col(1).setConstant(-20);
  Points X1 = p->rest + 0.005 * V;
  try {
    contact.filter(p->rest, X1, V, 0.005);
    ADD_FAILURE() << "no error";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("impact zones did not resolve in 5 rounds"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("; DOF "), std::string::npos) << e.what();
  }
}

TEST(SelfContact, AZoneHeldByARigidSolidMovesWithIt) {
  // A sheet's node right above a solid triangle that rises through it in one substep, with
  // no impulse rounds: the impact zone holds the solid's (massless) nodes, so it moves as the
  // solid does, and the node is carried up by the solid's displacement exactly.
  const std::string file = testing::two_sheets(3, 0.2, 0.05, 0.02);
  const auto p = testing::problem_from_json(R"({"surface": {"mesh": ")" + file + R"("}})");
  SurfaceElements e(p->faces, p->num_dofs(), p->seam_pairs);
  e.add_solid({0, 1, 2}, 3, "obstacles[0]");
  const auto n = static_cast<Eigen::Index>(p->num_dofs());
  ASSERT_EQ(e.num_nodes(), static_cast<std::size_t>(n + 3));
  EXPECT_EQ(e.node_name(static_cast<std::uint32_t>(n + 1)), "vertex 1 of obstacles[0]");
  EXPECT_EQ(e.solid_of(static_cast<std::uint32_t>(n - 1)), -1);
  SelfContactParameters c;
  c.thickness = 0.01;
  c.impulse_rounds = 0;
  Eigen::VectorXd inverse_mass = Eigen::VectorXd::Ones(n + 3);  // the solid's are set to 0
  SelfContact contact(std::move(e), c, inverse_mass);
  Points X0(n + 3, 3);
  X0.topRows(n) = p->rest;
  X0.bottomRows(3) << -0.3, -0.1, -0.3, 0.3, -0.1, -0.3, 0, -0.1, 0.3;  // under the whole lower sheet
  SolidStep up = SolidStep::Zero();
  up.col(3) << 0.01, 0.2, 0;  // up through both sheets, and sideways
  const double dt = 0.01;
  Points X1 = X0, V = Points::Zero(n + 3, 3);
  X1.bottomRows(3).rowwise() += up.col(3).transpose();
  const SelfContactReport r = contact.filter(X0, X1, V, dt, {up});
  EXPECT_GT(r.zone_rounds, 0);
  EXPECT_GT(r.zone_nodes, 3);
  for (Eigen::Index v = 0; v < n + 3; ++v) {
    const double lift = X1(v, 1) - X0(v, 1);
    // Both sheets ride on the solid (the upper one through the lower, in one zone).
    EXPECT_NEAR(lift, 0.2, 1e-15) << "node " << v;
    EXPECT_NEAR(X1(v, 0) - X0(v, 0), 0.01, 1e-15) << "node " << v;
  }
  // Without the solid's step the zone would stay put while the solid moves: no resolution.
  Points X1b = X0, Vb = Points::Zero(n + 3, 3);
  X1b.bottomRows(3).rowwise() += up.col(3).transpose();
  SelfContactParameters few = c;
  few.max_zone_rounds = 3;
  SurfaceElements e2(p->faces, p->num_dofs(), p->seam_pairs);
  e2.add_solid({0, 1, 2}, 3, "obstacles[0]");
  SelfContact still(std::move(e2), few, inverse_mass);
  try {
    still.filter(X0, X1b, Vb, dt);
    ADD_FAILURE() << "no error";
  } catch (const SolverError& err) {
    EXPECT_NE(std::string(err.what()).find("of obstacles[0]"), std::string::npos) << err.what();
  }
}

// ---- scenes ---------------------------------------------------------------------------

struct Stack {
  std::shared_ptr<const Problem> problem;
  State state;
  double min_separation = HUGE_VAL;
  long close_pairs = 0;
};

// The upper sheet of testing::two_sheets(11, ...) dropped onto the lower one, held at every node (a
// flat floor made of the surface itself), under `gravity`, with self-contact's `friction`.
Stack drop(const std::string& file, const std::string& integrator, double dt, double T, double friction = 0,
           const std::string& gravity = "[0, -9.8, 0]", double damping = 0.05) {
  Stack s;
  std::string fixed;
  for (int v = 0; v < 121; ++v) fixed += (v ? ", " : "") + std::string(R"({"vertex": )") + std::to_string(v) + "}";
  s.problem = testing::problem_from_json(
      R"({"surface": {"mesh": ")" + file + R"("}, "material": {"metric": "physical", "eta": 1, "xi": 0.0005, "density": 0.1,
      "damping": )" + std::to_string(damping) + R"(}, "integrator": ")" + integrator + R"(", "dt": )" + std::to_string(dt) + R"(, "gravity": )" + gravity +
      R"(, "fixed": [)" + fixed + R"(], "self_collision": {"thickness": 0.01, "friction": )" + std::to_string(friction) + "}}");
  Simulation sim(s.problem);
  s.state = s.problem->initial_state();
  for (long k = 0; k < std::lround(T / dt); ++k) {
    sim.advance(s.state);
    s.min_separation = std::min(s.min_separation, sim.last_step().min_separation);
    s.close_pairs = std::max(s.close_pairs, sim.last_step().close_pairs);
  }
  EXPECT_EQ(s.problem->fixed.max_drift(s.state.R, s.state.t), 0.0) << "fixed points exact";
  const EnergyLedger& e = sim.energy().ledger();
  // A resting sheet: each substep the integrator lets it fall g dt^2 and contact lifts it
  // back, so contact books + m g^2 dt^2 / 2 per substep and the integrator's residual the
  // same with the other sign (symplectic Euler's dissipation); together they create nothing.
  EXPECT_LE(e.residual + e.contact_work, 1e-9) << "no energy created: residual " << e.residual << " J, contact work "
                                               << e.contact_work << " J";
  return s;
}

// Mean height above the floor (y = 0) of the upper sheet's nodes that lie over it.
double mean_gap(const Stack& s) {
  const Points& R = s.state.R;
  double sum = 0;
  int n = 0;
  for (Eigen::Index i = 121; i < 242; ++i)
    if (std::abs(R(i, 0)) < 0.24 && std::abs(R(i, 2)) < 0.24) sum += R(i, 1), ++n;
  return sum / n;
}

TEST(SelfContactScenes, StackedSheetsRestAtTheThicknessWithEveryIntegrator) {
  const std::string file = testing::two_sheets(11, 0.5, 0.03, 0.025);
  for (const auto& [integrator, dt] : {std::pair{"explicit", 0.0005}, {"paper", 0.002}, {"quasi_newton", 0.002},
                                       {"implicit", 0.002}}) {
    SCOPED_TRACE(integrator);
    const Stack s = drop(file, integrator, dt, 0.6);
    EXPECT_GT(s.close_pairs, 100) << "the sheets touch";
    EXPECT_GE(s.min_separation, 0.005) << "the guarantee, h / 2";
    const double gap = mean_gap(s);
    std::printf("%-12s gap %.5f m (h 0.01), least separation %.5f\n", integrator, gap, s.min_separation);
    EXPECT_NEAR(gap, 0.01, 0.0003);
  }
}

// Mean x velocity of the upper sheet.
double sliding_velocity(const Stack& s) { return s.state.V.bottomRows(121).col(0).mean(); }

TEST(SelfContactScenes, CoulombHoldsBelowTheFrictionAngleAndSlidesAbove) {
  // The floor sheet tilted by tilting gravity: g (sin a, -cos a, 0). The upper sheet starts
  // just above h, settles, then holds (tan a < mu) or accelerates at g (sin a - mu cos a).
  // The upper sheet is smaller, so that none of it hangs over the floor's edges to pull it.
  const std::string file = testing::two_sheets(11, 0.5, 0.0105, 0.015, 0.6);
  const double g = 9.8, mu = 0.3;
  auto run = [&](double degrees, double friction, double T) {
    const double a = degrees * M_PI / 180;
    const std::string gravity = "[" + std::to_string(g * std::sin(a)) + ", " + std::to_string(-g * std::cos(a)) + ", 0]";
    return drop(file, "explicit", 0.0005, T, friction, gravity, 0.0);
  };
  for (const auto& [degrees, friction] : {std::pair{10.0, mu}, {25.0, mu}, {10.0, 0.0}}) {
    SCOPED_TRACE(std::to_string(degrees) + " degrees, mu " + std::to_string(friction));
    const double a = degrees * M_PI / 180, expected = std::max(0.0, g * (std::sin(a) - friction * std::cos(a)));
    const Stack early = run(degrees, friction, 0.1), late = run(degrees, friction, 0.3);
    const double measured = (sliding_velocity(late) - sliding_velocity(early)) / 0.2;
    const double slip = late.state.R.bottomRows(121).col(0).mean() - early.state.R.bottomRows(121).col(0).mean();
    std::printf("%4.0f degrees, mu %.1f: acceleration %.4f m/s^2 (Coulomb %.4f), slip %.5f m\n", degrees, friction, measured,
                expected, slip);
    if (expected == 0) {
      EXPECT_LT(std::abs(slip), 1e-3);
    } else {
      EXPECT_NEAR(measured, expected, (friction > 0 ? 0.05 : 0.02) * expected);
    }
  }
}

TEST(SelfContactScenes, AFastSheetDoesNotPassThrough) {
  // Dropped from 30 cm the upper sheet moves 1.2 cm per step at impact, more than h: only the
  // continuous stage can stop it.
  const std::string file = testing::two_sheets(11, 0.5, 0.3, 0.025);
  for (const char* integrator : {"explicit", "quasi_newton"}) {
    SCOPED_TRACE(integrator);
    const Stack s = drop(file, integrator, integrator == std::string("explicit") ? 0.0005 : 0.005, 0.5);
    EXPECT_GE(s.min_separation, 0.005);
    for (Eigen::Index i = 121; i < 242; ++i) ASSERT_GT(s.state.R(i, 1), s.state.R.topRows(121).col(1).minCoeff()) << i;
    EXPECT_GT(mean_gap(s), 0.005) << "above, not below";
  }
}

TEST(SelfContactScenes, ARestoredSimulationContinuesWithTheSameBits) {
  // The pass's caches (its near list, the last pass's pairs) are not in a snapshot: a
  // simulation restored mid-contact starts without them and must still give the same bits.
  const std::string file = testing::two_sheets(11, 0.5, 0.1, 0.025);
  const auto p = testing::problem_from_json(R"({"surface": {"mesh": ")" + file + R"("}, "material": {"metric": "physical",
      "eta": 1, "density": 0.1, "damping": 0.05}, "integrator": "explicit", "dt": 0.001,
      "fixed": [{"vertex": 0}, {"vertex": 10}, {"vertex": 110}, {"vertex": 120}],
      "self_collision": {"thickness": 0.01, "friction": 0.3}})");
  testing::expect_restored_run_matches(p, 260, 200, 50);
}

TEST(SelfContactScenes, BadThicknessIsAClearError) {
  const std::string file = testing::two_sheets(11, 0.5, 0.03, 0.025);
  const std::string base = R"({"surface": {"mesh": ")" + file + R"("}, "self_collision": )";
  auto message = [&](const std::string& sc) {
    try {
      testing::problem_from_json(base + sc + "}");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(R"({"thickness": 0.04})").find("self_collision.thickness: 0.04 is more than the 0.03 between two elements "
                                                     "that share no node at the start (DOF "),
            std::string::npos)
      << message(R"({"thickness": 0.04})");
  EXPECT_NE(message(R"({"friction": 0.2})").find("missing key 'thickness'"), std::string::npos);
  EXPECT_NE(message(R"({"thickness": 0})").find("out of range"), std::string::npos);
  EXPECT_NE(message(R"({"thickness": 0.01, "mu": 1})").find("mu"), std::string::npos);
  EXPECT_NE(message(R"({"thickness": 0.01, "max_zone_rounds": 0})").find("self_collision.max_zone_rounds"), std::string::npos);
  // The impact zones' bound reaches the pass.
  const auto p = testing::problem_from_json(base + R"({"thickness": 0.01, "max_zone_rounds": 7}})");
  ASSERT_TRUE(p->self_contact.has_value());
  EXPECT_EQ(p->self_contact->max_zone_rounds, 7);
}

}  // namespace
}  // namespace malha
