#include "malha/solver/terms/loads.hpp"

#include "malha/solver/discretization/geometry.hpp"

namespace malha {

double NodalForcesTerm::energy(const Points& R) const {
  double e = 0;
  for (const auto& [dof, f] : forces_) e -= f.dot(R.row(dof));
  return e;
}

void NodalForcesTerm::add_force(const Points&, Points& F) const {
  for (const auto& [dof, f] : forces_) F.row(dof) += f;
}

PressureTerm::PressureTerm(double pressure, FaceList faces) : pressure_(pressure), faces_(std::move(faces)), triangles_(true) {
  for (std::size_t f = 0; f < faces_.num_faces(); ++f) triangles_ = triangles_ && faces_.face_size(f) == 3;
}

double PressureTerm::energy(const Points& R) const { return -pressure_ * enclosed_volume(faces_, R); }

void PressureTerm::add_force(const Points& R, Points& F) const { F += pressure_ * vertex_area_vectors(faces_, R); }

Points ExternalLoads::force(const Points& R) const {
  Points F = Points::Zero(R.rows(), 3);
  for (const auto& t : terms_) t->add_force(R, F);
  return F;
}

double ExternalLoads::energy(const Points& R) const {
  double e = 0;
  for (const auto& t : terms_) e += t->energy(R);
  return e;
}

}  // namespace malha
