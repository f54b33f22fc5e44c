#include "solver/elastic_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

#include "topology/error.hpp"

namespace malha {

Material Material::uniform(std::size_t rows, double eta, double xi) {
  Material m;
  m.eta = Eigen::MatrixX3d::Constant(static_cast<Eigen::Index>(rows), 3, eta);
  m.xi = Eigen::MatrixX3d::Constant(static_cast<Eigen::Index>(rows), 3, xi);
  return m;
}

namespace {
// Row-wise dot products of two (rows x 3) matrices.
Eigen::VectorXd rowdot(const Eigen::MatrixX3d& a, const Eigen::MatrixX3d& b) {
  return (a.array() * b.array()).rowwise().sum();
}
}  // namespace

ElasticModel::ElasticModel(DifferenceOperators ops, Material material, const Points& rest, FaceList faces)
    : ops_(std::move(ops)), material_(std::move(material)), faces_(std::move(faces)) {
  const auto rows = static_cast<Eigen::Index>(ops_.num_rows());
  if (material_.eta.rows() != rows)
    throw Error("material has " + std::to_string(material_.eta.rows()) + " stretch values for " +
                std::to_string(rows) + " quadrature points");
  if (material_.xi.size() == 0) material_.xi = Eigen::MatrixX3d::Zero(rows, 3);
  if (material_.xi.rows() != rows) throw Error("material's bending values do not match the quadrature points");
  if (rest.rows() != static_cast<Eigen::Index>(ops_.num_dofs)) throw Error("rest shape size does not match the DOFs");
  bending_ = material_.needs_bending();
  if (bending_ && !ops_.has_bending) throw Error("bending requested but the operators were built without it");
  rest_ = rest;
  G0_ = metric(rest);
  B0_ = curvature(rest);
  build_pattern();
}

Eigen::MatrixX3d ElasticModel::metric(const Points& R) const {
  // G_ij = D_i r . D_j r row by row, straight from the compressed rows: this runs every step,
  // and two sparse products into temporaries followed by row-wise reductions cost three times
  // as much.
  const RowSparseMatrix& A = ops_.D[0];
  const RowSparseMatrix& B = ops_.D[1];
  const auto rows = static_cast<Eigen::Index>(ops_.num_rows());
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

Eigen::MatrixX3d ElasticModel::curvature(const Points& R) const {
  const auto rows = static_cast<Eigen::Index>(ops_.num_rows());
  Eigen::MatrixX3d B = Eigen::MatrixX3d::Zero(rows, 3);
  if (!ops_.has_bending) return B;
  const Points vn = vertex_normals(faces_, R);
  Eigen::MatrixX3d n(rows, 3);
  for (Eigen::Index q = 0; q < rows; ++q) n.row(q) = vn.row(ops_.row_dof[static_cast<std::size_t>(q)]);
  B.col(0) = rowdot(n, ops_.H11 * R);
  B.col(1) = rowdot(n, ops_.H12 * R);
  B.col(2) = rowdot(n, ops_.H22 * R);
  return B;
}

ElasticWeights ElasticModel::weights(const Points& R) const {
  ElasticWeights w;
  w.alpha = material_.eta.cwiseProduct(metric(R) - G0_);
  if (material_.tension_field)
    for (Eigen::Index q = 0; q < w.alpha.rows(); ++q) {
      // Eigen-decomposition of the symmetric 2x2 [a b; b c], negative eigenvalues set to 0.
      const double a = w.alpha(q, 0), b = w.alpha(q, 1), c = w.alpha(q, 2);
      const double mean = 0.5 * (a + c), radius = std::hypot(0.5 * (a - c), b);
      const double l1 = mean + radius, l2 = mean - radius;
      if (l2 >= 0) continue;
      if (l1 <= 0) {
        w.alpha.row(q).setZero();
        continue;
      }
      // Keep only the l1 part: l1 u u^T with u the unit eigenvector of l1.
      Eigen::Vector2d u = std::abs(b) > 1e-300 ? Eigen::Vector2d(b, l1 - a) : (a >= c ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(0, 1));
      u.normalize();
      w.alpha(q, 0) = l1 * u.x() * u.x();
      w.alpha(q, 1) = l1 * u.x() * u.y();
      w.alpha(q, 2) = l1 * u.y() * u.y();
    }
  if (!bending_) return w;
  if (material_.constant_beta)
    w.beta = Eigen::MatrixX3d::Constant(static_cast<Eigen::Index>(ops_.num_rows()), 3, *material_.constant_beta);
  else
    w.beta = material_.xi.cwiseProduct(curvature(R) - B0_);
  return w;
}

void ElasticModel::build_pattern() {
  // Every product term of K: (left operator, right operator, term slot, multiplicity).
  struct Term {
    const RowSparseMatrix* left;
    const RowSparseMatrix* right;
    std::uint8_t slot;
    double scale;
  };
  std::vector<Term> terms = {{&ops_.D[0], &ops_.D[0], 0, 1.0},
                             {&ops_.D[0], &ops_.D[1], 1, 1.0},
                             {&ops_.D[1], &ops_.D[0], 1, 1.0},  // D2^T alpha21 D1, alpha21 = alpha12
                             {&ops_.D[1], &ops_.D[1], 2, 1.0}};
  if (bending_) {
    terms.push_back({&ops_.H11, &ops_.H11, 3, 1.0});
    terms.push_back({&ops_.H12, &ops_.H12, 4, 2.0});  // H12 and H21 are the same operator
    terms.push_back({&ops_.H22, &ops_.H22, 5, 1.0});
  }
  const int n = static_cast<int>(ops_.num_dofs);
  std::vector<Eigen::Triplet<double, int>> trip;
  for (int i = 0; i < n; ++i) trip.emplace_back(i, i, 1.0);  // the mass and damping diagonal
  struct Raw {
    std::uint32_t row;
    std::uint8_t slot;
    int a, b;
    double factor;
  };
  std::vector<Raw> raw;
  for (const Term& t : terms)
    for (int q = 0; q < t.left->outerSize(); ++q)
      for (RowSparseMatrix::InnerIterator l(*t.left, q); l; ++l)
        for (RowSparseMatrix::InnerIterator r(*t.right, q); r; ++r) {
          raw.push_back({static_cast<std::uint32_t>(q), t.slot, static_cast<int>(l.col()),
                         static_cast<int>(r.col()), t.scale * l.value() * r.value()});
          trip.emplace_back(static_cast<int>(l.col()), static_cast<int>(r.col()), 1.0);
        }
  pattern_.resize(n, n);
  pattern_.setFromTriplets(trip.begin(), trip.end());
  pattern_.makeCompressed();
  pattern_.coeffs().setZero();
  auto index_of = [&](int a, int b) {
    const int* begin = pattern_.innerIndexPtr() + pattern_.outerIndexPtr()[b];
    const int* end = pattern_.innerIndexPtr() + pattern_.outerIndexPtr()[b + 1];
    return static_cast<int>(std::lower_bound(begin, end, a) - pattern_.innerIndexPtr());
  };
  diag_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) diag_[static_cast<std::size_t>(i)] = index_of(i, i);
  // Group contributions by (slot, row) so each step reads a coefficient once per group.
  std::stable_sort(raw.begin(), raw.end(), [](const Raw& x, const Raw& y) {
    return x.row != y.row ? x.row < y.row : x.slot < y.slot;
  });
  // alpha11 depends only on the row of D1 (and eta11), alpha22 on D2's; beta11 and beta22 on
  // the row of H11 / H22 and the normal at the row's DOF. Equal keys mean equal coefficients.
  auto key_of = [&](std::uint32_t q, std::uint8_t slot, std::string& key) {
    const RowSparseMatrix* op = nullptr;
    double material = 0;
    switch (slot) {
      case 0: op = &ops_.D[0]; material = material_.eta(q, 0); break;
      case 2: op = &ops_.D[1]; material = material_.eta(q, 2); break;
      case 3: op = &ops_.H11; material = material_.xi(q, 0); break;
      case 5: op = &ops_.H22; material = material_.xi(q, 2); break;
      default: return false;
    }
    key.assign(reinterpret_cast<const char*>(&slot), 1);
    key.append(reinterpret_cast<const char*>(&material), sizeof material);
    if (slot >= 3) key.append(reinterpret_cast<const char*>(&ops_.row_dof[q]), sizeof(std::uint32_t));
    for (RowSparseMatrix::InnerIterator it(*op, static_cast<int>(q)); it; ++it) {
      const int c = static_cast<int>(it.col());
      const double v = it.value();
      key.append(reinterpret_cast<const char*>(&c), sizeof c);
      key.append(reinterpret_cast<const char*>(&v), sizeof v);
    }
    return true;
  };
  std::unordered_map<std::string, std::size_t> shared;
  std::string key;
  for (std::size_t k = 0; k < raw.size();) {
    const std::uint32_t q = raw[k].row;
    const std::uint8_t slot = raw[k].slot;
    std::size_t end = k;
    while (end < raw.size() && raw[end].row == q && raw[end].slot == slot) ++end;
    const double w = ops_.weight[static_cast<Eigen::Index>(q)];
    if (key_of(q, slot, key)) {
      const auto [it, fresh] = shared.emplace(key, groups_.size());
      if (!fresh) {
        groups_[it->second].weight += w;
        k = end;
        continue;
      }
    }
    Group g{q, slot, w, static_cast<std::uint32_t>(target_.size()), 0};
    for (; k < end; ++k) {
      target_.push_back(index_of(raw[k].a, raw[k].b));
      factor_.push_back(raw[k].factor);
    }
    g.last = static_cast<std::uint32_t>(target_.size());
    groups_.push_back(g);
  }
}

void ElasticModel::assemble(const ElasticWeights& w, SparseMatrix& K) const {
  double* value = K.valuePtr();
  std::fill(value, value + K.nonZeros(), 0.0);
  for (const Group& g : groups_) {
    const double c = g.weight * (g.term < 3 ? w.alpha(g.row, g.term) : w.beta(g.row, g.term - 3));
    if (c == 0.0) continue;
    for (std::uint32_t k = g.first; k < g.last; ++k) value[target_[k]] += c * factor_[k];
  }
}

SparseMatrix ElasticModel::stiffness(const Points& R) const {
  SparseMatrix K = pattern_;
  assemble(weights(R), K);
  return K;
}

Points ElasticModel::elastic_force(const Points& R) const { return stiffness(R) * R; }

double ElasticModel::stretch_energy(const Points& R) const {
  const Eigen::MatrixX3d d = metric(R) - G0_;
  const Eigen::MatrixX3d e = material_.eta.cwiseProduct(d.cwiseProduct(d));
  return 0.25 * (ops_.weight.array() * (e.col(0) + 2 * e.col(1) + e.col(2)).array()).sum();
}

double ElasticModel::bending_energy(const Points& R) const {
  if (!bending_) return 0.0;
  if (material_.constant_beta) {
    // A constant beta makes the bending force linear, the gradient of 1/2 sum w beta |H r|^2.
    auto sq = [&](const RowSparseMatrix& H) { return Eigen::VectorXd((H * R).rowwise().squaredNorm()); };
    const Eigen::VectorXd e = sq(ops_.H11) + 2 * sq(ops_.H12) + sq(ops_.H22);
    return 0.5 * *material_.constant_beta * ops_.weight.dot(e);
  }
  const Eigen::MatrixX3d d = curvature(R) - B0_;
  const Eigen::MatrixX3d e = material_.xi.cwiseProduct(d.cwiseProduct(d));
  return 0.25 * (ops_.weight.array() * (e.col(0) + 2 * e.col(1) + e.col(2)).array()).sum();
}

}  // namespace malha
