#include "malha/solver/terms/bending.hpp"

#include <algorithm>

#include "malha/solver/discretization/geometry.hpp"
#include "malha/solver/linear/sparse_slots.hpp"
#include "malha/solver/terms/row_blocks_impl.hpp"
#include "malha/topology/error.hpp"

namespace malha {

namespace {
// Each H_ij counted as often as it appears in sum_ij (H12 = H21).
constexpr double kMultiplicity[3] = {1.0, 2.0, 1.0};

// n_q . (H r)_q for every row q of H, straight from the compressed rows (this runs at every
// iteration of the implicit integrators; sparse products into temporaries cost twice as much).
Eigen::VectorXd normal_component(const RowSparseMatrix& H, const Points& R, const Points& n) {
  Eigen::VectorXd b(H.rows());
  const Eigen::Index stride = R.rows();
  const double* x = R.data();
  for (Eigen::Index q = 0; q < H.rows(); ++q) {
    double h[3] = {0, 0, 0};
    for (int k = H.outerIndexPtr()[q]; k < H.outerIndexPtr()[q + 1]; ++k) {
      const Eigen::Index c = H.innerIndexPtr()[k];
      const double v = H.valuePtr()[k];
      h[0] += v * x[c];
      h[1] += v * x[c + stride];
      h[2] += v * x[c + 2 * stride];
    }
    b[q] = n(q, 0) * h[0] + n(q, 1) * h[1] + n(q, 2) * h[2];
  }
  return b;
}

}  // namespace

BendingTerm::BendingTerm(std::shared_ptr<const DifferenceOperators> ops, Eigen::MatrixX3d xi,
                         std::optional<double> constant_beta, BendingForm form, const Points& rest, FaceList faces)
    : ops_(std::move(ops)),
      xi_(std::move(xi)),
      constant_beta_(constant_beta),
      form_(form),
      faces_(std::move(faces)),
      incident_(vertex_faces(faces_, static_cast<std::size_t>(rest.rows()))) {
  if (!ops_->has_bending) throw Error("bending requested but the operators were built without it");
  if (form_ == BendingForm::hinges) throw Error("hinge bending is HingeBendingTerm's, not the second differences'");
  if (xi_.rows() != static_cast<Eigen::Index>(ops_->num_rows()))
    throw Error("material's bending values do not match the quadrature points");
  B0_ = curvature(rest);
  products_ = OperatorProducts({{&ops_->H11, &ops_->H11, 0, kMultiplicity[0]},
                                {&ops_->H12, &ops_->H12, 1, kMultiplicity[1]},
                                {&ops_->H22, &ops_->H22, 2, kMultiplicity[2]}});
  s_.resize(xi_.rows(), 3);
  for (int c = 0; c < 3; ++c) s_.col(c) = kMultiplicity[c] * ops_->weight.cwiseProduct(xi_.col(c));
  if (ops_->grid)
    grid_ = GridBendingKernel(*ops_->grid, s_, B0_, ops_->num_dofs);
  else
    blocks_ = RowBlocks<3>({&ops_->H11, &ops_->H12, &ops_->H22}, 12);  // a polygon's triangles
}

Points BendingTerm::row_normals(const Points& R) const {
  const Points vn = vertex_normals(faces_, incident_, R);
  Points n(static_cast<Eigen::Index>(ops_->num_rows()), 3);
  if (!ops_->row_triangle.empty()) {
    for (Eigen::Index q = 0; q < n.rows(); ++q) {
      const auto& t = ops_->row_triangle[static_cast<std::size_t>(q)];
      n.row(q) = (vn.row(t[0]) + vn.row(t[1]) + vn.row(t[2])).normalized();
    }
    return n;
  }
  // A grid's row takes its node's normal: one column at a time (Eigen's row copies gather).
  const std::uint32_t* dof = ops_->row_dof.data();
  for (Eigen::Index c = 0; c < 3; ++c) {
    const double* from = vn.col(c).data();
    double* to = n.col(c).data();
    for (Eigen::Index q = 0; q < n.rows(); ++q) to[q] = from[dof[q]];
  }
  return n;
}

Eigen::MatrixX3d BendingTerm::curvature(const Points& R, const Points& n) const {
  Eigen::MatrixX3d B(n.rows(), 3);
  B.col(0) = normal_component(ops_->H11, R, n);
  B.col(1) = normal_component(ops_->H12, R, n);
  B.col(2) = normal_component(ops_->H22, R, n);
  return B;
}

Eigen::MatrixX3d BendingTerm::curvature(const Points& R) const { return curvature(R, row_normals(R)); }

void BendingTerm::bind(const SparseMatrix& pattern) {
  pattern_ = pattern;
  // beta11 and beta22 depend only on the row of H11 / H22, xi and the normal at the row's DOF:
  // the four cell corners at one node share one group.
  products_.bind(pattern, ops_->weight, [this](std::uint32_t q, std::uint8_t slot, std::string& key) {
    if (slot == 1) return false;
    // A mesh row's normal is its triangle's, not its DOF's: no two rows share one.
    OperatorProducts::row_key(static_cast<std::uint8_t>(slot + 3), xi_(q, slot), ops_->row_triangle.empty() ? &ops_->row_dof[q] : &q,
                              slot == 0 ? ops_->H11 : ops_->H22,
                              q, key);
    return true;
  });
  if (constant_beta_) {
    constant_values_.assign(static_cast<std::size_t>(pattern.nonZeros()), 0.0);
    const double beta = *constant_beta_;
    products_.add_to(constant_values_.data(), [beta](std::uint32_t, std::uint8_t) { return beta; });
  } else if (form_ == BendingForm::energy) {
    constant_values_.assign(static_cast<std::size_t>(pattern.nonZeros()), 0.0);
    products_.add_to(constant_values_.data(), [this](std::uint32_t q, std::uint8_t slot) { return xi_(q, slot); });
    const RowSparseMatrix* H[3] = {&ops_->H11, &ops_->H12, &ops_->H22};
    for (int c = 0; c < 3; ++c) {
      RowEntries& r = rows_[c];
      r = RowEntries{};
      r.start.push_back(0);
      r.pair_start.push_back(0);
      for (int q = 0; q < H[c]->outerSize(); ++q) {
        for (RowSparseMatrix::InnerIterator it(*H[c], q); it; ++it) {
          r.dofs.push_back(static_cast<int>(it.col()));
          r.coef.push_back(it.value());
        }
        const int b = r.start.back(), e = static_cast<int>(r.dofs.size());
        for (int i = b; i < e; ++i)
          for (int j = b; j < e; ++j) r.pairs.push_back(slot_of(pattern, r.dofs[static_cast<std::size_t>(i)], r.dofs[static_cast<std::size_t>(j)]));
        r.start.push_back(e);
        r.pair_start.push_back(static_cast<int>(r.pairs.size()));
      }
    }
    // The lagged load multiplies by it every step: kept as a matrix, not rebuilt per step.
    constant_matrix_ = pattern;
    std::copy(constant_values_.begin(), constant_values_.end(), constant_matrix_.valuePtr());
  }
}

void BendingTerm::add_lagged_stiffness(const Points& R, double* values) const {
  if (!constant_values_.empty()) {
    for (std::size_t k = 0; k < constant_values_.size(); ++k) values[k] += constant_values_[k];
    return;
  }
  const Eigen::MatrixX3d beta = xi_.cwiseProduct(curvature(R) - B0_);
  products_.add_to(values, [&](std::uint32_t q, std::uint8_t slot) { return beta(q, slot); });
}

void BendingTerm::add_lagged_load(const Points& R, Points& b) const {
  if (linear() || form_ == BendingForm::paper) return;
  // b = K_iso R + f(R): the implicit isotropic part cancels at R itself, leaving f(R).
  b += constant_matrix_ * R;
  add_force(R, b);
}

Points BendingTerm::freeze(const Points& R) const {
  if (linear() || form_ == BendingForm::paper) return Points();
  // A grid row's normal is its DOF's: the grid kernel reads one per DOF.
  return grid_.empty() ? row_normals(R) : vertex_normals(faces_, incident_, R);
}

namespace {
// One row's bending energy with its normal n frozen, 1/2 sum_c s_c (n . d_c - B0_c)^2 over
// c = 11, 12, 22 (s_c = multiplicity w xi_c), and its derivative s_c (n . d_c - B0_c) n in
// each second difference d_c.
struct BendingRow {
  const double* s[3];
  const double* b0[3];
  const double* n[3];  // the frozen row normals' x, y and z
  bool gradient;
  double operator()(int q, const double d[3][3], double f[3][3]) const {
    const double nx = n[0][q], ny = n[1][q], nz = n[2][q];
    double energy = 0;
    for (int c = 0; c < 3; ++c) {
      const double diff = nx * d[c][0] + ny * d[c][1] + nz * d[c][2] - b0[c][q];
      const double sd = s[c][q] * diff;
      energy += 0.5 * sd * diff;
      if (gradient) {
        f[c][0] = sd * nx;
        f[c][1] = sd * ny;
        f[c][2] = sd * nz;
      }
    }
    return energy;
  }
};
}  // namespace

double BendingTerm::frozen_energy(const Points& R, const Points& n, double sign, Points* G) const {
  if (!grid_.empty()) return grid_.evaluate(R, n, G, sign);
  const BendingRow row{{s_.col(0).data(), s_.col(1).data(), s_.col(2).data()},
                       {B0_.col(0).data(), B0_.col(1).data(), B0_.col(2).data()},
                       {n.col(0).data(), n.col(1).data(), n.col(2).data()},
                       G != nullptr};
  return blocks_.evaluate(R, G, sign, row);
}

// BendingRow: per component the curvature 6, its weight 1, energy 3, forces 3.
double BendingTerm::evaluation_flops() const { return grid_.empty() ? blocks_.flops(39) : grid_.flops(); }

double BendingTerm::step_energy(const Points& R, const Points& n) const {
  if (linear() || form_ == BendingForm::paper) return energy(R);
  return frozen_energy(R, n, 1.0, nullptr);
}

void BendingTerm::add_step_gradient(const Points& R, const Points& n, Points& G) const {
  if (linear() || form_ == BendingForm::paper) {
    Points F = Points::Zero(R.rows(), 3);
    add_force(R, F);
    G -= F;
    return;
  }
  frozen_energy(R, n, 1.0, &G);
}

double BendingTerm::add_step_energy_and_gradient(const Points& R, const Points& n, Points& G) const {
  if (linear() || form_ == BendingForm::paper) return ElasticTerm::add_step_energy_and_gradient(R, n, G);
  return frozen_energy(R, n, 1.0, &G);
}

void BendingTerm::add_force(const Points& R, Points& F) const {
  if (linear() || form_ == BendingForm::paper) {
    SparseMatrix K = pattern_;
    K.coeffs().setZero();
    add_lagged_stiffness(R, K.valuePtr());
    F -= K * R;
    return;
  }
  frozen_energy(R, freeze(R), -1.0, &F);
}

void BendingTerm::add_hessian(const Points&, const Points& n, BlockHessian& H) const {
  if (linear()) {
    // Constant beta: the energy is quadratic and the same for x, y and z, so its Hessian is
    // K (x) I3, constant.
    for (std::size_t k = 0; k < constant_values_.size(); ++k)
      if (constant_values_[k] != 0.0) H.add_identity(static_cast<int>(k), constant_values_[k]);
    return;
  }
  // Energy form, normals frozen: sum_ij H_ij^T diag(c w xi_ij) H_ij (x) n n^T per row (a grid
  // row's normal is its DOF's, as freeze() keeps them).
  for (int c = 0; c < 3; ++c) {
    const RowEntries& r = rows_[c];
    for (std::size_t q = 0; q + 1 < r.start.size(); ++q) {
      const double s = kMultiplicity[c] * ops_->weight[static_cast<Eigen::Index>(q)] * xi_(static_cast<Eigen::Index>(q), c);
      if (s == 0.0) continue;
      const auto at = static_cast<Eigen::Index>(grid_.empty() ? q : ops_->row_dof[q]);
      const Eigen::Vector3d nq = n.row(at).transpose();
      const Eigen::Matrix3d nn = nq * nq.transpose();
      const int b = r.start[q], m = r.start[q + 1] - b;
      const int* pairs = r.pairs.data() + r.pair_start[q];
      for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) H.add(pairs[i * m + j], (s * r.coef[static_cast<std::size_t>(b + i)] * r.coef[static_cast<std::size_t>(b + j)]) * nn);
    }
  }
}

double BendingTerm::energy(const Points& R) const {
  if (constant_beta_) {
    auto sq = [&](const RowSparseMatrix& H) { return Eigen::VectorXd((H * R).rowwise().squaredNorm()); };
    const Eigen::VectorXd e = sq(ops_->H11) + 2 * sq(ops_->H12) + sq(ops_->H22);
    return 0.5 * *constant_beta_ * ops_->weight.dot(e);
  }
  if (form_ == BendingForm::energy) return step_energy(R, freeze(R));
  const Eigen::MatrixX3d d = curvature(R) - B0_;
  const Eigen::MatrixX3d e = xi_.cwiseProduct(d.cwiseProduct(d));
  return 0.25 * (ops_->weight.array() * (e.col(0) + 2 * e.col(1) + e.col(2)).array()).sum();
}

}  // namespace malha
