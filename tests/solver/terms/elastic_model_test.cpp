// The elastic model: zero force on the rest shape and on rigid motions of it; the stretch force
// is the exact gradient of 1/4 sum w eta (G - G0)^2; K's pattern is fixed at set-up.
#include <gtest/gtest.h>

#include "tests/fixtures.hpp"

#include <Eigen/Geometry>
#include <Eigen/Eigenvalues>
#include <random>

#include "malha/solver/discretization/operators.hpp"
#include "malha/solver/terms/elastic_model.hpp"
#include "malha/topology/error.hpp"
#include "malha/topology/surface.hpp"

namespace malha {
namespace {

GridSurface grid(GridKind kind, SeamTreatment seams, int rows, int cols) {
  return testing::make_test_grid(kind, seams, rows, cols);
}

ElasticModel model_for(const GridSurface& g, double eta, double xi) {
  DifferenceOperators ops = grid_operators(g, xi != 0);
  Material m = Material::uniform(ops.num_rows(), eta, xi);
  return ElasticModel(std::move(ops), std::move(m), g.positions, face_list(g.mesh));
}

Points rigid_motion(const Points& R) {
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  return (R * Q.transpose()).rowwise() + Eigen::RowVector3d(0.3, -1.2, 2.0);
}

struct Case {
  GridKind kind;
  SeamTreatment seams;
  double xi;
};

class RestForce : public ::testing::TestWithParam<Case> {};

TEST_P(RestForce, ZeroOnRestShapeAndRigidMotions) {
  const Case c = GetParam();
  const GridSurface g = grid(c.kind, c.seams, 9, 12);
  const ElasticModel model = model_for(g, 0.3, c.xi);
  const double scale = 1e-12 * (1 + c.xi) * model.operators().weight.sum();
  const Points e0 = model.elastic_force(g.positions);
  EXPECT_LT(e0.cwiseAbs().maxCoeff(), scale);
  const Points e1 = model.elastic_force(rigid_motion(g.positions));
  EXPECT_LT(e1.cwiseAbs().maxCoeff(), 1e3 * scale) << "a rigid motion must not load the surface";
  // And a non-rigid deformation does.
  Points stretched = g.positions;
  stretched.col(0) *= 1.2;
  EXPECT_GT(model.elastic_force(stretched).cwiseAbs().maxCoeff(), 1e-4);
}

INSTANTIATE_TEST_SUITE_P(
    Surfaces, RestForce,
    ::testing::Values(Case{GridKind::plane, SeamTreatment::welded, 0.0}, Case{GridKind::plane, SeamTreatment::welded, 0.5},
                      Case{GridKind::cylinder, SeamTreatment::welded, 0.5}, Case{GridKind::sphere, SeamTreatment::welded, 0.5},
                      Case{GridKind::sphere, SeamTreatment::terzopoulos, 0.5}, Case{GridKind::torus, SeamTreatment::welded, 0.5}),
    [](const auto& p) {
      return to_string(p.param.kind) + "_" + to_string(p.param.seams) + (p.param.xi > 0 ? "_bending" : "_stretch");
    });

// The stretch force against its energy by finite differences, on plane, sphere, torus and a
// mesh: tests/solver/terms/term_test.cpp (one helper for every term).

TEST(ElasticModel, WithoutXiNoBendingOperatorsAreBuilt) {
  const GridSurface g = grid(GridKind::plane, SeamTreatment::welded, 8, 8);
  const ElasticModel stretch = model_for(g, 0.3, 0.0);
  EXPECT_FALSE(stretch.has_bending());
  EXPECT_EQ(stretch.operators().H11.nonZeros(), 0);
  const ElasticModel bend = model_for(g, 0.3, 1.0);
  EXPECT_TRUE(bend.has_bending());
  // Bending widens the stencil: the pattern of K grows.
  EXPECT_GT(bend.pattern().nonZeros(), stretch.pattern().nonZeros());
}

TEST(ElasticModel, RestMetricOfAFlatSheetIsTheIdentity) {
  // Arc-length parameters: every cell corner of a flat sheet sees G0 = I.
  const GridSurface g = grid(GridKind::plane, SeamTreatment::welded, 5, 6);
  const ElasticModel m = model_for(g, 0.3, 0.0);
  const Eigen::MatrixX3d& G0 = m.stretch().rest_metric();
  EXPECT_EQ(G0.rows(), 4 * 4 * 5);
  EXPECT_NEAR((G0.col(0).array() - 1).abs().maxCoeff(), 0.0, 1e-12);
  EXPECT_NEAR(G0.col(1).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  EXPECT_NEAR((G0.col(2).array() - 1).abs().maxCoeff(), 0.0, 1e-12);
  // The weights add up to the sheet's area.
  EXPECT_NEAR(m.operators().weight.sum(), 1.0, 1e-12);
}

TEST(ElasticModel, MeshOperatorsHaveIdentityRestMetric) {
  const GridSurface g = grid(GridKind::sphere, SeamTreatment::welded, 9, 10);
  const DifferenceOperators ops = mesh_operators(g.mesh, g.positions);
  const ElasticModel m(ops, Material::uniform(ops.num_rows(), 0.3), g.positions, face_list(g.mesh));
  const Eigen::MatrixX3d& G0 = m.stretch().rest_metric();
  EXPECT_NEAR((G0.col(0).array() - 1).abs().maxCoeff(), 0.0, 1e-12);
  EXPECT_NEAR(G0.col(1).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  EXPECT_NEAR((G0.col(2).array() - 1).abs().maxCoeff(), 0.0, 1e-12);
  EXPECT_NEAR(ops.weight.sum(), 4 * 3.14159265358979 * 0.25, 0.2);
  EXPECT_LT(m.elastic_force(rigid_motion(g.positions)).cwiseAbs().maxCoeff(), 1e-12);
}

// A regular k-gon in the x-y plane, one face.
Surface polygon(std::size_t k) {
  PolygonSoup soup;
  soup.positions.resize(static_cast<Eigen::Index>(k), 3);
  std::vector<std::uint32_t> face;
  for (std::size_t i = 0; i < k; ++i) {
    const double a = 2 * 3.14159265358979323846 * static_cast<double>(i) / static_cast<double>(k);
    soup.positions.row(static_cast<Eigen::Index>(i)) << std::cos(a), std::sin(a), 0;
    face.push_back(static_cast<std::uint32_t>(i));
  }
  soup.add_face(face);
  return build_surface(soup);
}

TEST(ElasticModel, ALargePolygonIsTheMeanOfItsFansAndAHugeOneIsRefused) {
  // The fans of a 300-gon: 300 x 298 triangles, 89,400 of them distinct but for the 300 that
  // two fans share; their weights sum to the polygon's area and the rows' shares to 1 each.
  const Surface s = polygon(300);
  const DifferenceOperators ops = mesh_operators(s.mesh, s.positions);
  EXPECT_EQ(ops.num_rows(), 300u * 298u - 300u);
  EXPECT_NEAR(ops.weight.sum(), 0.5 * 300 * std::sin(2 * 3.14159265358979323846 / 300), 1e-12);
  try {
    mesh_operators(polygon(513).mesh, polygon(513).positions);
    FAIL() << "a 513-gon is k (k - 2) triangles";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("face 1 has 513 corners, more than 512"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace malha

namespace malha {
namespace {

// K assembled on the shared pattern against the direct sum sum_ij D_i^T diag(w alpha_ij) D_j,
// and its smallest eigenvalue.
struct StiffnessCheck {
  double difference, largest, smallest_eigenvalue;
};
StiffnessCheck check_stiffness(const ElasticModel& m, const Points& R) {
  const DifferenceOperators& ops = m.operators();
  const Eigen::MatrixX3d a = m.stretch().alpha(R);
  auto diag = [&](int c) {
    const Eigen::VectorXd d = ops.weight.cwiseProduct(a.col(c));
    SparseMatrix W(d.size(), d.size());
    for (Eigen::Index i = 0; i < d.size(); ++i) W.insert(i, i) = d[i];
    return W;
  };
  const SparseMatrix D1 = ops.D[0], D2 = ops.D[1];
  const SparseMatrix direct = SparseMatrix(D1.transpose()) * diag(0) * D1 + SparseMatrix(D1.transpose()) * diag(1) * D2 +
                              SparseMatrix(D2.transpose()) * diag(1) * D1 + SparseMatrix(D2.transpose()) * diag(2) * D2;
  const Eigen::MatrixXd K(m.stiffness(R)), Kd(direct);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(K);
  return {(K - Kd).cwiseAbs().maxCoeff(), Kd.cwiseAbs().maxCoeff(), es.eigenvalues().minCoeff()};
}

TEST(ElasticModel, TensionFieldStiffnessIsTheDirectSumAndPositiveSemidefinite) {
  // A sheet squeezed along x and sheared at random: compression and tension side by side, so
  // the projection acts row by row.
  const GridSurface g = grid(GridKind::plane, SeamTreatment::welded, 9, 9);
  DifferenceOperators ops = grid_operators(g, false);
  Material mat = Material::uniform(ops.num_rows(), 0.3);
  mat.tension_field = true;
  const ElasticModel m(std::move(ops), mat, g.positions, face_list(g.mesh));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.03, 0.03);
  Points R = g.positions;
  R.col(0) *= 0.8;
  R.col(2) *= 1.1;
  for (Eigen::Index i = 0; i < R.size(); ++i) R.data()[i] += u(rng);
  const StiffnessCheck c = check_stiffness(m, R);
  EXPECT_GT(c.largest, 0.1);
  EXPECT_LT(c.difference, 1e-12 * c.largest) << "rows that share an edge have their own projected alpha";
  EXPECT_GT(c.smallest_eigenvalue, -1e-12 * c.largest) << "the projected K is positive semi-definite";
  // The paper's alpha goes negative under compression: K is indefinite there.
  const ElasticModel paper(grid_operators(g, false), Material::uniform(4 * 8 * 8, 0.3), g.positions, face_list(g.mesh));
  const StiffnessCheck p = check_stiffness(paper, R);
  EXPECT_LT(p.difference, 1e-12 * p.largest);
  EXPECT_LT(p.smallest_eigenvalue, -1e-4 * p.largest);
}

}  // namespace
}  // namespace malha
