#pragma once
// External loads as terms: gravity, forces on chosen DOFs, and a uniform pressure on a closed
// surface. The integrators take their sum as the right-hand side F of a step, evaluated at
// the step's start (the paper's F_t, eq. 24); none contributes stiffness.
#include <memory>
#include <utility>
#include <vector>

#include "malha/solver/terms/term.hpp"
#include "malha/topology/polygon_soup.hpp"

namespace malha {

/// Gravity: force m_i g on every DOF, energy -sum_i m_i g . r_i.
class GravityTerm final : public Term {
 public:
  GravityTerm(Eigen::VectorXd mass, const Eigen::RowVector3d& g) : mass_(std::move(mass)), g_(g) {}
  std::string name() const override { return "gravity"; }
  double energy(const Points& R) const override { return -(mass_.transpose() * R).dot(g_); }
  bool is_potential() const override { return true; }
  void add_force(const Points&, Points& F) const override { F += mass_ * g_; }

 private:
  Eigen::VectorXd mass_;
  Eigen::RowVector3d g_;
};

/// Constant forces on chosen DOFs: energy -sum f . r_i.
class NodalForcesTerm final : public Term {
 public:
  explicit NodalForcesTerm(std::vector<std::pair<std::uint32_t, Eigen::RowVector3d>> forces) : forces_(std::move(forces)) {}
  std::string name() const override { return "nodal forces"; }
  double energy(const Points& R) const override;
  bool is_potential() const override { return true; }
  void add_force(const Points&, Points& F) const override;

 private:
  std::vector<std::pair<std::uint32_t, Eigen::RowVector3d>> forces_;
};

/// A uniform pressure p along the outward normal of a closed surface: each vertex gets p times
/// its share of the faces' vector areas. On a closed triangle mesh that is exactly the
/// gradient of -p V (V the enclosed volume); with non-planar polygons it is not, and
/// is_potential() says so.
class PressureTerm final : public Term {
 public:
  PressureTerm(double pressure, FaceList faces);
  std::string name() const override { return "pressure"; }
  double energy(const Points& R) const override;
  bool is_potential() const override { return triangles_; }
  void add_force(const Points& R, Points& F) const override;

 private:
  double pressure_;
  FaceList faces_;
  bool triangles_;
};

/// The loads of a problem; a scene with no pressure and no nodal force has only gravity.
class ExternalLoads {
 public:
  void add(std::unique_ptr<Term> t) { terms_.push_back(std::move(t)); }
  const std::vector<std::unique_ptr<Term>>& terms() const { return terms_; }
  /// F at positions R (pressure follows the current normals and areas).
  Points force(const Points& R) const;
  double energy(const Points& R) const;

 private:
  std::vector<std::unique_ptr<Term>> terms_;
};

}  // namespace malha
