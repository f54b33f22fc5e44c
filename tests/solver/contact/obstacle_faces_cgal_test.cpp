// Oracle: a mesh obstacle thinner than the surface's spacing, a blade, against a sheet. With
// samples alone the blade pokes between the nodes and the sheet falls through it; with
// self-contact on, the blade's faces join the pass, and CGAL's intersection test and
// distances (code that shares nothing with Malha's) find no contact closer than h / 2 at any
// step's end, for the blade at rest and rising.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/intersection.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/squared_distance_3.h>
#include <gtest/gtest.h>

#include <cmath>

#include "malha/solver/contact/obstacle_faces.hpp"
#include "malha/solver/simulation.hpp"
#include "tests/solver/contact/box_mesh.hpp"
#include "tests/solver/problems.hpp"

namespace malha {
namespace {

using K = CGAL::Simple_cartesian<double>;
using Exact = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<Exact::Point_3>;

// A closed box blade: `width` across x at x = 0, from y = -0.25 up to `top`, 0.6 long in z.
std::string blade(double width, double top) {
  return testing::box_obj({-width / 2, -0.25, -0.3}, {width / 2, top, 0.3}, "obstacle_faces_blade");
}

// Triangles `tris` (three node indices each) over the rows [first, first + count) of X.
Mesh mesh_of(const Points& X, const std::vector<std::array<std::uint32_t, 3>>& tris, std::uint32_t first, std::uint32_t count) {
  Mesh m;
  for (std::uint32_t v = first; v < first + count; ++v) m.add_vertex({X(v, 0), X(v, 1), X(v, 2)});
  for (const auto& t : tris)
    if (t[0] >= first && t[0] < first + count)
      m.add_face(Mesh::Vertex_index(t[0] - first), Mesh::Vertex_index(t[1] - first), Mesh::Vertex_index(t[2] - first));
  return m;
}

K::Triangle_3 triangle(const Points& X, const std::array<std::uint32_t, 3>& t) {
  auto p = [&](std::uint32_t v) { return K::Point_3(X(v, 0), X(v, 1), X(v, 2)); };
  return {p(t[0]), p(t[1]), p(t[2])};
}

struct Watched {
  long steps = 0, intersecting = 0;
  double least = HUGE_VAL;  // CGAL's least sheet-blade distance at any step's end
  double mean_height = 0;    // the sheet's at the end
  double least_separation = HUGE_VAL;  // Malha's own report
};

// Runs the scene and checks the sheet against the blade after every step: CGAL's
// intersection test of the two meshes, and its triangle-triangle distances (all pairs).
Watched watch(const std::string& scene, double T) {
  const auto problem = testing::problem_from_json(scene);
  const SurfaceElements e = contact_elements(problem->faces, problem->num_dofs(), problem->seam_pairs, problem->obstacles);
  const auto n = static_cast<std::uint32_t>(problem->num_dofs());
  const auto all = static_cast<std::uint32_t>(e.num_nodes());
  EXPECT_EQ(all, n + 8) << "the blade's eight vertices follow the sheet's DOFs";
  Simulation sim(problem);
  State s = problem->initial_state();
  Watched w;
  for (long k = 0; k < std::lround(T / problem->integrator.dt); ++k) {
    sim.advance(s);
    ++w.steps;
    w.least_separation = std::min(w.least_separation, sim.last_step().min_separation);
    const Points X = with_contact_faces(s.R, problem->obstacles, s.t);
    if (CGAL::Polygon_mesh_processing::do_intersect(mesh_of(X, e.triangles(), 0, n), mesh_of(X, e.triangles(), n, 8))) ++w.intersecting;
    for (const auto& a : e.triangles()) {
      if (a[0] >= n) continue;
      for (const auto& b : e.triangles())
        if (b[0] >= n) w.least = std::min(w.least, std::sqrt(CGAL::squared_distance(triangle(X, a), triangle(X, b))));
    }
  }
  w.mean_height = s.R.col(1).mean();
  return w;
}

// A 10 x 10 sheet 45 cm wide (5 cm between nodes, none over x = 0) 3 cm above a 4 mm blade
// whose samples reach 7 mm: no node comes near them.
std::string scene(const std::string& integrator, double dt, const std::string& path, const std::string& self_collision) {
  return R"({"surface": {"kind": "plane", "rows": 10, "cols": 10, "width": 0.45, "length": 0.45},
      "material": {"metric": "physical", "eta": 1, "xi": 0.0005, "density": 0.1, "damping": 0.05},
      "integrator": ")" + integrator + R"(", "dt": )" + std::to_string(dt) + R"(,
      "obstacles": [{"kind": "mesh", "file": ")" + blade(0.004, -0.03) + R"(", "epsilon": 0.004)" + path + R"(}])" +
         self_collision + "}";
}

constexpr const char* kSelfCollision = R"(, "self_collision": {"thickness": 0.01, "friction": 0.3})";

TEST(ObstacleFacesOracle, ABladeThinnerThanTheSpacingPokesThroughASheetWithoutFaces) {
  const Watched off = watch(scene("explicit", 0.001, "", ""), 0.4);
  std::printf("without faces: %ld of %ld steps intersect, least distance %.4f m, mean height %.3f m\n", off.intersecting,
              off.steps, off.least, off.mean_height);
  EXPECT_GT(off.intersecting, 10);
  EXPECT_LT(off.mean_height, -0.5) << "the sheet fell past the blade";
}

TEST(ObstacleFacesOracle, ASheetDropsOntoABladeAndHangsOverItsEdge) {
  for (const auto& [integrator, dt] : {std::pair{"explicit", 0.001}, {"quasi_newton", 0.004}, {"paper", 0.004},
                                       {"implicit", 0.004}}) {
    SCOPED_TRACE(integrator);
    const Watched on = watch(scene(integrator, dt, "", kSelfCollision), 0.4);
    std::printf("%-12s %ld steps, %ld intersect, least distance %.5f m (reported %.5f), mean height %.4f m\n", integrator,
                on.steps, on.intersecting, on.least, on.least_separation, on.mean_height);
    EXPECT_EQ(on.intersecting, 0);
    EXPECT_GE(on.least, 0.005 * (1 - 1e-9)) << "closer than h / 2";
    EXPECT_LT(on.least, 0.0101) << "the sheet never touched the blade";
    // Malha's report covers every substep's end (and the sheet against itself): at most CGAL's.
    EXPECT_LE(on.least_separation, on.least + 1e-9);
    EXPECT_GE(on.least_separation, 0.005 * (1 - 1e-9));
    EXPECT_GT(on.mean_height, -0.2) << "the sheet hangs on the blade (falling past it, -0.74)";
  }
}

TEST(ObstacleFacesOracle, ARisingBladeLiftsASheetHeldAtItsCorners) {
  // The blade rises 8 cm in 0.4 s into a sheet held at its four corners, which tents over it.
  const std::string held = R"(, "fixed": [{"node": [0, 0]}, {"node": [0, 9]}, {"node": [9, 0]}, {"node": [9, 9]}])";
  const std::string s = scene("quasi_newton", 0.004, R"(, "path": [[0, 0, 0, 0], [0.4, 0, 0.08, 0]])", kSelfCollision + held);
  const Watched on = watch(s, 0.4);
  std::printf("%ld steps, %ld intersect, least distance %.5f m (reported %.5f), mean height %.4f m\n", on.steps,
              on.intersecting, on.least, on.least_separation, on.mean_height);
  EXPECT_EQ(on.intersecting, 0);
  EXPECT_GE(on.least, 0.005 * (1 - 1e-9));
  EXPECT_LE(on.least_separation, on.least + 1e-9);
  EXPECT_GE(on.least_separation, 0.005 * (1 - 1e-9));
  EXPECT_GT(on.mean_height, 0.0) << "the blade lifted the sheet's middle above where it started";
}

}  // namespace
}  // namespace malha
