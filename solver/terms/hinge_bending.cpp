#include "malha/solver/terms/hinge_bending.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "malha/solver/linear/sparse_slots.hpp"

namespace malha {

HingeBendingTerm::HingeBendingTerm(const FaceList& faces, const Points& rest, const Eigen::VectorXd& xi)
    : set_(faces, rest), rest_(rest) {
  for (const HingeSet::Hinge& h : set_.hinges()) {
    const double a0 = set_.area_vector(h.face[0], rest).norm(), a1 = set_.area_vector(h.face[1], rest).norm();
    const double length2 = (rest.row(h.tip) - rest.row(h.tail)).squaredNorm();
    // |e|^2 / (2 (A + A')): a regular triangle or quad mesh rolled about one of its edge
    // directions then stores the grid's 1/2 xi kappa^2 per unit area (one bent edge per cell,
    // theta = kappa h, A + A' = h^2); about other directions it stores more (MODEL.md).
    stiffness_.push_back(h.weight * 0.5 * (xi[h.tail] + xi[h.tip]) * 0.5 * length2 / (a0 + a1));
    rest_area2_.push_back({a0 * a0, a1 * a1});
  }
}

Eigen::VectorXd HingeBendingTerm::angles(const Points& R) const {
  const auto& hinges = set_.hinges();
  Eigen::VectorXd out(static_cast<Eigen::Index>(hinges.size()));
  for (std::size_t k = 0; k < hinges.size(); ++k) out[static_cast<Eigen::Index>(k)] = set_.angle(hinges[k], R, nullptr);
  return out;
}

// The fade Phi = phi(a0) phi(a1) / (phi(a0_rest) phi(a1_rest)), phi(a) = |a|^2 / (|a|^2 + d^2),
// d = kFade |a_rest|: 1 at rest and within 0.3% of it down to half a triangle's rest area, and
// to 0 as a triangle's area does. A hinge's angle turns infinitely fast as one of its
// triangles passes through zero area (a soft membrane crumpled in compression does that), so
// the faded energy k Phi (theta - theta0)^2 keeps its force bounded where the plain one's
// is not.
constexpr double kFade = 0.03;
double HingeBendingTerm::fade(std::size_t k, const Points& R, std::vector<Eigen::Vector3d>* gradient) const {
  const HingeSet::Hinge& h = set_.hinges()[k];
  double phi[2], dphi[2];
  Eigen::Vector3d a[2];
  for (int side = 0; side < 2; ++side) {
    a[side] = set_.area_vector(h.face[side], R);
    const double s = a[side].squaredNorm(), s0 = rest_area2_[k][static_cast<std::size_t>(side)], d2 = kFade * kFade * s0;
    const double rest = s0 / (s0 + d2);
    phi[side] = s / (s + d2) / rest;
    dphi[side] = d2 / ((s + d2) * (s + d2)) / rest;  // d phi / d |a|^2
  }
  if (gradient) {
    gradient->assign(h.dofs.size(), Eigen::Vector3d::Zero());
    for (int side = 0; side < 2; ++side) {
      // d |a|^2 / d p_j = a x (p_prev - p_next) for corner j.
      const double scale = dphi[side] * phi[1 - side];
      const std::uint32_t* v = set_.triangles().face_begin(h.face[side]);
      for (int c = 0; c < 3; ++c) {
        const Eigen::Vector3d u = (R.row(v[(c + 2) % 3]) - R.row(v[(c + 1) % 3])).transpose();
        (*gradient)[HingeSet::slot(h, v[c])] += scale * a[side].cross(u);
      }
    }
  }
  return phi[0] * phi[1];
}

double HingeBendingTerm::evaluate(const Points& R, Points* G) const {
  std::vector<Eigen::Vector3d> g, gf;
  double e = 0;
  const auto& hinges = set_.hinges();
  for (std::size_t k = 0; k < hinges.size(); ++k) {
    const HingeSet::Hinge& h = hinges[k];
    const double d = HingeSet::turn(h, set_.angle(h, R, G ? &g : nullptr));
    const double phi = fade(k, R, G ? &gf : nullptr);
    e += stiffness_[k] * phi * d * d;
    if (G)
      for (std::size_t j = 0; j < h.dofs.size(); ++j)
        G->row(h.dofs[j]) += stiffness_[k] * (2 * phi * d * g[j] + d * d * gf[j]).transpose();
  }
  return e;
}

double HingeBendingTerm::energy(const Points& R) const { return evaluate(R, nullptr); }

void HingeBendingTerm::add_force(const Points& R, Points& F) const {
  Points G = Points::Zero(R.rows(), 3);
  evaluate(R, &G);
  F -= G;
}

double HingeBendingTerm::add_step_energy_and_gradient(const Points& R, const Points&, Points& G) const { return evaluate(R, &G); }

void HingeBendingTerm::pattern_entries(std::vector<std::pair<int, int>>& entries) const {
  for (const HingeSet::Hinge& h : set_.hinges())
    for (std::uint32_t a : h.dofs)
      for (std::uint32_t b : h.dofs) entries.emplace_back(static_cast<int>(a), static_cast<int>(b));
}

void HingeBendingTerm::bind(const SparseMatrix& pattern) {
  pattern_ = pattern;
  slots_.clear();
  for (const HingeSet::Hinge& h : set_.hinges()) {
    std::vector<int> s;
    for (std::uint32_t a : h.dofs)
      for (std::uint32_t b : h.dofs) s.push_back(slot_of(pattern, static_cast<int>(a), static_cast<int>(b)));
    slots_.push_back(std::move(s));
  }
  // The rest hinges' scalar stiffness: 2 k w w^T with w the component of grad(theta) at rest
  // along the mean rest normal of the two triangles.
  constant_values_.assign(static_cast<std::size_t>(pattern.nonZeros()), 0.0);
  std::vector<Eigen::Vector3d> g;
  const auto& hinges = set_.hinges();
  for (std::size_t k = 0; k < hinges.size(); ++k) {
    const HingeSet::Hinge& h = hinges[k];
    set_.angle(h, rest_, &g);
    const Eigen::Vector3d normal =
        (set_.area_vector(h.face[0], rest_).normalized() + set_.area_vector(h.face[1], rest_).normalized()).normalized();
    const std::size_t m = h.dofs.size();
    for (std::size_t a = 0; a < m; ++a)
      for (std::size_t b = 0; b < m; ++b)
        constant_values_[static_cast<std::size_t>(slots_[k][a * m + b])] += 2 * stiffness_[k] * normal.dot(g[a]) * normal.dot(g[b]);
  }
  // The lagged load multiplies by it every step: kept as a matrix, not rebuilt per step.
  constant_matrix_ = pattern;
  std::copy(constant_values_.begin(), constant_values_.end(), constant_matrix_.valuePtr());
}

void HingeBendingTerm::add_lagged_stiffness(const Points&, double* values) const {
  for (std::size_t k = 0; k < constant_values_.size(); ++k) values[k] += constant_values_[k];
}

void HingeBendingTerm::add_lagged_load(const Points& R, Points& b) const {
  b += constant_matrix_ * R;
  add_force(R, b);
}

double HingeBendingTerm::hinge_gradient(std::size_t k, const Points& R, std::vector<Eigen::Vector3d>& out,
                                        std::vector<Eigen::Vector3d>& fade_gradient) const {
  const HingeSet::Hinge& h = set_.hinges()[k];
  std::vector<Eigen::Vector3d>& g = out;
  const double d = HingeSet::turn(h, set_.angle(h, R, &g));
  const double phi = fade(k, R, &fade_gradient);
  for (std::size_t j = 0; j < g.size(); ++j) g[j] = stiffness_[k] * (2 * phi * d * g[j] + d * d * fade_gradient[j]);
  return d;
}

// The hinge energy's Hessian over its dofs by central differences of its exact gradient, each
// coordinate moved by 1e-6 of the rest edge (truncation and rounding both near 1e-10 of the
// Hessian; divided by the step the coordinates actually took), then symmetrized. X is
// perturbed one coordinate at a time and restored exactly. A hinge turned to within 1e-3 of
// pi from rest, where turn() wraps and a difference could straddle the wrap, takes the
// Gauss-Newton part instead.
void HingeBendingTerm::exact_hessian(std::size_t k, Points& X, Eigen::MatrixXd& H) const {
  const HingeSet::Hinge& h = set_.hinges()[k];
  const auto m = static_cast<Eigen::Index>(h.dofs.size());
  std::vector<Eigen::Vector3d> plus, minus, fade_gradient;
  H.resize(3 * m, 3 * m);
  if (std::abs(HingeSet::turn(h, set_.angle(h, X, &plus))) > M_PI - 1e-3) {
    const double w = 2 * stiffness_[k] * fade(k, X, nullptr);
    for (Eigen::Index a = 0; a < m; ++a)
      for (Eigen::Index b = 0; b < m; ++b)
        H.block<3, 3>(3 * a, 3 * b) = w * plus[static_cast<std::size_t>(a)] * plus[static_cast<std::size_t>(b)].transpose();
    return;
  }
  const double delta = 1e-6 * (rest_.row(h.tip) - rest_.row(h.tail)).norm();
  for (Eigen::Index j = 0; j < m; ++j)
    for (int c = 0; c < 3; ++c) {
      double& x = X(h.dofs[static_cast<std::size_t>(j)], c);
      const double x0 = x, up = x0 + delta, down = x0 - delta;
      x = up;
      hinge_gradient(k, X, plus, fade_gradient);
      x = down;
      hinge_gradient(k, X, minus, fade_gradient);
      x = x0;
      for (Eigen::Index i = 0; i < m; ++i)
        H.block<3, 1>(3 * i, 3 * j + c) = (plus[static_cast<std::size_t>(i)] - minus[static_cast<std::size_t>(i)]) / (up - down);
    }
  H = 0.5 * (H + H.transpose()).eval();
}

namespace {
// Negative eigenvalues clamped to zero: the nearest positive semi-definite matrix (Frobenius).
void project_to_semidefinite(Eigen::MatrixXd& H) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H);
  H = es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).asDiagonal() * es.eigenvectors().transpose();
}
}  // namespace

Eigen::MatrixXd HingeBendingTerm::hinge_hessian(std::size_t k, const Points& R, bool projected) const {
  Points X = R;
  Eigen::MatrixXd H;
  exact_hessian(k, X, H);
  if (projected) project_to_semidefinite(H);
  return H;
}

void HingeBendingTerm::add_hessian(const Points& R, const Points&, BlockHessian& H) const {
  Points X = R;
  Eigen::MatrixXd Hk;
  const auto& hinges = set_.hinges();
  for (std::size_t k = 0; k < hinges.size(); ++k) {
    exact_hessian(k, X, Hk);
    project_to_semidefinite(Hk);
    const std::size_t m = hinges[k].dofs.size();
    for (std::size_t a = 0; a < m; ++a)
      for (std::size_t b = 0; b < m; ++b)
        H.add(slots_[k][a * m + b], Hk.block<3, 3>(3 * static_cast<Eigen::Index>(a), 3 * static_cast<Eigen::Index>(b)));
  }
}

}  // namespace malha
