// Oracle: self-contact checked by code that shares nothing with it. CGAL's exact-predicate
// distances against Malha's closest points; CGAL's self-intersection test on every step of
// scenes that fold and stack; CGAL's distances at many instants of every step between the
// step's start and end positions, and the crossing times of the coplanarity cubic (the
// classic continuous test), over all pairs of a small scene.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/squared_distance_3.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "malha/solver/contact/self_contact.hpp"
#include "tests/solver/contact/two_sheets.hpp"
#include "tests/solver/problems.hpp"

namespace malha {
namespace {

using K = CGAL::Simple_cartesian<double>;
using P3 = K::Point_3;
// Exact predicates for the intersection test: a flat sheet's coplanar neighbours would
// otherwise overlap by rounding.
using Exact = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<Exact::Point_3>;

P3 point(const Vec3& x) { return {x[0], x[1], x[2]}; }
P3 point(const Points& X, std::uint32_t v) { return {X(v, 0), X(v, 1), X(v, 2)}; }

TEST(SelfContactOracle, ClosestPointsAgreeWithCgalsDistances) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  auto v = [&] { return Vec3(u(rng), u(rng), u(rng)); };
  for (int k = 0; k < 2000; ++k) {
    const Vec3 p = v(), a = v(), b = v();
    // Every fourth triangle and segment pair nearly degenerate or parallel.
    const Vec3 c = k % 4 ? v() : Vec3(a + 0.5 * (b - a) + 1e-9 * v());
    const Vec3 q1 = v(), q0 = k % 4 == 1 ? Vec3(q1 + (b - a)) : v();
    const double pt = std::sqrt(CGAL::squared_distance(point(p), K::Triangle_3(point(a), point(b), point(c))));
    EXPECT_NEAR(point_triangle(p, a, b, c).distance, pt, 1e-12) << k;
    const double ee = std::sqrt(CGAL::squared_distance(K::Segment_3(point(a), point(b)), K::Segment_3(point(q0), point(q1))));
    EXPECT_NEAR(edge_edge(a, b, q0, q1).distance, ee, 1e-12) << k;
  }
}

// The surface at X as a triangulated CGAL mesh.
Mesh triangles(const SurfaceElements& e, const Points& X) {
  Mesh m;
  for (Eigen::Index i = 0; i < X.rows(); ++i) m.add_vertex({X(i, 0), X(i, 1), X(i, 2)});
  for (const auto& t : e.triangles()) m.add_face(Mesh::Vertex_index(t[0]), Mesh::Vertex_index(t[1]), Mesh::Vertex_index(t[2]));
  return m;
}

// Roots in [0, 1] of the cubic through the values f(0), f(1/3), f(2/3), f(1), by sign
// changes on a fine grid and bisection, plus the grid points where |f| is tiny (touching).
template <class F>
std::vector<double> cubic_roots(F&& f) {
  std::vector<double> roots;
  const int n = 400;
  double t0 = 0, f0 = f(0.0);
  for (int i = 1; i <= n; ++i) {
    const double t1 = static_cast<double>(i) / n, f1 = f(t1);
    if (f0 == 0 || (f0 < 0) != (f1 < 0)) {
      double lo = t0, hi = t1, flo = f0;
      for (int k = 0; k < 60; ++k) {
        const double mid = 0.5 * (lo + hi), fm = f(mid);
        if ((fm < 0) == (flo < 0)) lo = mid, flo = fm;
        else hi = mid;
      }
      roots.push_back(0.5 * (lo + hi));
    }
    t0 = t1;
    f0 = f1;
  }
  return roots;
}

// Whether the straight motion X0 -> X1 makes point p cross triangle (a, b, c), or edge (a, b)
// cross edge (c, d): at a root of the coplanarity determinant, the point lies in the
// triangle, or the two segments meet (CGAL's distance 0 up to rounding of the root).
bool crosses(bool point_triangle, const std::array<std::uint32_t, 4>& n, const Points& X0, const Points& X1) {
  auto at = [&](int i, double t) -> Vec3 { return (X0.row(n[i]) + t * (X1.row(n[i]) - X0.row(n[i]))).transpose(); };
  auto det = [&](double t) {
    const Vec3 o = at(point_triangle ? 1 : 0, t);
    return point_triangle ? (at(2, t) - o).cross(at(3, t) - o).dot(at(0, t) - o)
                          : (at(1, t) - o).cross(at(3, t) - at(2, t)).dot(at(2, t) - o);
  };
  for (const double t : cubic_roots(det)) {
    const double d2 = point_triangle
                          ? CGAL::squared_distance(point(at(0, t)), K::Triangle_3(point(at(1, t)), point(at(2, t)), point(at(3, t))))
                          : CGAL::squared_distance(K::Segment_3(point(at(0, t)), point(at(1, t))),
                                                   K::Segment_3(point(at(2, t)), point(at(3, t))));
    if (d2 < 1e-16) return true;
  }
  return false;
}

// Every point-triangle and edge-edge pair sharing no node whose boxes over the motion
// X0 -> X1 come within `reach` of each other (by brute force: the oracle's own broad phase).
std::vector<ElementPair> near_pairs(const SurfaceElements& e, const Points& X0, const Points& X1, double reach) {
  auto box = [&](const auto& nodes) {
    Eigen::Array3d lo = Eigen::Array3d::Constant(HUGE_VAL), hi = -lo;
    for (std::uint32_t v : nodes)
      for (const Points* X : {&X0, &X1}) {
        lo = lo.min(X->row(v).transpose().array());
        hi = hi.max(X->row(v).transpose().array());
      }
    return std::pair{lo, hi};
  };
  auto near = [&](const auto& a, const auto& b) {
    return ((a.first - reach) <= b.second).all() && ((b.first - reach) <= a.second).all();
  };
  std::vector<ElementPair> out;
  for (std::uint32_t v = 0; v < X0.rows(); ++v)
    for (const auto& t : e.triangles())
      if (v != t[0] && v != t[1] && v != t[2] && near(box(std::array{v}), box(t)))
        out.push_back({PairKind::point_triangle, {v, t[0], t[1], t[2]}});
  for (std::size_t a = 0; a < e.edges().size(); ++a)
    for (std::size_t b = a + 1; b < e.edges().size(); ++b) {
      const auto &p = e.edges()[a], &q = e.edges()[b];
      if (p[0] != q[0] && p[0] != q[1] && p[1] != q[0] && p[1] != q[1] && near(box(p), box(q)))
        out.push_back({PairKind::edge_edge, {p[0], p[1], q[0], q[1]}});
    }
  return out;
}

struct Checked {
  double least = HUGE_VAL;  // CGAL's smallest non-adjacent distance at any sampled instant
  long crossings = 0, steps = 0, intersecting_frames = 0, most_close_pairs = 0;
};

// Runs `scene` and checks every step against the oracles: the sampled distances and the
// cubic over every pair that shares no node (all of them: small scenes), and CGAL's
// self-intersection test at every step's end. Pairs are those that come within 1 cm.
Checked run_checked(const std::string& scene, double T, bool all_pairs) {
  const auto problem = testing::problem_from_json(scene);
  const SurfaceElements e(problem->faces, problem->num_dofs(), problem->seam_pairs);
  Simulation sim(problem);
  State s = problem->initial_state();
  Checked c;
  for (long k = 0; k < std::lround(T / problem->integrator.dt); ++k) {
    const Points X0 = s.R;
    sim.advance(s);
    ++c.steps;
    c.most_close_pairs = std::max(c.most_close_pairs, sim.last_step().close_pairs);
    if (CGAL::Polygon_mesh_processing::does_self_intersect(triangles(e, s.R))) ++c.intersecting_frames;
    if (!all_pairs) continue;
    // Every pair sharing no node that could come within h.
    for (const ElementPair& p : near_pairs(e, X0, s.R, 0.01)) {
      const bool pt = p.kind == PairKind::point_triangle;
      for (int i = 0; i <= 16; ++i) {
        const double t = i / 16.0;
        const Points X = X0 + t * (s.R - X0);
        const double d2 = pt ? CGAL::squared_distance(point(X, p.nodes[0]),
                                                      K::Triangle_3(point(X, p.nodes[1]), point(X, p.nodes[2]), point(X, p.nodes[3])))
                             : CGAL::squared_distance(K::Segment_3(point(X, p.nodes[0]), point(X, p.nodes[1])),
                                                      K::Segment_3(point(X, p.nodes[2]), point(X, p.nodes[3])));
        c.least = std::min(c.least, std::sqrt(d2));
      }
      c.crossings += crosses(pt, p.nodes, X0, s.R);
    }
  }
  return c;
}

TEST(SelfContactOracle, ADroppedSheetNeverCrossesNorComesWithinHalfTheThickness) {
  // Two 6 x 6 sheets, the upper dropped from 20 cm onto the lower held at its corners (it
  // sags, and the upper one drapes over it), with the explicit and the quasi-Newton schemes.
  const std::string file = testing::two_sheets(6, 0.3, 0.2, 0.02);
  auto scene = [&](const std::string& integrator, double dt, const std::string& self_collision) {
    return R"({"surface": {"mesh": ")" + file + R"("}, "material": {"metric": "physical", "eta": 1, "xi": 0.0005, "density": 0.1,
        "damping": 0.05}, "integrator": ")" + integrator + R"(", "dt": )" + std::to_string(dt) + R"(, "fixed": [{"vertex": 0},
        {"vertex": 5}, {"vertex": 30}, {"vertex": 35}])" + self_collision + "}";
  };
  // The oracle sees what self-contact prevents: without it the sheets pass through each other.
  const Checked off = run_checked(scene("quasi_newton", 0.005, ""), 0.45, true);
  EXPECT_GT(off.crossings, 10);
  EXPECT_GE(off.intersecting_frames, 3);
  for (const auto& [integrator, dt] : {std::pair{"explicit", 0.001}, {"quasi_newton", 0.005}}) {
    SCOPED_TRACE(integrator);
    const Checked c =
        run_checked(scene(integrator, dt, R"(, "self_collision": {"thickness": 0.01, "friction": 0.2})"), 0.45, true);
    std::printf("%-12s %ld steps: least distance %.5f m (h / 2 = 0.005), %ld crossings, %ld intersecting frames\n", integrator,
                c.steps, c.least, c.crossings, c.intersecting_frames);
    EXPECT_EQ(c.crossings, 0);
    EXPECT_EQ(c.intersecting_frames, 0);
    EXPECT_GE(c.least, 0.005 * (1 - 1e-9));
    EXPECT_LT(c.least, 0.01) << "the sheets touched";
  }
}

TEST(SelfContactOracle, ASheetDrapedOverASphereFoldsWithoutIntersecting) {
  // A 24 x 24 sheet over a small sphere: its sides fall, fold and meet beneath it.
  const Checked c = run_checked(R"({"surface": {"kind": "plane", "rows": 24, "cols": 24, "width": 1.0, "length": 1.0},
      "material": {"metric": "physical", "eta": 0.3, "xi": 0.0005, "density": 0.02, "damping": 0.02},
      "integrator": "quasi_newton", "dt": 0.004,
      "obstacles": [{"kind": "sphere", "center": [0.0, -0.2, 0.0], "radius": 0.12, "epsilon": 0.01, "friction": 0.3}],
      "self_collision": {"thickness": 0.012, "friction": 0.2}})",
                                1.2, false);
  std::printf("%ld steps, %ld intersecting frames, at most %ld close pairs\n", c.steps, c.intersecting_frames, c.most_close_pairs);
  EXPECT_EQ(c.intersecting_frames, 0);
  EXPECT_GT(c.most_close_pairs, 50) << "the sheet touched itself";
}

}  // namespace
}  // namespace malha
