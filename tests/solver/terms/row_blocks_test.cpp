// The fused kernels (solver/terms/row_blocks.hpp) against the operators' own sparse products,
// on every grid kind and on the UV-mapped data meshes with anisotropic bending; and the same
// bits for 1, 2 and 4 threads.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <thread>

#include "../problems.hpp"
#include "malha/solver/parallel.hpp"

namespace malha {
namespace {

Points perturbed(const Points& rest, double scale) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-scale, scale);
  Points R = rest;
  for (Eigen::Index i = 0; i < R.size(); ++i) R.data()[i] += u(rng);
  return R;
}

// The stretch energy and gradient written out with sparse products (solver/MODEL.md section 2):
// E = 1/4 sum_q w sum_ij eta_ij (G_ij - G0_ij)^2, grad = sum_ij D_i^T diag(w alpha_ij) D_j r.
double stretch_reference(const StretchTerm& t, const DifferenceOperators& ops, const Points& R, Points& G) {
  const Eigen::MatrixX3d d1 = ops.D[0] * R, d2 = ops.D[1] * R;
  const Eigen::MatrixX3d& eta = t.eta();
  const Eigen::MatrixX3d& G0 = t.rest_metric();
  const Eigen::VectorXd e11 = d1.rowwise().squaredNorm() - G0.col(0);
  const Eigen::VectorXd e12 = (d1.array() * d2.array()).rowwise().sum().matrix() - G0.col(1);
  const Eigen::VectorXd e22 = d2.rowwise().squaredNorm() - G0.col(2);
  const Eigen::VectorXd a11 = eta.col(0).cwiseProduct(e11), a12 = eta.col(1).cwiseProduct(e12), a22 = eta.col(2).cwiseProduct(e22);
  const Eigen::VectorXd& w = ops.weight;
  const Points f1 = w.cwiseProduct(a11).asDiagonal() * d1 + w.cwiseProduct(a12).asDiagonal() * d2;
  const Points f2 = w.cwiseProduct(a12).asDiagonal() * d1 + w.cwiseProduct(a22).asDiagonal() * d2;
  G = Points(ops.D[0].transpose() * f1) + Points(ops.D[1].transpose() * f2);
  return 0.25 * w.dot(a11.cwiseProduct(e11) + 2 * a12.cwiseProduct(e12) + a22.cwiseProduct(e22));
}

// The frozen-normal bending energy and gradient: E = 1/2 sum_q w sum_ij xi_ij (n . H_ij r - B0_ij)^2.
double bending_reference(const BendingTerm& t, const DifferenceOperators& ops, const Eigen::MatrixX3d& xi, const Points& R,
                         const Points& n, Points& G) {
  const RowSparseMatrix* H[3] = {&ops.H11, &ops.H12, &ops.H22};
  const double multiplicity[3] = {1, 2, 1};
  double energy = 0;
  G = Points::Zero(R.rows(), 3);
  for (int c = 0; c < 3; ++c) {
    const Points h = *H[c] * R;
    const Eigen::VectorXd d = (h.array() * n.array()).rowwise().sum().matrix() - t.rest_curvature().col(c);
    const Eigen::VectorXd s = multiplicity[c] * ops.weight.cwiseProduct(xi.col(c)).cwiseProduct(d);
    energy += 0.5 * s.dot(d);
    G += H[c]->transpose() * Points(s.asDiagonal() * n);
  }
  return energy;
}

struct Case {
  std::string name, surface;
  std::string xi = "0.002";
  std::string eta = "[3, 1, 2]";  // anisotropic where the surface has parameter directions
};
const Case kCases[] = {
    {"plane", R"({"kind": "plane", "rows": 9, "cols": 7})"},
    {"cylinder", R"({"kind": "cylinder", "rows": 8, "cols": 10})"},
    {"sphere", R"({"kind": "sphere", "rows": 9, "cols": 12})"},
    {"torus", R"({"kind": "torus", "rows": 8, "cols": 14})"},
    {"plane_paper_metric", R"({"kind": "plane", "rows": 6, "cols": 11})"},
    {"uv_torus", R"({"mesh": ")" MALHA_DATA_DIR R"(/meshes/uv_torus.obj", "parameters": "uv"})", "[0.002, 0.001, 0.004]"},
    {"uv_sphere", R"({"mesh": ")" MALHA_DATA_DIR R"(/meshes/uv_sphere.obj", "parameters": "uv"})", "[0.004, 0.001, 0.002]"},
    {"uv_sheet", R"({"mesh": ")" MALHA_DATA_DIR R"(/meshes/uv_sheet.obj", "parameters": "uv"})", "[0.001, 0.002, 0.003]"},
    {"irregular_sphere", R"({"mesh": ")" MALHA_DATA_DIR R"(/meshes/irregular_sphere.obj"})", "0", "2"},
};

std::shared_ptr<const Problem> problem(const Case& c) {
  const std::string metric = c.name == "plane_paper_metric" ? "paper" : "physical";
  return testing::problem_from_json(R"({"surface": )" + c.surface + R"(, "material": {"metric": ")" + metric +
                                    R"(", "eta": )" + c.eta + R"(, "xi": )" + c.xi + "}}");
}

double relative(const Points& a, const Points& b) { return (a - b).cwiseAbs().maxCoeff() / std::max(1e-300, b.cwiseAbs().maxCoeff()); }

TEST(RowBlocks, StretchEqualsTheSparseProductsOnEverySurfaceKind) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(c.name);
    const auto p = problem(c);
    const StretchTerm& t = p->elastic->stretch();
    const Points R = perturbed(p->rest, 0.02);
    Points G_ref, G = Points::Zero(R.rows(), 3);
    const double e_ref = stretch_reference(t, p->elastic->operators(), R, G_ref);
    const double e = t.add_step_energy_and_gradient(R, Points(), G);
    ASSERT_GT(e_ref, 0);
    EXPECT_NEAR(e, e_ref, 1e-12 * e_ref);
    EXPECT_NEAR(t.energy(R), e_ref, 1e-12 * e_ref);
    EXPECT_LT(relative(G, G_ref), 1e-12);
    Points F = Points::Zero(R.rows(), 3);
    t.add_force(R, F);
    EXPECT_LT(relative(-F, G_ref), 1e-12);
  }
}

TEST(RowBlocks, BendingEqualsTheSparseProductsOnEverySurfaceKind) {
  int checked = 0;
  for (const Case& c : kCases) {
    const auto p = problem(c);
    const BendingTerm* t = p->elastic->bending();
    if (!t) continue;  // the irregular sphere bends by hinges
    SCOPED_TRACE(c.name);
    ++checked;
    const Points R = perturbed(p->rest, 0.02);
    // Normals frozen at another state than R, as BDF2 freezes them at its extrapolation.
    const Points frozen_at = perturbed(p->rest, 0.01), n = t->row_normals(frozen_at), frozen = t->freeze(frozen_at);
    const Eigen::MatrixX3d& xi = t->xi();
    const auto& ops = p->elastic->operators();
    Points G_ref, G = Points::Zero(R.rows(), 3);
    const double e_ref = bending_reference(*t, ops, xi, R, n, G_ref);
    const double e = t->add_step_energy_and_gradient(R, frozen, G);
    ASSERT_GT(e_ref, 0);
    EXPECT_NEAR(e, e_ref, 1e-12 * e_ref);
    EXPECT_NEAR(t->step_energy(R, frozen), e_ref, 1e-12 * e_ref);
    EXPECT_LT(relative(G, G_ref), 1e-12);
    // The force is the gradient with the normals frozen at R itself.
    Points F = Points::Zero(R.rows(), 3), G_at_R;
    t->add_force(R, F);
    bending_reference(*t, ops, xi, R, t->row_normals(R), G_at_R);
    EXPECT_LT(relative(-F, G_at_R), 1e-12);
  }
  EXPECT_EQ(checked, 8);
}

bool same_bits(const Points& a, const Points& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

TEST(RowBlocks, ThreadCountsGiveTheSameBits) {
  if (!threaded_build()) GTEST_SKIP() << "built without OpenMP (MALHA_OPENMP=OFF): one thread only";
  // A 64 x 64 sheet has 63^2 cells, about 31 chunks: every thread gets work.
  const auto p = testing::problem_from_json(
      R"({"surface": {"kind": "sphere", "rows": 40, "cols": 64}, "material": {"eta": [3, 1, 2], "xi": [0.002, 0.001, 0.003]}})");
  const Points R = perturbed(p->rest, 0.01);
  const auto frozen = p->elastic->freeze(R);
  std::vector<Points> gradients;
  std::vector<double> energies;
  for (int threads : {1, 2, 4}) {
    set_threads(threads);
    ASSERT_EQ(malha::threads(), threads);
    Points G = Points::Zero(R.rows(), 3);
    energies.push_back(p->elastic->add_step_energy_and_gradient(R, frozen, G));
    gradients.push_back(G);
  }
  set_threads(0);
  for (std::size_t k = 1; k < gradients.size(); ++k) {
    EXPECT_TRUE(same_bits(gradients[k], gradients[0])) << "threads run " << k;
    EXPECT_EQ(std::memcmp(&energies[k], &energies[0], sizeof(double)), 0);
  }
}

TEST(RowBlocks, ConcurrentEvaluationsOfOneProblemDoNotShareScratch) {
  // Two threads evaluate one problem's terms at two states at once, each many times; the
  // kernels' scratch arrays are per calling thread, so each result is the one a lone
  // evaluation gives, to the bit. A grid (its own kernels), a grid under the tension field (its
  // stretch on RowBlocks, 1833 blocks: BlockScatter's threaded buffer) and a mesh (RowBlocks),
  // their kernels on one thread and on two.
  const std::vector<int> teams = threaded_build() ? std::vector<int>{1, 2} : std::vector<int>{1};
  const std::pair<const char*, const char*> cases[] = {
      {R"({"kind": "plane", "rows": 48, "cols": 40})", "paper"},
      {R"({"kind": "plane", "rows": 48, "cols": 40})", "tension_field"},
      {R"({"mesh": ")" MALHA_DATA_DIR R"(/meshes/irregular_sphere.obj"})", "paper"}};
  for (int team : teams)
  for (const auto& [surface, compression] : cases) {
    SCOPED_TRACE(std::string(surface) + " " + compression + " on " + std::to_string(team) + " threads");
    set_threads(team);
    const auto p = testing::problem_from_json(std::string(R"({"surface": )") + surface +
                                              R"(, "material": {"eta": 2, "xi": 0.003, "compression": ")" + compression + "\"}}");
    const Points states[2] = {perturbed(p->rest, 0.01), perturbed(p->rest, 0.03)};
    Points expected[2];
    double expected_energy[2];
    for (int k = 0; k < 2; ++k) {
      expected[k] = Points::Zero(p->rest.rows(), 3);
      expected_energy[k] = p->elastic->add_step_energy_and_gradient(states[k], p->elastic->freeze(states[k]), expected[k]);
    }
    int mismatches[2] = {0, 0};
    auto work = [&](int k) {
      const auto frozen = p->elastic->freeze(states[k]);
      for (int i = 0; i < 200; ++i) {
        Points G = Points::Zero(p->rest.rows(), 3);
        const double e = p->elastic->add_step_energy_and_gradient(states[k], frozen, G);
        if (!same_bits(G, expected[k]) || std::memcmp(&e, &expected_energy[k], sizeof e) != 0) ++mismatches[k];
      }
    };
    std::thread a(work, 0), b(work, 1);
    a.join();
    b.join();
    set_threads(0);
    EXPECT_EQ(mismatches[0], 0);
    EXPECT_EQ(mismatches[1], 0);
  }
}

}  // namespace
}  // namespace malha
