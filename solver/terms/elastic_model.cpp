#include "malha/solver/terms/elastic_model.hpp"

#include <algorithm>
#include <cstring>
#include <string>

#include "malha/solver/linear/sparse_slots.hpp"
#include "malha/topology/error.hpp"

namespace malha {

Material Material::uniform(std::size_t rows, double eta, double xi) {
  Material m;
  m.eta = Eigen::MatrixX3d::Constant(static_cast<Eigen::Index>(rows), 3, eta);
  m.xi = Eigen::MatrixX3d::Constant(static_cast<Eigen::Index>(rows), 3, xi);
  return m;
}

ElasticModel::ElasticModel(DifferenceOperators ops, Material material, const Points& rest, FaceList faces,
                           std::unique_ptr<ElasticTerm> mesh_bending)
    : ops_(std::make_shared<const DifferenceOperators>(std::move(ops))), mesh_bending_(std::move(mesh_bending)), rest_(rest) {
  const auto rows = static_cast<Eigen::Index>(ops_->num_rows());
  if (rest.rows() != static_cast<Eigen::Index>(ops_->num_dofs)) throw Error("rest shape size does not match the DOFs");
  stretch_ = std::make_unique<StretchTerm>(ops_, std::move(material.eta), material.tension_field, rest);
  terms_.push_back(stretch_.get());
  if (material.xi.size() == 0) material.xi = Eigen::MatrixX3d::Zero(rows, 3);
  if (material.xi.rows() != rows) throw Error("material's bending values do not match the quadrature points");
  if (material.needs_bending()) {
    bending_ = std::make_unique<BendingTerm>(ops_, std::move(material.xi), material.constant_beta, material.bending, rest,
                                             std::move(faces));
    terms_.push_back(bending_.get());
  }
  if (mesh_bending_) terms_.push_back(mesh_bending_.get());
  // The paper's bending and constant beta take their force as K(R) R: they need the pattern.
  if (bending_ && (bending_->constant_beta() || bending_->form() == BendingForm::paper)) bind_matrices();
}

void ElasticModel::bind_matrices() const {
  std::call_once(*bound_, [this] {
    // The pattern: the mass and damping diagonal plus every entry a term can fill.
    const int n = static_cast<int>(ops_->num_dofs);
    std::vector<std::pair<int, int>> entries;
    for (const ElasticTerm* t : terms_) t->pattern_entries(entries);
    // Each term lists an entry once per row that fills it, and a mesh's bending rows are about
    // 12 DOFs wide: distinct entries only, before the triplets double them.
    std::sort(entries.begin(), entries.end());
    entries.erase(std::unique(entries.begin(), entries.end()), entries.end());
    entries.shrink_to_fit();
    std::vector<Eigen::Triplet<double, int>> trip;
    trip.reserve(entries.size() + static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) trip.emplace_back(i, i, 1.0);
    for (const auto& [a, b] : entries) trip.emplace_back(a, b, 1.0);
    pattern_.resize(n, n);
    pattern_.setFromTriplets(trip.begin(), trip.end());
    pattern_.makeCompressed();
    pattern_.coeffs().setZero();
    diag_.resize(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) diag_[static_cast<std::size_t>(i)] = slot_of(pattern_, i, i);
    stretch_->bind(pattern_);
    if (bending_) bending_->bind(pattern_);
    if (mesh_bending_) mesh_bending_->bind(pattern_);
  });
}

void ElasticModel::assemble(const Points& R, SparseMatrix& K) const {
  bind_matrices();
  double* value = K.valuePtr();
  std::fill(value, value + K.nonZeros(), 0.0);
  for (const ElasticTerm* t : terms_) t->add_lagged_stiffness(R, value);
}

SparseMatrix ElasticModel::stiffness(const Points& R) const {
  SparseMatrix K = pattern();
  assemble(R, K);
  return K;
}

void ElasticModel::add_lagged_load(const Points& R, Points& b) const {
  bind_matrices();
  for (const ElasticTerm* t : terms_) t->add_lagged_load(R, b);
}

Points ElasticModel::elastic_force(const Points& R) const {
  Points F = Points::Zero(R.rows(), 3);
  for (const ElasticTerm* t : terms_) t->add_force(R, F);
  return -F;
}

double ElasticEvaluation::bending() const {
  double b = 0;
  for (std::size_t k = 1; k < energy.size(); ++k) b += energy[k];
  return b;
}

bool ElasticEvaluation::at(const Points& X) const {
  return R.rows() == X.rows() && R.size() > 0 &&
         std::memcmp(R.data(), X.data(), sizeof(double) * static_cast<std::size_t>(X.size())) == 0;
}

void ElasticModel::evaluate(const Points& R, bool force, ElasticEvaluation& out) const {
  out.R = R;
  out.energy.resize(terms_.size());
  out.has_force = force;
  if (!force) {
    for (std::size_t k = 0; k < terms_.size(); ++k) out.energy[k] = terms_[k]->energy(R);
    return;
  }
  out.force.setZero(R.rows(), 3);
  // Each term's step energy and gradient with what it freezes taken at R itself: its energy()
  // and, negated, its force (the paper's xi-bending: its force, whose energy is only reported).
  for (std::size_t k = 0; k < terms_.size(); ++k)
    out.energy[k] = terms_[k]->add_step_energy_and_gradient(R, terms_[k]->freeze(R), out.force);
}

std::vector<Points> ElasticModel::freeze(const Points& R) const {
  std::vector<Points> frozen;
  for (const ElasticTerm* t : terms_) frozen.push_back(t->freeze(R));
  return frozen;
}

double ElasticModel::step_energy(const Points& R, const std::vector<Points>& frozen) const {
  double e = 0;
  for (std::size_t k = 0; k < terms_.size(); ++k) e += terms_[k]->step_energy(R, frozen[k]);
  return e;
}

double ElasticModel::add_step_energy_and_gradient(const Points& R, const std::vector<Points>& frozen, Points& G) const {
  double e = 0;
  for (std::size_t k = 0; k < terms_.size(); ++k) e += terms_[k]->add_step_energy_and_gradient(R, frozen[k], G);
  return e;
}

Points ElasticModel::step_gradient(const Points& R, const std::vector<Points>& frozen) const {
  Points G = Points::Zero(R.rows(), 3);
  for (std::size_t k = 0; k < terms_.size(); ++k) terms_[k]->add_step_gradient(R, frozen[k], G);
  return G;
}

bool ElasticModel::has_hessian() const {
  for (const ElasticTerm* t : terms_)
    if (!t->has_hessian()) return false;
  return true;
}

void ElasticModel::add_hessian(const Points& R, const std::vector<Points>& frozen, BlockHessian& H) const {
  bind_matrices();
  for (std::size_t k = 0; k < terms_.size(); ++k) terms_[k]->add_hessian(R, frozen[k], H);
}

SparseMatrix ElasticModel::rest_stiffness() const {
  SparseMatrix S = pattern();
  S.coeffs().setZero();
  for (const ElasticTerm* t : terms_) t->add_rest_stiffness(rest_, S.valuePtr());
  return S;
}

}  // namespace malha
