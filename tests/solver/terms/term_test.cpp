// One finite-difference check for every term (solver/DESIGN.md, terms): the force is
// minus the gradient of the energy wherever the term says it is a potential, and is measurably
// not where it says it is not; an elastic term's lagged matrix gives its force; its Hessian is
// the Jacobian of its gradient (in tension, where no projection acts).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <random>

#include "malha/solver/discretization/geometry.hpp"
#include "malha/solver/integrators/dof_map.hpp"
#include "tests/solver/problems.hpp"

namespace malha {
namespace {

using ProblemPtr = std::shared_ptr<const Problem>;

Points perturbed(const Points& R, double amplitude, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  Points out = R;
  for (Eigen::Index i = 0; i < out.size(); ++i) out.data()[i] += u(rng);
  return out;
}

Points force_of(const Term& t, const Points& R) {
  Points F = Points::Zero(R.rows(), 3);
  t.add_force(R, F);
  return F;
}

// Largest |gradient - dE/dR| over all coordinates (central differences of `energy`) and the
// largest gradient component.
template <class Energy>
std::pair<double, double> finite_difference_mismatch(const Points& gradient, const Points& R, double h, Energy energy) {
  double worst = 0, largest = 0;
  for (Eigen::Index i = 0; i < R.rows(); ++i)
    for (int k = 0; k < 3; ++k) {
      Points Rp = R, Rm = R;
      Rp(i, k) += h;
      Rm(i, k) -= h;
      const double dE = (energy(Rp) - energy(Rm)) / (2 * h);
      worst = std::max(worst, std::abs(gradient(i, k) - dE));
      largest = std::max(largest, std::abs(gradient(i, k)));
    }
  return {worst, largest};
}

// The same for a term's force against its energy.
std::pair<double, double> gradient_mismatch(const Term& t, const Points& R, double h) {
  return finite_difference_mismatch(-force_of(t, R), R, h, [&](const Points& P) { return t.energy(P); });
}

void expect_potential(const Term& t, const Points& R, double h = 1e-6, double rel = 1e-6) {
  SCOPED_TRACE(t.name());
  ASSERT_TRUE(t.is_potential());
  const auto [worst, largest] = gradient_mismatch(t, R, h);
  EXPECT_GT(largest, 1e-6) << "the state loads the term";
  EXPECT_LT(worst, rel * std::max(1.0, largest)) << "force is not -grad energy";
}

// -K_term(R) R + b(R) = force(R): the paper's lagged matrix and load reproduce the term's force.
void expect_lagged_matrix_gives_force(const ElasticTerm& t, const SparseMatrix& pattern, const Points& R) {
  SCOPED_TRACE(t.name());
  SparseMatrix K = pattern;
  K.coeffs().setZero();
  t.add_lagged_stiffness(R, K.valuePtr());
  Points b = Points::Zero(R.rows(), 3);
  t.add_lagged_load(R, b);
  const Points F = force_of(t, R);
  EXPECT_GT(F.cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((K * R - b + F).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, F.cwiseAbs().maxCoeff()));
}

Points step_gradient(const ElasticTerm& t, const Points& R, const Points& frozen) {
  Points G = Points::Zero(R.rows(), 3);
  t.add_step_gradient(R, frozen, G);
  return G;
}

// With what the term freezes over a step held at `frozen`: the step gradient is the gradient
// of the step energy (central differences).
void expect_step_potential(const ElasticTerm& t, const Points& R, const Points& frozen) {
  SCOPED_TRACE(t.name());
  const auto [worst, largest] = finite_difference_mismatch(step_gradient(t, R, frozen), R, 1e-6,
                                                           [&](const Points& P) { return t.step_energy(P, frozen); });
  EXPECT_GT(largest, 1e-6);
  EXPECT_LT(worst, 1e-6 * std::max(1.0, largest));
  // The fused evaluation the quasi-Newton line search uses gives the same two.
  Points G = Points::Zero(R.rows(), 3);
  const double e = t.add_step_energy_and_gradient(R, frozen, G);
  EXPECT_NEAR(e, t.step_energy(R, frozen), 1e-12 * std::max(1.0, std::abs(e)));
  EXPECT_LT((G - step_gradient(t, R, frozen)).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, largest));
}

// H v = (grad(R + e v) - grad(R - e v)) / 2e for random directions v, every DOF free.
void expect_hessian_is_jacobian(const ElasticTerm& t, const SparseMatrix& pattern, const Points& R) {
  SCOPED_TRACE(t.name());
  ASSERT_TRUE(t.has_hessian());
  const int n = static_cast<int>(R.rows());
  std::vector<int> all(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) all[static_cast<std::size_t>(i)] = i;
  BlockHessian H(pattern, all, n);
  H.set_zero();
  const Points frozen = t.freeze(R);
  t.add_hessian(R, frozen, H);
  const double e = 1e-6;
  for (unsigned seed : {1u, 2u, 3u}) {
    const Points v = perturbed(Points::Zero(n, 3), 1.0, seed);
    const Points dg = (step_gradient(t, R + e * v, frozen) - step_gradient(t, R - e * v, frozen)) / (2 * e);
    Eigen::VectorXd vv(3 * n);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) vv[3 * i + k] = v(i, k);
    const Eigen::VectorXd Hv = H.matrix() * vv;
    double worst = 0, largest = 0;
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) {
        worst = std::max(worst, std::abs(Hv[3 * i + k] - dg(i, k)));
        largest = std::max(largest, std::abs(dg(i, k)));
      }
    EXPECT_GT(largest, 1e-3);
    EXPECT_LT(worst, 1e-5 * largest) << "seed " << seed;
  }
}

const char* kSurfaces[] = {
    R"({"surface": {"kind": "plane", "rows": 6, "cols": 7}, "material": {"eta": [0.3, 0.2, 0.5]}})",
    R"({"surface": {"kind": "sphere", "rows": 6, "cols": 8}, "material": {"eta": [0.3, 0.2, 0.5]}})",
    R"({"surface": {"kind": "torus", "rows": 5, "cols": 7}, "material": {"eta": [0.3, 0.2, 0.5]}})",
    R"({"surface": {"mesh": "tetrahedron.obj"}})",
};

TEST(Terms, StretchForceIsMinusTheGradientOfItsEnergyAndItsLaggedMatrixGivesIt) {
  for (const char* json : kSurfaces) {
    SCOPED_TRACE(json);
    const ProblemPtr p = testing::problem_from_json(json, std::string(MALHA_DATA_DIR) + "/t.json");
    const Points R = perturbed(p->rest, 0.05, 7);
    expect_potential(p->elastic->stretch(), R);
    expect_lagged_matrix_gives_force(p->elastic->stretch(), p->elastic->pattern(), R);
  }
}

TEST(Terms, StretchStepEnergyAndGradientFusedAgree) {
  for (const char* json : kSurfaces) {
    SCOPED_TRACE(json);
    const ProblemPtr p = testing::problem_from_json(json, std::string(MALHA_DATA_DIR) + "/t.json");
    expect_step_potential(p->elastic->stretch(), perturbed(p->rest, 0.05, 9), Points());
  }
}

TEST(Terms, RestStiffnessIsSemidefiniteFreeUnderTranslationAndExactAlongEachDirection) {
  // The quasi-Newton integrator's constant matrix S: symmetric, positive semi-definite, no
  // stiffness against a translation, and along a uniform stretch of a flat sheet in either
  // parameter direction the rest Hessian's own value, 2 eta_ii eps^2 per unit area.
  const ProblemPtr p = testing::problem_from_json(
      R"({"surface": {"kind": "plane", "rows": 6, "cols": 7, "width": 1.0, "length": 1.5}, "material": {"eta": [2.0, 0.7, 3.0]}})");
  const SparseMatrix S = p->elastic->rest_stiffness();
  EXPECT_LT((S - SparseMatrix(S.transpose())).norm(), 1e-12 * S.norm());
  EXPECT_LT((S * Eigen::VectorXd::Ones(S.rows())).cwiseAbs().maxCoeff(), 1e-12 * S.norm());
  std::mt19937 rng(5);
  std::normal_distribution<double> n01;
  for (int k = 0; k < 20; ++k) {
    Eigen::VectorXd v(S.rows());
    for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = n01(rng);
    EXPECT_GE(v.dot(S * v), -1e-12 * S.norm() * v.squaredNorm());
  }
  const int n = static_cast<int>(p->rest.rows());
  std::vector<int> all(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) all[static_cast<std::size_t>(i)] = i;
  BlockHessian H(p->elastic->pattern(), all, n);
  H.set_zero();
  p->elastic->stretch().add_hessian(p->rest, Points(), H);
  int tested = 0;
  for (int axis : {0, 1, 2}) {
    if (p->rest.col(axis).maxCoeff() == p->rest.col(axis).minCoeff()) continue;  // the plane's normal
    ++tested;
    SCOPED_TRACE(axis);
    Points u = Points::Zero(n, 3);
    u.col(axis) = 0.01 * p->rest.col(axis);
    Eigen::VectorXd flat(3 * n);
    for (int i = 0; i < n; ++i) flat.segment<3>(3 * i) = u.row(i).transpose();
    const double exact = flat.dot(H.matrix() * flat), scalar = (u.transpose() * S * u).trace();
    EXPECT_GT(exact, 0);
    EXPECT_NEAR(scalar, exact, 1e-9 * exact);
  }
  EXPECT_EQ(tested, 2);
}

TEST(Terms, StretchHessianIsTheJacobianOfItsGradientInTension) {
  // Isotropic and stretched by 20% in every direction: alpha is positive definite at every
  // row, so the projection leaves the Hessian exact.
  for (const char* json : {R"({"surface": {"kind": "plane", "rows": 6, "cols": 7}})",
                           R"({"surface": {"kind": "sphere", "rows": 6, "cols": 8}})"}) {
    SCOPED_TRACE(json);
    const ProblemPtr p = testing::problem_from_json(json);
    const Points R = perturbed(1.2 * p->rest, 0.005, 3);
    const Eigen::MatrixX3d alpha = p->elastic->stretch().alpha(R);
    const Eigen::VectorXd& w = p->elastic->operators().weight;
    for (Eigen::Index q = 0; q < alpha.rows(); ++q) {
      if (!(w[q] > 0)) continue;  // a pole corner: no rest area, no row
      ASSERT_GT(alpha(q, 0) * alpha(q, 2) - alpha(q, 1) * alpha(q, 1), 0.0) << "row " << q << " is in tension";
    }
    expect_hessian_is_jacobian(p->elastic->stretch(), p->elastic->pattern(), R);
  }
}

TEST(Terms, ConstantBetaBendingIsAPotentialWithAnExactHessian) {
  const ProblemPtr p = testing::problem_from_json(
      R"({"surface": {"kind": "plane", "rows": 6, "cols": 6}, "material": {"constant_beta": 2.0}})");
  ASSERT_NE(p->elastic->bending(), nullptr);
  const BendingTerm& b = *p->elastic->bending();
  const Points R = perturbed(p->rest, 0.05, 11);
  expect_potential(b, R);
  expect_lagged_matrix_gives_force(b, p->elastic->pattern(), R);
  expect_hessian_is_jacobian(b, p->elastic->pattern(), R);
}

TEST(Terms, BendingEnergyIsAPotentialWithItsNormalsFrozen) {
  // On a plane, a sphere and a torus (curved rest shapes: B0 != 0), in both metrics.
  for (const char* json : {R"({"surface": {"kind": "plane", "rows": 6, "cols": 6}, "material": {"xi": [1.0, 0.5, 2.0]}})",
                           R"({"surface": {"kind": "sphere", "rows": 6, "cols": 8}, "material": {"xi": 1.0}})",
                           R"({"surface": {"kind": "torus", "rows": 6, "cols": 8}, "material": {"xi": 1.0, "metric": "paper"}})"}) {
    SCOPED_TRACE(json);
    const ProblemPtr p = testing::problem_from_json(json);
    const BendingTerm& b = *p->elastic->bending();
    ASSERT_EQ(b.form(), BendingForm::energy);
    EXPECT_TRUE(b.has_hessian());
    const Points R = perturbed(p->rest, 0.03, 13);
    expect_step_potential(b, R, b.freeze(perturbed(p->rest, 0.03, 17)));
    expect_lagged_matrix_gives_force(b, p->elastic->pattern(), R);
    expect_hessian_is_jacobian(b, p->elastic->pattern(), R);
    // The unfrozen force is the frozen gradient at the state's own normals.
    Points F = Points::Zero(R.rows(), 3);
    b.add_force(R, F);
    EXPECT_LT((F + step_gradient(b, R, b.freeze(R))).cwiseAbs().maxCoeff(), 1e-12 * F.cwiseAbs().maxCoeff());
  }
}

TEST(Terms, BendingEnergyOfImportedMeshesIsAPotentialWithItsNormalsFrozen) {
  // The grid's energy form on a mesh's second differences in its edge frames (one xi): closed
  // triangles (the tetrahedron), an open sheet, quads (the cube, the UV sphere without its vt).
  for (const char* mesh : {"tetrahedron.obj", "sheet.obj", "cube.off", "uv_sphere_seams.obj"}) {
    SCOPED_TRACE(mesh);
    const ProblemPtr p = testing::problem_from_json(std::string(R"({"surface": {"mesh": ")") + mesh + R"("}, "material": {"xi": 0.7}})",
                                                    std::string(MALHA_DATA_DIR) + "/t.json");
    ASSERT_NE(p->elastic->bending(), nullptr);
    EXPECT_EQ(p->elastic->mesh_bending(), nullptr) << "hinges only by name";
    const BendingTerm& b = *p->elastic->bending();
    const Points R = perturbed(p->rest, 0.03, 23);
    expect_step_potential(b, R, b.freeze(perturbed(p->rest, 0.03, 29)));
    expect_lagged_matrix_gives_force(b, p->elastic->pattern(), R);
    expect_hessian_is_jacobian(b, p->elastic->pattern(), R);
    const Eigen::Matrix3d Q = Eigen::AngleAxisd(1.1, Eigen::Vector3d(-1, 2, 3).normalized()).toRotationMatrix();
    const Points moved = (p->rest * Q.transpose()).rowwise() + Eigen::RowVector3d(0.5, -0.2, 0.3);
    EXPECT_LT(force_of(b, moved).cwiseAbs().maxCoeff(), 1e-12) << "a rigid motion of the rest shape is not bent";
    EXPECT_GT(force_of(b, R).cwiseAbs().maxCoeff(), 1e-3) << "a perturbed one is";
  }
}

TEST(Terms, BendingEnergyRestoresABumpOfEitherSign) {
  // A flat sheet with its centre node lifted or pushed by 0.01: the paper's xi-bending pushes
  // one sign further out (its force is quadratic in curvature); the energy's force restores both.
  auto centre_force = [](const char* form, double bump) {
    const ProblemPtr p = testing::problem_from_json(std::string(R"({"surface": {"kind": "plane", "rows": 9, "cols": 9},
      "material": {"eta": 0, "xi": 1.0, "bending": ")") + form + R"("}})");
    const std::uint32_t c = p->grid->vertex(4, 4).idx();
    Points R = p->rest;
    R(c, 1) += bump;
    Points F = Points::Zero(R.rows(), 3);
    p->elastic->bending()->add_force(R, F);
    return F(c, 1);
  };
  EXPECT_LT(centre_force("energy", 0.01), 0.0);
  EXPECT_GT(centre_force("energy", -0.01), 0.0);
  EXPECT_NEAR(centre_force("energy", 0.01), -centre_force("energy", -0.01), 1e-9) << "linear in the bump";
  const double up = centre_force("paper", 0.01), down = centre_force("paper", -0.01);
  EXPECT_TRUE(up > 0 || down < 0) << "the paper's form pushes one sign outward: " << up << ", " << down;
}

TEST(Terms, XiBendingSaysItIsNoPotentialAndIsNone) {
  // solver/MODEL.md section 6: beta = xi (B - B0) in H^T diag(beta) H is not the gradient of any
  // energy. The term says so, and the finite differences of its reported energy disagree with
  // its force by a large fraction of the force.
  const ProblemPtr p = testing::problem_from_json(
      R"({"surface": {"kind": "plane", "rows": 6, "cols": 6}, "material": {"xi": 1.0, "bending": "paper"}})");
  const BendingTerm& b = *p->elastic->bending();
  EXPECT_FALSE(b.is_potential());
  EXPECT_FALSE(b.has_hessian());
  const auto [worst, largest] = gradient_mismatch(b, perturbed(p->rest, 0.05, 5), 1e-6);
  EXPECT_GT(worst, 0.1 * largest);
  expect_lagged_matrix_gives_force(b, p->elastic->pattern(), perturbed(p->rest, 0.05, 5));
}

TEST(Terms, LoadsAreMinusTheGradientsOfTheirPotentials) {
  // Gravity and nodal forces on a sheet; pressure on a closed triangle mesh.
  const ProblemPtr sheet = testing::problem_from_json(R"({"surface": {"kind": "plane", "rows": 4, "cols": 4},
    "gravity": [0.5, -9.8, 1.0], "forces": [{"node": [1, 2], "force": [0.3, -0.2, 0.7]}]})");
  ASSERT_EQ(sheet->loads.terms().size(), 2u);
  for (const auto& t : sheet->loads.terms()) expect_potential(*t, perturbed(sheet->rest, 0.1, 2));
  const ProblemPtr tet = testing::problem_from_json(R"({"surface": {"mesh": "tetrahedron.obj"}, "pressure": 0.7})",
                                                    std::string(MALHA_DATA_DIR) + "/t.json");
  ASSERT_EQ(tet->loads.terms().size(), 2u);
  expect_potential(*tet->loads.terms()[1], perturbed(tet->rest, 0.05, 9));
}

TEST(Terms, PressureOnNonPlanarQuadsSaysItIsNoPotential) {
  // The per-corner share of a quad's vector area is not the gradient of the enclosed volume
  // once the quad is not planar: the term says so and the differences show it.
  const ProblemPtr p = testing::problem_from_json(R"({"surface": {"kind": "sphere", "rows": 6, "cols": 8}, "pressure": 1.0})");
  const Term& pressure = *p->loads.terms()[1];
  EXPECT_FALSE(pressure.is_potential());
  const auto [worst, largest] = gradient_mismatch(pressure, perturbed(p->rest, 0.05, 4), 1e-6);
  EXPECT_GT(worst, 1e-3 * largest);
}

}  // namespace
}  // namespace malha

namespace malha {
namespace {

TEST(Terms, HingeBendingOfImportedMeshesIsAPotential) {
  // Triangles (the tetrahedron, the open sheet) and quads (the UV sphere, the cube: each face's
  // normal from its vector area), perturbed away from rest.
  for (const char* json : {R"({"surface": {"mesh": "tetrahedron.obj"}, "material": {"xi": 0.7, "bending": "hinges"}})",
                           R"({"surface": {"mesh": "sheet.obj"}, "material": {"xi": 0.7, "bending": "hinges"}})",
                           R"({"surface": {"mesh": "uv_sphere_seams.obj"}, "material": {"xi": 0.7, "bending": "hinges"}})",
                           R"({"surface": {"mesh": "cube.off"}, "material": {"xi": 0.7, "bending": "hinges"}})"}) {
    SCOPED_TRACE(json);
    const ProblemPtr p = testing::problem_from_json(json, std::string(MALHA_DATA_DIR) + "/t.json");
    ASSERT_NE(p->elastic->hinges(), nullptr);
    const HingeBendingTerm& h = *p->elastic->hinges();
    EXPECT_GT(h.num_hinges(), 3u);
    const Points R = perturbed(p->rest, 0.03, 21);
    expect_potential(h, R);
    expect_lagged_matrix_gives_force(h, p->elastic->pattern(), R);
    // At rest (and any rigid motion of it) the Gauss-Newton Hessian is the exact one.
    const Eigen::Matrix3d Q = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, -2, 1).normalized()).toRotationMatrix();
    const Points moved = (p->rest * Q.transpose()).rowwise() + Eigen::RowVector3d(0.2, 0.1, -0.3);
    Points F = Points::Zero(moved.rows(), 3);
    h.add_force(moved, F);
    EXPECT_LT(F.cwiseAbs().maxCoeff(), 1e-12) << "a rigid motion of the rest shape is not bent";
    expect_hessian_is_jacobian(h, p->elastic->pattern(), moved);
  }
}

}  // namespace
}  // namespace malha

namespace malha {
namespace {

// Two triangles on the edge 0-1 (along x), the second folded by `angle` about it.
Points hinge_pair(double angle) {
  Points R(4, 3);
  R << 0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, std::cos(angle), std::sin(angle);
  return R;
}

TEST(Terms, HingeTurningThroughPiIsAShortTurnNotAFullOne) {
  FaceList faces;
  faces.add_face({0, 1, 2});
  faces.add_face({1, 0, 3});
  const Points rest = hinge_pair(0.6);  // a sharp crease, the faces 0.6 rad apart: theta0 near +-pi
  const HingeBendingTerm h(faces, rest, Eigen::VectorXd::Constant(4, 1.0));
  ASSERT_EQ(h.num_hinges(), 1u);
  const double theta0 = h.angles(rest)[0];
  // Folded 0.7 rad further, theta wraps past pi; the energy is that of a 0.7 rad turn.
  const Points folded = hinge_pair(0.6 - 0.7);
  const double theta = h.angles(folded)[0];
  ASSERT_GT(std::abs(theta - theta0), 3.14159265358979) << "the raw difference wraps: " << theta << " vs " << theta0;
  const double k = h.energy(hinge_pair(0.6 - 0.1)) / (0.1 * 0.1);
  EXPECT_NEAR(h.energy(folded), k * 0.7 * 0.7, 1e-9 * k);
  expect_potential(h, folded);
}

TEST(Terms, HingeForceStaysBoundedAsATriangleLosesItsArea) {
  // The second triangle's apex pulled onto the edge (area 1e-2 down to 1e-8 of its rest area)
  // while the hinge is turned 0.5 rad: a plain hinge's force grows as 1 / area; the faded one
  // peaks near 3% of the rest area and falls with the area after that, its energy to zero.
  FaceList faces;
  faces.add_face({0, 1, 2});
  faces.add_face({1, 0, 3});
  const Points rest = hinge_pair(0.0);
  const HingeBendingTerm h(faces, rest, Eigen::VectorXd::Constant(4, 1.0));
  ASSERT_EQ(h.num_hinges(), 1u);
  const double k = h.energy(hinge_pair(0.1)) / (0.1 * 0.1);
  double previous = 0;
  for (double fraction : {1e-2, 1e-4, 1e-6, 1e-8}) {
    SCOPED_TRACE(fraction);
    Points R = hinge_pair(0.5);
    R.row(3) = Eigen::RowVector3d(0.5, 0, 0) + fraction * (R.row(3) - Eigen::RowVector3d(0.5, 0, 0));
    const Points F = force_of(h, R);
    const double largest = F.cwiseAbs().maxCoeff();
    EXPECT_TRUE(F.allFinite());
    EXPECT_LT(largest, 50 * k);
    if (previous > 0) {
      EXPECT_LT(largest, 0.05 * previous) << "falls with the area";
    }
    previous = largest;
    EXPECT_LT(h.energy(R), 2 * fraction * fraction / (0.03 * 0.03) * k * 0.25);
    expect_potential(h, R, 1e-3 * fraction, 1e-4);
  }
  // Near rest the fade is 1 to 0.3%: half the area costs the plain hinge's energy to 0.3%.
  Points half = hinge_pair(0.3);
  half.row(3) = Eigen::RowVector3d(0.5, 0, 0) + 0.5 * (half.row(3) - Eigen::RowVector3d(0.5, 0, 0));
  EXPECT_NEAR(h.energy(half), k * 0.3 * 0.3, 3e-3 * k * 0.09);
}

// Hinge k's energy Hessian by second differences of the energy alone (no gradient involved).
Eigen::MatrixXd energy_second_differences(const HingeBendingTerm& h, const std::vector<std::uint32_t>& dofs, const Points& R,
                                          double delta) {
  const auto m = static_cast<Eigen::Index>(3 * dofs.size());
  Eigen::MatrixXd H(m, m);
  auto at = [&](Eigen::Index i, double di, Eigen::Index j, double dj) {
    Points X = R;
    X(dofs[static_cast<std::size_t>(i / 3)], i % 3) += di;
    X(dofs[static_cast<std::size_t>(j / 3)], j % 3) += dj;
    return h.energy(X);
  };
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j < m; ++j)
      H(i, j) = (at(i, delta, j, delta) - at(i, delta, j, -delta) - at(i, -delta, j, delta) + at(i, -delta, j, -delta)) /
                (4 * delta * delta);
  return H;
}

TEST(Terms, HingeHessianIsTheEnergysSecondDerivativeProjectedToSemidefinite) {
  // One hinge (so the term's energy is that hinge's), resting at a 0.4 rad crease, then folded
  // to 1.3 rad with its apexes moved off the symmetric plane: there (theta - theta0) grad^2 theta
  // makes the exact Hessian indefinite, which the Gauss-Newton part alone hid. The Hessian
  // implicit integrators assemble is that one with its negative eigenvalues set to zero.
  FaceList faces;
  faces.add_face({0, 1, 2});
  faces.add_face({1, 0, 3});
  const HingeBendingTerm h(faces, hinge_pair(0.4), Eigen::VectorXd::Constant(4, 1.0));
  ASSERT_EQ(h.num_hinges(), 1u);
  Points R = hinge_pair(1.3);
  R.row(2) += Eigen::RowVector3d(0.13, -0.05, 0.02);
  R.row(3) += Eigen::RowVector3d(-0.08, 0.03, 0.06);
  const std::vector<std::uint32_t> dofs = {0, 1, 2, 3};
  const Eigen::MatrixXd exact = h.hinge_hessian(0, R, false), projected = h.hinge_hessian(0, R, true);
  const Eigen::MatrixXd reference = energy_second_differences(h, dofs, R, 1e-4);
  const double size = reference.norm();
  EXPECT_LT((exact - reference).norm(), 1e-6 * size);
  const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(exact).eigenvalues();
  EXPECT_LT(eig.minCoeff(), -1e-3 * size) << "the folded hinge's Hessian is indefinite";
  const Eigen::VectorXd peig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(projected).eigenvalues();
  EXPECT_GT(peig.minCoeff(), -1e-12 * size);
  // Only the negative part is removed: in the exact Hessian's positive eigenvectors the two agree.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(exact);
  for (Eigen::Index k = 0; k < eig.size(); ++k)
    if (eig[k] > 1e-6 * size) {
      const Eigen::VectorXd v = es.eigenvectors().col(k);
      EXPECT_NEAR(v.dot(projected * v), eig[k], 1e-9 * size);
    }
  // Translations stay free: in the exact Hessian's null space, and so in the projection's.
  // (Rotations are not: away from equilibrium the Hessian couples them to the gradient.)
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::VectorXd t = Eigen::VectorXd::Zero(12);
    for (int j = 0; j < 4; ++j) t[3 * j + axis] = 1;
    EXPECT_LT((projected * t).norm(), 1e-7 * size);
  }
}

}  // namespace
}  // namespace malha

#include "malha/io/mesh_io.hpp"
#include "malha/topology/mesh_generators.hpp"

namespace malha {
namespace {

// A small exported UV sphere in uv mode with an anisotropic xi: the grid's bending energy on
// the mesh's second differences in the vt frame.
ProblemPtr anisotropic_uv_sphere(const char* xi) {
  GridSpec spec;
  spec.kind = GridKind::sphere;
  spec.rows = 7, spec.cols = 10;
  const std::string file = (std::filesystem::temp_directory_path() / "malha_terms_uv_sphere.obj").string();
  io::write_mesh(file, exported_grid(spec).soup);
  return testing::problem_from_json(R"({"surface": {"mesh": ")" + file + R"(", "parameters": "uv"}, "material": {"xi": )" +
                                    xi + "}}");
}

TEST(Terms, AnisotropicBendingOfUvMeshesIsTheGridsEnergyWithItsNormalsFrozen) {
  const ProblemPtr p = anisotropic_uv_sphere("[0.05, 0.01, 0.002]");
  ASSERT_NE(p->elastic->bending(), nullptr);
  EXPECT_EQ(p->elastic->mesh_bending(), nullptr) << "anisotropic: second differences, not hinges";
  const BendingTerm& b = *p->elastic->bending();
  ASSERT_EQ(b.form(), BendingForm::energy);
  const Points R = perturbed(p->rest, 0.02, 9);
  expect_step_potential(b, R, b.freeze(perturbed(p->rest, 0.02, 17)));
  expect_lagged_matrix_gives_force(b, p->elastic->pattern(), R);
  expect_hessian_is_jacobian(b, p->elastic->pattern(), R);
  // A rigid motion of the rest shape is not bent (B = n . H r turns with it).
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(-0.9, Eigen::Vector3d(2, 1, -1).normalized()).toRotationMatrix();
  const Points moved = (p->rest * Q.transpose()).rowwise() + Eigen::RowVector3d(-0.4, 0.7, 0.1);
  EXPECT_LT(force_of(b, moved).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(b.energy(moved), 1e-24);
}

}  // namespace
}  // namespace malha
