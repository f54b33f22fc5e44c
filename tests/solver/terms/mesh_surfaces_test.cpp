// Imported meshes as full surfaces: every mesh in data/meshes is force-free at rest and under
// rigid motions; a small mesh's rest stiffness has exactly the six rigid modes as its null
// space; a generator's grid written as a UV-mapped OBJ converges to the grid-stencil result
// of the same scene as both are refined; an irregular mesh refined converges to the tension
// law's radius.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <array>
#include <cstdio>
#include <filesystem>

#include "malha/io/mesh_io.hpp"
#include "malha/solver/integrators/dof_map.hpp"
#include "tests/solver/problems.hpp"
#include "malha/topology/mesh_generators.hpp"

namespace malha {
namespace {

namespace fs = std::filesystem;
using ProblemPtr = std::shared_ptr<const Problem>;

// Named per process and removed at exit: ctest runs these tests side by side, and two of them
// export tori of equal rows under one name (one read the other's torus: a gap of 0.36).
std::string write_temp(const std::string& name, const PolygonSoup& soup) {
  struct Written {
    std::vector<std::string> paths;
    ~Written() {
      for (const std::string& p : paths) std::remove(p.c_str());
    }
  };
  static Written written;
  const std::string path =
      (fs::temp_directory_path() / ("malha_mesh_surfaces_" + std::to_string(::getpid()) + "_" + name)).string();
  io::write_mesh(path, soup);
  written.paths.push_back(path);
  return path;
}

std::string surface_json(const std::string& file, bool uv) {
  return R"({"mesh": ")" + file + R"(", "parameters": ")" + (uv ? "uv" : "intrinsic") + R"("})";
}

bool has_uv(const std::string& file) { return io::read_mesh(file).uv.rows() > 0; }

Eigen::VectorXd flat(const Points& P) {
  Eigen::VectorXd v(P.size());
  for (Eigen::Index i = 0; i < P.rows(); ++i) v.segment<3>(3 * i) = P.row(i).transpose();
  return v;
}

TEST(MeshSurfaces, EveryDataMeshIsForceFreeAtRestAndUnderRigidMotions) {
  // Stretch and bending (the energy form on second differences, and the hinges by name), in
  // uv mode (an anisotropic material) where the file has vt.
  // The reference scale is the force of a 1% uniform stretch of the same mesh: at rest the
  // force is below that of a 1e-12 strain, rigidly moved below that of a 1e-10 strain (the
  // rounding of coordinates near 1 on triangles 0.03 across; measured up to 7e-12).
  int tested = 0;
  for (const auto& entry : fs::directory_iterator(std::string(MALHA_DATA_DIR) + "/meshes")) {
    const std::string file = entry.path().string();
    if (entry.path().extension() != ".obj" && entry.path().extension() != ".off") continue;
    SCOPED_TRACE(file);
    const bool uv = has_uv(file);
    // One xi on every mesh, by second differences and by hinges; xi a tensor in the vt frame
    // where it has vt.
    for (const char* xi : {"0.01", "0.01, \"bending\": \"hinges\"", "[0.02, 0.004, 0.01]"}) {
    if (xi[0] == '[' && !uv) continue;
    SCOPED_TRACE(xi);
    const ProblemPtr p = testing::problem_from_json(R"({"surface": )" + surface_json(file, uv) + R"(, "material": {"eta": )" +
                                                    (uv ? "[0.6, 0.2, 1.4]" : "0.8") + R"(, "xi": )" + xi + "}}");
    ASSERT_TRUE(p->elastic->has_bending());
    const bool hinges = std::string(xi).find("hinges") != std::string::npos;
    ASSERT_EQ(p->elastic->bending() != nullptr, !hinges);
    ASSERT_EQ(p->elastic->hinges() != nullptr, hinges);
    const ElasticModel& e = *p->elastic;
    const double scale = e.elastic_force(1.01 * p->rest).cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0);
    EXPECT_LT(e.elastic_force(p->rest).cwiseAbs().maxCoeff(), 1e-10 * scale) << "rest";
    for (const auto& [angle, axis] : {std::pair<double, Eigen::Vector3d>{0.7, {1, 2, -1}}, {2.9, {0, 0, 1}}, {-1.3, {3, -1, 2}}}) {
      const Eigen::Matrix3d Q = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
      const Points moved = (p->rest * Q.transpose()).rowwise() + Eigen::RowVector3d(0.3, -1.2, 0.4);
      EXPECT_LT(e.elastic_force(moved).cwiseAbs().maxCoeff(), 1e-8 * scale) << "rotation " << angle;
      EXPECT_LT(std::abs(e.energy(moved)), 1e-20 + 1e-14 * e.energy(1.01 * p->rest));
    }
    }
    ++tested;
  }
  EXPECT_EQ(tested, 7);
}

// The eigenvalues of the Hessian of the elastic energy at rest, every DOF free, ascending,
// over the largest. With `frozen_normals` (the bending energy's Hessian at the step's frozen
// normals, which a rotation of a curved rest shape turns away from: n0 . H (w x r0) != 0 where
// H r0 has a tangential part) only the translations are asserted null, and the rotations'
// Rayleigh quotients (over the largest eigenvalue) go to `rotation_stiffness`.
Eigen::VectorXd rest_spectrum(const ProblemPtr& p, bool frozen_normals = false, double* rotation_stiffness = nullptr) {
  const ElasticModel& e = *p->elastic;
  const int n = static_cast<int>(p->rest.rows());
  std::vector<int> all(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) all[static_cast<std::size_t>(i)] = i;
  BlockHessian H(e.pattern(), all, n);
  H.set_zero();
  e.add_hessian(p->rest, e.freeze(p->rest), H);
  const Eigen::MatrixXd dense = Eigen::MatrixXd(H.matrix());
  EXPECT_LT((dense - dense.transpose()).cwiseAbs().maxCoeff(), 1e-12 * dense.cwiseAbs().maxCoeff());
  // Rigid motions are in the null space by invariance; the count says there is nothing else.
  for (int k = 0; k < 6; ++k) {
    Points mode = Points::Zero(n, 3);
    if (k < 3) mode.col(k).setOnes();
    else
      for (int i = 0; i < n; ++i)
        mode.row(i) = Eigen::Vector3d::Unit(k - 3).cross(Eigen::Vector3d(p->rest.row(i).transpose())).transpose();
    const Eigen::VectorXd v = flat(mode);
    if (frozen_normals && k >= 3) {
      *rotation_stiffness = std::max(*rotation_stiffness, v.dot(dense * v) / v.squaredNorm());
      continue;
    }
    EXPECT_LT((dense * v).norm(), 1e-10 * dense.norm() * v.norm()) << "rigid mode " << k;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(dense, Eigen::EigenvaluesOnly);
  if (rotation_stiffness) *rotation_stiffness /= eig.eigenvalues().maxCoeff();
  return eig.eigenvalues() / eig.eigenvalues().maxCoeff();
}

TEST(MeshSurfaces, RestStiffnessHasOnlyTheSixRigidModesAsItsNullSpace) {
  // Small closed meshes of every kind in data/meshes, stretch only and with bending. The
  // softest deformation's eigenvalue is reported and must stand clear of the six rigid ones,
  // which are zero to rounding (measured below 4e-16 of the largest; the softest 4.9e-4 to
  // 6.2e-2).
  struct Case {
    const char* name;
    PolygonSoup soup;
    bool uv;
  };
  GridSpec torus;
  torus.kind = GridKind::torus;
  torus.rows = 6, torus.cols = 9, torus.radius = 0.5, torus.tube = 0.2;
  GridSpec sphere;
  sphere.kind = GridKind::sphere;
  sphere.rows = 6, sphere.cols = 8;
  const std::vector<Case> cases{{"irregular_sphere", irregular_sphere(4, 0.5, 7), false},
                                {"genus2", genus2(1), false},
                                {"quad_sphere", quad_sphere(2, 0.5, 0.15, 3), false},
                                {"uv_torus", exported_grid(torus).soup, true},
                                {"uv_sphere", exported_grid(sphere).soup, true}};
  for (const Case& c : cases) {
    const std::string file = write_temp(std::string(c.name) + (c.uv ? ".obj" : ".off"), c.soup);
    for (const char* xi : {"0", "0.01, \"bending\": \"hinges\"", "0.01"}) {
      SCOPED_TRACE(std::string(c.name) + " xi " + xi);
      const bool frozen_normals = std::string(xi) == "0.01";
      double rotation = 0;
      const Eigen::VectorXd s = rest_spectrum(testing::problem_from_json(
          R"({"surface": )" + surface_json(file, c.uv) + R"(, "material": {"eta": )" + (c.uv ? "[0.6, 0.2, 1.4]" : "0.8") +
          R"(, "xi": )" + xi + "}}"), frozen_normals, frozen_normals ? &rotation : nullptr);
      const long zero = (s.array() < 1e-10).count();
      std::printf("%-17s xi %-22s %4ld DOFs: %ld zero, |lambda_1..%d| <= %.1e, next %.2e, rotations %.1e (of the largest)\n", c.name,
                  xi, static_cast<long>(s.size()), zero, frozen_normals ? 3 : 6, s.head(frozen_normals ? 3 : 6).cwiseAbs().maxCoeff(),
                  s[zero], rotation);
      EXPECT_GT(s.minCoeff(), -1e-12) << "positive semi-definite";
      if (frozen_normals) {
        // Translations exact; the rotations' stiffness (measured 5e-5 to 3e-3 of the largest)
        // is the frozen normals' and falls with refinement
        // (MeshSurfaces.FrozenNormalsResistRotationLessOnFinerMeshes).
        EXPECT_LT(s.head(3).cwiseAbs().maxCoeff(), 1e-12);
        EXPECT_EQ(zero, 3);
        EXPECT_GT(rotation, 0.0);
        continue;
      }
      EXPECT_LT(s.head(6).cwiseAbs().maxCoeff(), 1e-12);
      // A torus of revolution's grid is made of planar trapezoids, and as a membrane it has one
      // infinitesimal flex beyond the rigid motions (lambda_7 = 1e-16, lambda_8 = 1.1e-4):
      // the stretch energy's Hessian cannot see it, the hinges can.
      const bool flexible = std::string(c.name) == "uv_torus" && std::string(xi) == "0";
      EXPECT_EQ(zero, flexible ? 7 : 6);
      EXPECT_GT(s[zero], 1e-4);
    }
  }
}


// One scene on a generator's grid and on the same grid exported as a UV-mapped OBJ (parameters
// "uv"): the RMS distance between them at the grid's nodes after T, over the surface's size.
// `fixed_row`: a row of nodes held (-1: none).
// `turned`: the file's vt turned a quarter turn, (u, v) -> (v, -u), so that a1 runs along the
// grid's a2 (the control: the gap must then be large).
double grid_mesh_gap(GridSpec spec, const std::string& material, const std::string& loads, int fixed_row, double T,
                     bool turned = false) {
  ExportedGrid exported = exported_grid(spec);
  if (turned) exported.soup.uv = (Eigen::MatrixX2d(exported.soup.uv.rows(), 2) << exported.soup.uv.col(1), -exported.soup.uv.col(0)).finished();
  const std::string file = write_temp("gap_" + name_of(spec.kind) + std::to_string(spec.rows) + ".obj", exported.soup);
  std::string grid_fixed, mesh_fixed;
  // The closing column is column 0; a sphere's pole row is one point.
  const bool pole = spec.kind == GridKind::sphere && (fixed_row == 0 || fixed_row == exported.node_rows - 1);
  if (fixed_row >= 0)
    for (int n = 0; n < (pole ? 1 : exported.node_cols - (spec.kind == GridKind::plane ? 0 : 1)); ++n) {
      const std::string sep = n ? ", " : "";
      grid_fixed += sep + "{\"node\": [" + std::to_string(fixed_row) + ", " + std::to_string(n) + "]}";
      const long v = exported.node_vertex[static_cast<std::size_t>(fixed_row * exported.node_cols + n)];
      if (v >= 0) mesh_fixed += std::string(mesh_fixed.empty() ? "" : ", ") + "{\"vertex\": " + std::to_string(v) + "}";
    }
  // The same integrator and step on both: their time errors are alike and leave the spatial gap.
  const std::string common = R"(, "material": )" + material + ", " + loads +
                             R"(, "integrator": "quasi_newton", "time_scheme": "bdf2", "dt": 0.005, "step_tolerance": 1e-11)";
  // The kind's own sizes (a scene refuses the others).
  char grid[256];
  if (spec.kind == GridKind::plane)
    std::snprintf(grid, sizeof grid, R"({"kind": "plane", "rows": %d, "cols": %d, "width": %.17g, "length": %.17g})", spec.rows,
                  spec.cols, spec.width, spec.length);
  else if (spec.kind == GridKind::cylinder)
    std::snprintf(grid, sizeof grid, R"({"kind": "cylinder", "rows": %d, "cols": %d, "radius": %.17g, "height": %.17g})",
                  spec.rows, spec.cols, spec.radius, spec.height);
  else if (spec.kind == GridKind::sphere)
    std::snprintf(grid, sizeof grid, R"({"kind": "sphere", "rows": %d, "cols": %d, "radius": %.17g})", spec.rows, spec.cols,
                  spec.radius);
  else
    std::snprintf(grid, sizeof grid, R"({"kind": "torus", "rows": %d, "cols": %d, "radius": %.17g, "tube": %.17g})", spec.rows,
                  spec.cols, spec.radius, spec.tube);
  const testing::Result g = testing::run(std::string(R"({"surface": )") + grid + common + R"(, "fixed": [)" + grid_fixed + "]}", T);
  const testing::Result m =
      testing::run(R"({"surface": )" + surface_json(file, true) + common + R"(, "fixed": [)" + mesh_fixed + "]}", T);
  const GridSurface& gs = *g.setup->grid;
  double sum = 0;
  long count = 0;
  for (std::size_t k = 0; k < exported.node_vertex.size(); ++k) {
    if (exported.node_vertex[k] < 0) continue;
    const Eigen::RowVector3d a = g.state.R.row(gs.node_vertex[k]);
    const Eigen::RowVector3d b = m.state.R.row(m.setup->output_dof[static_cast<std::size_t>(exported.node_vertex[k])]);
    sum += (a - b).squaredNorm();
    ++count;
  }
  const double size = (g.setup->rest.colwise().maxCoeff() - g.setup->rest.colwise().minCoeff()).norm();
  return std::sqrt(sum / static_cast<double>(count)) / size;
}

TEST(MeshSurfaces, UvMappedGridGivesTheGridStencilResultAtEveryResolution) {
  // Stretch only (a mesh bends at hinges, a grid by second differences: two different
  // energies) and anisotropic, so the vt directions matter. Sheet and cylinder hang from a row
  // of nodes under gravity for 0.3 s; sphere and torus inflate for 0.3 s. The quads' two
  // diagonals at half weight in frames along dx/du are the grid's stencil: the two agree at
  // every resolution to the step tolerance, so there is no discretization gap between them to
  // converge. The grid's own kernel (solver/terms/grid_kernels.hpp) rounds otherwise than the
  // mesh's rows, and at a step tolerance of 1e-10 one sheet's minimizations stopped at other
  // iterates (a gap of 1.9e-6); at 1e-11 the gaps measured 1.6e-11 to 3.3e-10 of the size.
  const std::string material = R"({"eta": [1.0, 0.2, 0.4], "density": 0.05, "damping": 0.5})";
  const std::string gravity = R"("gravity": [0, -9.8, 0])", pressure = R"("gravity": [0, 0, 0], "pressure": 0.6)";
  std::array<double, 3> plane{}, cylinder{}, sphere{}, torus{};
  for (int level = 0; level < 3; ++level) {
    const int k = 1 << level;
    GridSpec s;
    s.kind = GridKind::plane;
    s.rows = s.cols = 8 * k + 1;
    plane[static_cast<std::size_t>(level)] = grid_mesh_gap(s, material, gravity, s.rows - 1, 0.3);
    s = GridSpec{};
    s.kind = GridKind::cylinder;
    s.rows = 4 * k + 1, s.cols = 12 * k, s.radius = 0.3, s.height = 1.0;
    cylinder[static_cast<std::size_t>(level)] = grid_mesh_gap(s, material, gravity, s.rows - 1, 0.3);
    s = GridSpec{};
    s.kind = GridKind::sphere;
    s.rows = 6 * k + 1, s.cols = 12 * k, s.radius = 0.5;
    sphere[static_cast<std::size_t>(level)] = grid_mesh_gap(s, material, pressure, -1, 0.3);
    s = GridSpec{};
    s.kind = GridKind::torus;
    s.rows = 6 * k, s.cols = 16 * k, s.radius = 0.5, s.tube = 0.2;
    torus[static_cast<std::size_t>(level)] = grid_mesh_gap(s, material, pressure, -1, 0.3);
  }
  for (const auto& [name, gap] : {std::pair<const char*, std::array<double, 3>>{"plane", plane}, {"cylinder", cylinder},
                                  {"sphere", sphere}, {"torus", torus}}) {
    std::printf("%-8s gap at h, h/2, h/4: %.2e %.2e %.2e of the size\n", name, gap[0], gap[1], gap[2]);
    for (double g : gap) EXPECT_LT(g, 1e-9) << name;
  }
  GridSpec s;
  s.kind = GridKind::sphere;
  s.rows = 7, s.cols = 12;
  const double turned = grid_mesh_gap(s, material, pressure, -1, 0.3, true);
  std::printf("sphere with its vt turned a quarter: gap %.2e\n", turned);
  EXPECT_GT(turned, 1e-3) << "the frames' directions are seen";
}


TEST(MeshSurfaces, IrregularSphereRefinedConvergesToTheTensionLawRadius) {
  // The irregular sphere (valences 3 to 11+) at 6, 12 and 24 rings, inflated to rest: the mean
  // vertex radius against the tension law's (Membrane.PressurisedSphereStaysASphereOfThePredictedRadius),
  //   lambda = (p r0 + sqrt(p^2 r0^2 + 16 eta^2)) / (4 eta),
  // and the spread of the radii, both shrinking with h.
  const double p = 1.0, r0 = 0.5, eta = 1.0;
  const double predicted = r0 * (p * r0 + std::sqrt(p * p * r0 * r0 + 16 * eta * eta)) / (4 * eta);
  std::array<double, 3> error{}, spread{};
  for (int level = 0; level < 3; ++level) {
    const int rings = 6 << level;
    const std::string file = write_temp("irregular_" + std::to_string(rings) + ".obj", irregular_sphere(rings, r0, 7));
    const testing::Result r = testing::run(R"({"surface": )" + surface_json(file, false) + R"(,
      "material": {"eta": 1.0, "density": 1.0, "damping": 4.0}, "gravity": [0, 0, 0], "pressure": 1.0,
      "integrator": "quasi_newton", "dt": 0.02, "step_tolerance": 1e-10})", 8.0);
    const Eigen::RowVector3d centre = r.state.R.colwise().mean();
    const Eigen::VectorXd radius = (r.state.R.rowwise() - centre).rowwise().norm();
    error[static_cast<std::size_t>(level)] = std::abs(radius.mean() - predicted) / predicted;
    spread[static_cast<std::size_t>(level)] = (radius.maxCoeff() - radius.minCoeff()) / radius.mean();
    std::printf("%2d rings, %4ld vertices: mean radius %.6f (predicted %.6f, error %.2e), spread %.2e\n", rings,
                static_cast<long>(r.state.R.rows()), radius.mean(), predicted, error[static_cast<std::size_t>(level)],
                spread[static_cast<std::size_t>(level)]);
  }
  std::printf("orders: radius %.2f %.2f, spread %.2f %.2f\n", std::log2(error[0] / error[1]), std::log2(error[1] / error[2]),
              std::log2(spread[0] / spread[1]), std::log2(spread[1] / spread[2]));
  // Measured: radius errors 1.3e-2, 2.2e-3, 5.7e-4 (orders 2.59, 1.93); spreads 0.18, 0.038,
  // 0.010 (orders 2.21, 1.92): second order, as the inscribed polyhedron's own error is.
  EXPECT_NEAR(std::log2(error[1] / error[2]), 1.93, 0.15);
  EXPECT_NEAR(std::log2(spread[1] / spread[2]), 1.92, 0.15);
  EXPECT_NEAR(error[2], 5.7e-4, 0.5e-4);
}


TEST(MeshSurfaces, AnisotropicBendingMeasuresTheCurvatureTensorInTheVtFrame) {
  // A UV-mapped 1 x 1 sheet (u along z, v along x) rolled onto a cylinder of curvature 2
  // about x (B11 = 2), about z (B22 = 2), and twisted into w = 0.05 x z (B12 = 0.05): the
  // energy against 1/2 sum xi_ij B_ij^2 over the area, xi = (0.3, 0.05, 0.01): each component
  // is weighed by its own xi, along the vt directions. Boundary edges count as unbent, so the
  // boundary's rows of triangles fall short: the error halves with h.
  const double k = 2.0, tau = 0.05;
  std::array<std::array<double, 3>, 3> ratio{};  // [level][roll u, roll v, twist]
  for (int level = 0; level < 3; ++level) {
    GridSpec spec;
    spec.rows = spec.cols = (8 << level) + 1;
    const std::string file = write_temp("aniso_sheet_" + std::to_string(level) + ".obj", exported_grid(spec).soup);
    const ProblemPtr p = testing::problem_from_json(R"({"surface": )" + surface_json(file, true) +
                                                    R"(, "material": {"xi": [0.3, 0.05, 0.01]}})");
    ASSERT_NE(p->elastic->bending(), nullptr);
    const ElasticTerm& t = *p->elastic->bending();
    const Points& X = p->rest;  // the plane y = 0, x and z in [-1/2, 1/2]
    Points roll_u = X, roll_v = X, twist = X;
    for (Eigen::Index i = 0; i < X.rows(); ++i) {
      const double x = X(i, 0), z = X(i, 2);
      roll_u.row(i) << x, (1 - std::cos(k * z)) / k, std::sin(k * z) / k;
      roll_v.row(i) << std::sin(k * x) / k, (1 - std::cos(k * x)) / k, z;
      twist(i, 1) = tau * x * z;
    }
    ratio[static_cast<std::size_t>(level)] = {t.energy(roll_u) / (0.5 * 0.3 * k * k), t.energy(roll_v) / (0.5 * 0.01 * k * k),
                                              t.energy(twist) / (0.5 * 2 * 0.05 * tau * tau)};
    std::printf("%2d x %2d: energy / exact: roll along u %.4f, along v %.4f, twist %.4f\n", spec.rows, spec.cols,
                ratio[static_cast<std::size_t>(level)][0], ratio[static_cast<std::size_t>(level)][1],
                ratio[static_cast<std::size_t>(level)][2]);
  }
  // Measured: the rolls give 0.8606, 0.9335, 0.9677 of the exact energy along u and along v
  // (the boundary rows short; the grid's own stencil gives 0.8659, 0.9351, 0.9681), the twist
  // 0.9996 at every N (its finite amplitude, not the mesh).
  for (int c = 0; c < 2; ++c) {
    SCOPED_TRACE(c);
    const double e0 = 1 - ratio[0][static_cast<std::size_t>(c)], e1 = 1 - ratio[1][static_cast<std::size_t>(c)],
                 e2 = 1 - ratio[2][static_cast<std::size_t>(c)];
    EXPECT_NEAR(e1 / e0, 0.47, 0.04);
    EXPECT_NEAR(e2 / e1, 0.47, 0.04);
    EXPECT_GT(e2, 0);
  }
  for (int level = 0; level < 3; ++level) EXPECT_NEAR(ratio[static_cast<std::size_t>(level)][2], 0.9996, 2e-4);
}


TEST(MeshSurfaces, AnisotropicBendingOnAUvTorusConvergesToTheGridTorus) {
  // A torus inflated for 0.3 s, xi11 (around the tube) twenty times xi22: the exported mesh
  // (second differences from the jumps of its first differences) against the grid (second
  // differences of the nodes) at three resolutions. Two discretizations of one energy:
  // measured gaps 1.6e-4, 4.0e-5, 9.9e-6 of the size, orders 2.02 and 2.00.
  const std::string material = R"({"eta": 1.0, "xi": [0.02, 0.0, 0.001], "density": 0.05, "damping": 0.5})";
  const std::string loads = R"("gravity": [0, -9.8, 0], "pressure": 0.3)";
  std::array<double, 3> gap{};
  for (int level = 0; level < 3; ++level) {
    GridSpec s;
    s.kind = GridKind::torus;
    s.rows = 6 << level, s.cols = 12 << level, s.radius = 0.5, s.tube = 0.2;
    gap[static_cast<std::size_t>(level)] = grid_mesh_gap(s, material, loads, -1, 0.3);
  }
  const double first = std::log2(gap[0] / gap[1]), last = std::log2(gap[1] / gap[2]);
  std::printf("gap at h, h/2, h/4: %.2e %.2e %.2e of the size (orders %.2f, %.2f)\n", gap[0], gap[1], gap[2], first, last);
  EXPECT_NEAR(last, 2.0, 0.15);
  EXPECT_NEAR(first, 2.0, 0.15);
  EXPECT_LT(gap[2], 3e-5);
}


TEST(MeshSurfaces, AnisotropicMeshBendingRunsWithEveryIntegrator) {
  // The UV torus of the convergence test, 6 x 12, inflated for 0.3 s by each integrator: all
  // finite and within 1e-3 of the torus's size of quasi-Newton at a small step (measured 4.5e-4
  // for the paper's scheme, 2.1e-4 implicit and quasi-Newton, 6.6e-5 explicit).
  GridSpec spec;
  spec.kind = GridKind::torus;
  spec.rows = 6, spec.cols = 12, spec.radius = 0.5, spec.tube = 0.2;
  const std::string file = write_temp("aniso_torus.obj", exported_grid(spec).soup);
  auto run = [&](const char* integrator, double dt) {
    return testing::run(R"({"surface": )" + surface_json(file, true) + R"(, "material": {"eta": 1.0, "xi": [0.02, 0.0, 0.001],
      "density": 0.05, "damping": 0.5}, "gravity": [0, -9.8, 0], "pressure": 0.3, "integrator": ")" + integrator +
                            R"(", "dt": )" + std::to_string(dt) + "}", 0.3);
  };
  const testing::Result reference = run("quasi_newton", 0.001);
  const double size = (reference.setup->rest.colwise().maxCoeff() - reference.setup->rest.colwise().minCoeff()).norm();
  ASSERT_NE(reference.setup->elastic->bending(), nullptr);
  ASSERT_EQ(reference.setup->elastic->bending()->form(), BendingForm::energy);
  for (const auto& [integrator, dt] : {std::pair<const char*, double>{"paper", 0.002}, {"implicit", 0.005}, {"quasi_newton", 0.005},
                                       {"explicit", 2e-4}}) {
    SCOPED_TRACE(integrator);
    const testing::Result r = run(integrator, dt);
    ASSERT_TRUE(r.state.R.allFinite());
    const double gap = (r.state.R - reference.state.R).rowwise().norm().maxCoeff() / size;
    std::printf("%-12s dt %.0e: largest distance from the reference %.2e of the size\n", integrator, dt, gap);
    EXPECT_LT(gap, 1e-3);
  }
}


TEST(MeshSurfaces, NewtonConvergesOnAFoldingHingeTorus) {
  // A 17 x 33 UV torus with hinge bending hung from one vertex, soft enough (eta 10, density
  // 1) to sag and fold in 0.32 s. With the hinges' Gauss-Newton Hessian Newton had slowed to
  // 24-30 iterations a step by then, refactoring at nearly each (measured 279 iterations, 127
  // factorizations, 3 steps unconverged); with each hinge's exact Hessian projected to
  // semi-definite: 197 iterations, 26 factorizations, none unconverged.
  GridSpec spec;
  spec.kind = GridKind::torus;
  spec.rows = 17, spec.cols = 33, spec.radius = 0.5, spec.tube = 0.2;
  const std::string file = write_temp("hinge_torus.obj", exported_grid(spec).soup);
  const ProblemPtr p = testing::problem_from_json(R"({"surface": )" + surface_json(file, true) + R"(,
    "material": {"eta": [10.0, 0.0, 10.0], "xi": 0.001, "bending": "hinges", "density": 1, "damping": 0.5},
    "fixed": [{"vertex": 0}], "integrator": "implicit", "time_scheme": "bdf2", "dt": 0.01})");
  ASSERT_NE(p->elastic->hinges(), nullptr);
  Simulation sim(p);
  State x = p->initial_state();
  for (int k = 0; k < 32; ++k) sim.advance(x);
  const RunStatistics& s = sim.statistics();
  ASSERT_TRUE(x.R.allFinite());
  EXPECT_EQ(s.unconverged_steps, 0);
  EXPECT_NEAR(static_cast<double>(s.iterations), 197, 20);
  EXPECT_LE(s.factorizations, 32);
  const double sag = p->rest.col(1).mean() - x.R.col(1).mean();
  EXPECT_GT(sag, 0.05) << "the torus has sagged, not stayed near rest";
}


TEST(MeshSurfaces, ShellsMayHaveOppositeVtOrientations) {
  // Two UV spheres in one file, the second translated and its vt mirrored (u -> 1 - u): each
  // shell is consistent, so "uv" takes the file, and under the same anisotropic material both
  // inflate to the same shape (a mirrored chart changes no energy). A face mirrored inside a
  // shell is still refused (UvParameters.BadTextureCoordinatesAreRefusedNamingTheFace).
  GridSpec spec;
  spec.kind = GridKind::sphere;
  spec.rows = 9, spec.cols = 12;
  const PolygonSoup one = exported_grid(spec).soup;
  PolygonSoup two = one;
  const auto nv = static_cast<std::uint32_t>(one.num_vertices());
  two.positions.conservativeResize(2 * nv, 3);
  two.positions.bottomRows(nv) = one.positions.rowwise() + Eigen::RowVector3d(3, 0, 0);
  two.uv.conservativeResize(2 * one.uv.rows(), 2);
  two.uv.bottomRows(one.uv.rows()) = one.uv;
  two.uv.bottomRows(one.uv.rows()).col(0) = 1.0 - one.uv.col(0).array();
  for (std::size_t f = 0; f < one.num_faces(); ++f) {
    std::vector<std::uint32_t> v(one.face_begin(f), one.face_end(f));
    for (std::uint32_t& x : v) x += nv;
    two.add_face(v);
  }
  for (std::size_t c = 0; c < one.corner_uv.size(); ++c)
    two.corner_uv.push_back(one.corner_uv[c] + static_cast<std::int32_t>(one.uv.rows()));
  const std::string file = write_temp("two_shells.obj", two);
  const testing::Result r = testing::run(R"({"surface": )" + surface_json(file, true) + R"(,
    "material": {"eta": [10, 1, 1], "density": 0.05, "damping": 1.0}, "gravity": [0, 0, 0], "pressure": 0.8,
    "integrator": "quasi_newton", "dt": 0.01})", 1.0);
  const Eigen::Index n = r.state.R.rows() / 2;  // welded shells, the same count each
  const Points a = r.state.R.topRows(n), b = r.state.R.bottomRows(n).rowwise() - Eigen::RowVector3d(3, 0, 0);
  EXPECT_GT((a - r.setup->rest.topRows(n)).cwiseAbs().maxCoeff(), 0.01) << "inflated";
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-9);
}

}  // namespace
}  // namespace malha

namespace malha {
namespace {

TEST(MeshSurfaces, FrozenNormalsResistRotationLessOnFinerMeshes) {
  // The bending energy's Hessian at frozen normals is not zero along a rotation of a curved
  // rest shape. Against the softest real deformation (lambda_7) that stiffness, measured on an
  // irregular sphere of 4, 6 and 8 rings: 1.61e-2, 4.19e-3, 3.88e-3 (and 1.67e-3 at 16 rings).
  std::vector<double> ratio;
  for (int rings : {4, 8}) {
    const std::string file = write_temp("frozen_normals_sphere.off", irregular_sphere(rings, 0.5, 7));
    double rotation = 0;
    const Eigen::VectorXd s = rest_spectrum(
        testing::problem_from_json(R"({"surface": )" + surface_json(file, false) + R"(, "material": {"eta": 0.8, "xi": 0.01}})"), true,
        &rotation);
    ratio.push_back(rotation / s[6]);
  }
  EXPECT_NEAR(ratio[0], 1.61e-2, 0.1e-2);
  EXPECT_NEAR(ratio[1], 3.88e-3, 0.2e-3);
}

}  // namespace
}  // namespace malha
