#include "solver/terms/bending.hpp"

#include "solver/discretization/geometry.hpp"
#include "topology/error.hpp"

namespace malha {

namespace {
// Row-wise dot products of two (rows x 3) matrices.
Eigen::VectorXd rowdot(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b) {
  return (a.array() * b.array()).rowwise().sum();
}
}  // namespace

BendingTerm::BendingTerm(std::shared_ptr<const DifferenceOperators> ops, Eigen::MatrixX3d xi,
                         std::optional<double> constant_beta, const Points& rest, FaceList faces)
    : ops_(std::move(ops)), xi_(std::move(xi)), constant_beta_(constant_beta), faces_(std::move(faces)) {
  if (!ops_->has_bending) throw Error("bending requested but the operators were built without it");
  if (xi_.rows() != static_cast<Eigen::Index>(ops_->num_rows()))
    throw Error("material's bending values do not match the quadrature points");
  B0_ = curvature(rest);
  products_ = OperatorProducts({{&ops_->H11, &ops_->H11, 0, 1.0},
                                {&ops_->H12, &ops_->H12, 1, 2.0},  // H12 and H21 are the same operator
                                {&ops_->H22, &ops_->H22, 2, 1.0}});
}

Eigen::MatrixX3d BendingTerm::curvature(const Points& R) const {
  const auto rows = static_cast<Eigen::Index>(ops_->num_rows());
  Eigen::MatrixX3d B(rows, 3);
  const Points vn = vertex_normals(faces_, R);
  Eigen::MatrixX3d n(rows, 3);
  for (Eigen::Index q = 0; q < rows; ++q) n.row(q) = vn.row(ops_->row_dof[static_cast<std::size_t>(q)]);
  B.col(0) = rowdot(n, ops_->H11 * R);
  B.col(1) = rowdot(n, ops_->H12 * R);
  B.col(2) = rowdot(n, ops_->H22 * R);
  return B;
}

void BendingTerm::bind(const SparseMatrix& pattern) {
  pattern_ = pattern;
  // beta11 and beta22 depend only on the row of H11 / H22, xi and the normal at the row's DOF:
  // the four cell corners at one node share one group.
  products_.bind(pattern, ops_->weight, [this](std::uint32_t q, std::uint8_t slot, std::string& key) {
    if (slot == 1) return false;
    const RowSparseMatrix& op = slot == 0 ? ops_->H11 : ops_->H22;
    const double material = xi_(q, slot);
    const std::uint8_t tag = static_cast<std::uint8_t>(slot + 3);
    key.assign(reinterpret_cast<const char*>(&tag), 1);
    key.append(reinterpret_cast<const char*>(&material), sizeof material);
    key.append(reinterpret_cast<const char*>(&ops_->row_dof[q]), sizeof(std::uint32_t));
    for (RowSparseMatrix::InnerIterator it(op, static_cast<int>(q)); it; ++it) {
      const int c = static_cast<int>(it.col());
      const double v = it.value();
      key.append(reinterpret_cast<const char*>(&c), sizeof c);
      key.append(reinterpret_cast<const char*>(&v), sizeof v);
    }
    return true;
  });
  if (constant_beta_) {
    constant_values_.assign(static_cast<std::size_t>(pattern.nonZeros()), 0.0);
    const double beta = *constant_beta_;
    products_.add_to(constant_values_.data(), [beta](std::uint32_t, std::uint8_t) { return beta; });
  }
}

void BendingTerm::add_lagged_stiffness(const Points& R, double* values) const {
  if (constant_beta_) {
    for (std::size_t k = 0; k < constant_values_.size(); ++k) values[k] += constant_values_[k];
    return;
  }
  const Eigen::MatrixX3d beta = xi_.cwiseProduct(curvature(R) - B0_);
  products_.add_to(values, [&](std::uint32_t q, std::uint8_t slot) { return beta(q, slot); });
}

void BendingTerm::add_force(const Points& R, Points& F) const {
  SparseMatrix K = pattern_;
  K.coeffs().setZero();
  add_lagged_stiffness(R, K.valuePtr());
  F -= K * R;
}

void BendingTerm::add_hessian(const Points&, BlockHessian& H) const {
  // Constant beta: the energy is quadratic and the same for x, y and z, so its Hessian is
  // K (x) I3, constant. (has_hessian() is false for xi-based bending.)
  for (std::size_t k = 0; k < constant_values_.size(); ++k)
    if (constant_values_[k] != 0.0) H.add_identity(static_cast<int>(k), constant_values_[k]);
}

double BendingTerm::energy(const Points& R) const {
  if (constant_beta_) {
    auto sq = [&](const RowSparseMatrix& H) { return Eigen::VectorXd((H * R).rowwise().squaredNorm()); };
    const Eigen::VectorXd e = sq(ops_->H11) + 2 * sq(ops_->H12) + sq(ops_->H22);
    return 0.5 * *constant_beta_ * ops_->weight.dot(e);
  }
  const Eigen::MatrixX3d d = curvature(R) - B0_;
  const Eigen::MatrixX3d e = xi_.cwiseProduct(d.cwiseProduct(d));
  return 0.25 * (ops_->weight.array() * (e.col(0) + 2 * e.col(1) + e.col(2)).array()).sum();
}

}  // namespace malha
