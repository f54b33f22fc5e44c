#include "malha/solver/terms/stretch.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>

#include "malha/solver/linear/sparse_slots.hpp"
#include "malha/solver/terms/row_blocks_impl.hpp"
#include "malha/topology/error.hpp"

namespace malha {

namespace {
using Mat6 = Eigen::Matrix<double, 6, 6>;
}

StretchTerm::StretchTerm(std::shared_ptr<const DifferenceOperators> ops, Eigen::MatrixX3d eta, bool tension_field,
                         const Points& rest)
    : ops_(std::move(ops)), eta_(std::move(eta)), tension_field_(tension_field) {
  const auto rows = static_cast<Eigen::Index>(ops_->num_rows());
  if (eta_.rows() != rows)
    throw Error("material has " + std::to_string(eta_.rows()) + " stretch values for " + std::to_string(rows) +
                " quadrature points");
  G0_ = metric(rest);
  products_ = OperatorProducts({{&ops_->D[0], &ops_->D[0], 0, 1.0},
                                {&ops_->D[0], &ops_->D[1], 1, 1.0},
                                {&ops_->D[1], &ops_->D[0], 1, 1.0},  // D2^T alpha21 D1, alpha21 = alpha12
                                {&ops_->D[1], &ops_->D[1], 2, 1.0}});
  // A grid's cells have their own kernel; the tension field's projection, a branch per row,
  // stays with the general one.
  if (ops_->grid && !tension_field_)
    grid_ = GridStretchKernel(*ops_->grid, ops_->weight, eta_, G0_, ops_->num_dofs);
  else
    blocks_ = RowBlocks<2>({&ops_->D[0], &ops_->D[1]}, 4);  // a grid cell's corners, a polygon's triangles
}

Eigen::MatrixX3d StretchTerm::metric(const Points& R) const {
  // G_ij = D_i r . D_j r row by row, straight from the compressed rows: this runs every step,
  // and two sparse products into temporaries followed by row-wise reductions cost three times
  // as much.
  const RowSparseMatrix& A = ops_->D[0];
  const RowSparseMatrix& B = ops_->D[1];
  const auto rows = static_cast<Eigen::Index>(ops_->num_rows());
  Eigen::MatrixX3d G(rows, 3);
  const double* x = R.data();
  const Eigen::Index n = R.rows();
  auto apply = [&](const RowSparseMatrix& D, Eigen::Index q, double g[3]) {
    g[0] = g[1] = g[2] = 0;
    for (int k = D.outerIndexPtr()[q]; k < D.outerIndexPtr()[q + 1]; ++k) {
      const Eigen::Index c = D.innerIndexPtr()[k];
      const double v = D.valuePtr()[k];
      g[0] += v * x[c];
      g[1] += v * x[c + n];
      g[2] += v * x[c + 2 * n];
    }
  };
  for (Eigen::Index q = 0; q < rows; ++q) {
    double a[3], b[3];
    apply(A, q, a);
    apply(B, q, b);
    G(q, 0) = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
    G(q, 1) = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    G(q, 2) = b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
  }
  return G;
}

namespace {
// The tension field: the symmetric 2x2 [a b; b c] with its negative eigenvalue set to 0.
void project_onto_tension(double& a, double& b, double& c) {
  const double mean = 0.5 * (a + c), radius = std::hypot(0.5 * (a - c), b);
  const double l1 = mean + radius, l2 = mean - radius;
  if (l2 >= 0) return;
  if (l1 <= 0) {
    a = b = c = 0;
    return;
  }
  // Keep only the l1 part: l1 u u^T with u the unit eigenvector of l1.
  Eigen::Vector2d u = std::abs(b) > 1e-300 ? Eigen::Vector2d(b, l1 - a) : (a >= c ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(0, 1));
  u.normalize();
  a = l1 * u.x() * u.x();
  b = l1 * u.x() * u.y();
  c = l1 * u.y() * u.y();
}
}  // namespace

Eigen::MatrixX3d StretchTerm::alpha(const Points& R) const {
  Eigen::MatrixX3d alpha = eta_.cwiseProduct(metric(R) - G0_);
  if (tension_field_)
    for (Eigen::Index q = 0; q < alpha.rows(); ++q) project_onto_tension(alpha(q, 0), alpha(q, 1), alpha(q, 2));
  return alpha;
}

namespace {
// One row's stretch energy 1/4 w sum_ij alpha_ij (G_ij - G0_ij) and its derivative in the
// row's two first differences: f_i = w sum_j alpha_ij d_j (alpha tension-field projected when
// asked; its energy is then the projected stress against the strain).
struct StretchRow {
  const double *eta11, *eta12, *eta22, *g11, *g12, *g22, *w;
  bool tension_field, gradient;
  double operator()(int q, const double d[2][3], double f[2][3]) const {
    const double e11 = d[0][0] * d[0][0] + d[0][1] * d[0][1] + d[0][2] * d[0][2] - g11[q];
    const double e12 = d[0][0] * d[1][0] + d[0][1] * d[1][1] + d[0][2] * d[1][2] - g12[q];
    const double e22 = d[1][0] * d[1][0] + d[1][1] * d[1][1] + d[1][2] * d[1][2] - g22[q];
    double a11 = eta11[q] * e11, a12 = eta12[q] * e12, a22 = eta22[q] * e22;
    if (tension_field) project_onto_tension(a11, a12, a22);
    if (gradient)
      for (int j = 0; j < 3; ++j) {
        f[0][j] = w[q] * (a11 * d[0][j] + a12 * d[1][j]);
        f[1][j] = w[q] * (a12 * d[0][j] + a22 * d[1][j]);
      }
    return 0.25 * w[q] * (a11 * e11 + 2 * a12 * e12 + a22 * e22);
  }
};
}  // namespace

double StretchTerm::add_gradient(const Points& R, double sign, Points* G) const {
  // e = sum_ij D_i^T diag(w alpha_ij) D_j r without assembling K: per row, f_i = w sum_j
  // alpha_ij D_j r, then D_i^T f_i, a grid cell's four corners or a polygon's triangles at once.
  if (!grid_.empty()) return grid_.evaluate(R, G, sign);
  const StretchRow row{eta_.col(0).data(), eta_.col(1).data(), eta_.col(2).data(), G0_.col(0).data(), G0_.col(1).data(),
                       G0_.col(2).data(), ops_->weight.data(), tension_field_, G != nullptr};
  return blocks_.evaluate(R, G, sign, row);
}

double StretchTerm::energy(const Points& R) const { return add_gradient(R, 1.0, nullptr); }

// StretchRow: the metric 15, strain 3, alpha 3, forces 24, energy 8.
double StretchTerm::evaluation_flops() const { return grid_.empty() ? blocks_.flops(53) : grid_.flops(); }

void StretchTerm::bind(const SparseMatrix& pattern) {
  // alpha11 depends only on the row of D1 (and eta11), alpha22 on D2's: equal keys mean
  // equal coefficients, so the cell corners that share an edge share one group. Not so with
  // the tension field: its projected alpha11 depends on the row's alpha12 and alpha22 too.
  products_.bind(pattern, ops_->weight, [this](std::uint32_t q, std::uint8_t slot, std::string& key) {
    if (slot == 1 || tension_field_) return false;
    OperatorProducts::row_key(slot, eta_(q, slot), nullptr, ops_->D[slot == 0 ? 0 : 1], q, key);
    return true;
  });
  // Per quadrature row: the DOFs its two differences touch and the pattern slots between them.
  row_start_.assign(1, 0);
  pair_start_.assign(1, 0);
  row_dofs_.clear();
  row_coef_.clear();
  row_pairs_.clear();
  for (int q = 0; q < static_cast<int>(ops_->num_rows()); ++q) {
    std::vector<std::pair<int, std::array<double, 2>>> local;
    for (int d = 0; d < 2; ++d)
      for (RowSparseMatrix::InnerIterator it(ops_->D[d], q); it; ++it) {
        auto f = std::find_if(local.begin(), local.end(), [&](const auto& e) { return e.first == it.col(); });
        if (f == local.end()) {
          local.push_back({static_cast<int>(it.col()), {0.0, 0.0}});
          f = local.end() - 1;
        }
        f->second[static_cast<std::size_t>(d)] += it.value();
      }
    for (const auto& [dof, c] : local) {
      row_dofs_.push_back(dof);
      row_coef_.push_back(c[0]);
      row_coef_.push_back(c[1]);
    }
    for (const auto& [a, ca] : local)
      for (const auto& [b, cb] : local) row_pairs_.push_back(slot_of(pattern, a, b));
    row_start_.push_back(static_cast<int>(row_dofs_.size()));
    pair_start_.push_back(static_cast<int>(row_pairs_.size()));
  }
}

void StretchTerm::add_lagged_stiffness(const Points& R, double* values) const {
  const Eigen::MatrixX3d a = alpha(R);
  products_.add_to(values, [&](std::uint32_t q, std::uint8_t slot) { return a(q, slot); });
}

void StretchTerm::add_rest_stiffness(const Points&, double* values) const {
  // Coefficient columns are 11, 12, 22; the mixed slot is left out so the sum stays a
  // positive semi-definite Laplacian.
  products_.add_to(values, [&](std::uint32_t q, std::uint8_t slot) {
    return slot == 1 ? 0.0 : 2.0 * eta_(q, slot) * G0_(q, slot);
  });
}

void StretchTerm::add_force(const Points& R, Points& F) const { add_gradient(R, -1.0, &F); }

void StretchTerm::add_step_gradient(const Points& R, const Points&, Points& G) const { add_gradient(R, 1.0, &G); }

double StretchTerm::add_step_energy_and_gradient(const Points& R, const Points&, Points& G) const {
  return add_gradient(R, 1.0, &G);
}

void StretchTerm::add_hessian(const Points& x, const Points&, BlockHessian& H) const {
  const DifferenceOperators& ops = *ops_;
  const Eigen::MatrixX3d d1 = ops.D[0] * x, d2 = ops.D[1] * x;
  for (int q = 0; q < static_cast<int>(ops.num_rows()); ++q) {
    const Eigen::Vector3d g[2] = {d1.row(q).transpose(), d2.row(q).transpose()};
    const double eta[2][2] = {{eta_(q, 0), eta_(q, 1)}, {eta_(q, 1), eta_(q, 2)}};
    double alpha[2][2];
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) alpha[i][j] = eta[i][j] * (g[i].dot(g[j]) - G0_(q, i + j));
    // d^2 E / dg_k dg_l = w [alpha_kl I + delta_kl sum_j eta_kj g_j g_j^T + eta_kl g_l g_k^T]
    Mat6 Hq = Mat6::Zero();
    for (int k = 0; k < 2; ++k)
      for (int l = 0; l < 2; ++l) {
        Eigen::Matrix3d b = alpha[k][l] * Eigen::Matrix3d::Identity() + eta[k][l] * g[l] * g[k].transpose();
        if (k == l)
          for (int j = 0; j < 2; ++j) b += eta[k][j] * g[j] * g[j].transpose();
        Hq.block<3, 3>(3 * k, 3 * l) = b;
      }
    Hq *= ops.weight[q];
    // With equal eta the non-alpha part is positive semi-definite, so a positive
    // semi-definite alpha needs no projection; otherwise clamp negative eigenvalues.
    const bool isotropic = eta[0][0] == eta[0][1] && eta[0][1] == eta[1][1];
    const bool alpha_psd = alpha[0][0] >= 0 && alpha[1][1] >= 0 && alpha[0][0] * alpha[1][1] >= alpha[0][1] * alpha[0][1];
    if (!(isotropic && alpha_psd)) {
      Eigen::SelfAdjointEigenSolver<Mat6> es(Hq);
      const Eigen::Matrix<double, 6, 1> lam = es.eigenvalues().cwiseMax(0.0);
      Hq = es.eigenvectors() * lam.asDiagonal() * es.eigenvectors().transpose();
    }
    const int m = row_start_[static_cast<std::size_t>(q) + 1] - row_start_[static_cast<std::size_t>(q)];
    const double* c = row_coef_.data() + 2 * row_start_[static_cast<std::size_t>(q)];
    const int* pairs = row_pairs_.data() + pair_start_[static_cast<std::size_t>(q)];
    for (int a = 0; a < m; ++a)
      for (int b = 0; b < m; ++b) {
        const int k = pairs[a * m + b];
        if (!H.active(k)) continue;
        // 3x3 block: sum_{k,l} c_a^k c_b^l Hq_{kl}
        Eigen::Matrix3d blk = Eigen::Matrix3d::Zero();
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 2; ++j) blk += c[2 * a + i] * c[2 * b + j] * Hq.block<3, 3>(3 * i, 3 * j);
        H.add(k, blk);
      }
  }
}

}  // namespace malha
