#pragma once
// Mesh obstacles' faces in the self-contact pass: with self-contact on, every obstacle built
// from a mesh joins the surface's elements as a rigid solid (surface_pairs.hpp), so that no
// point, edge or face of the surface comes closer than h / 2 to its faces, edges and vertices,
// whatever the surface's spacing: an obstacle thinner than that can no longer poke between
// the nodes. Its samples still push as before (obstacle.hpp); the faces only add the
// guarantee. Analytic shapes keep their samples alone (a sphere's triangles are only
// inscribed in it).
#include <vector>

#include "malha/solver/contact/obstacle.hpp"
#include "malha/solver/contact/self_contact.hpp"

namespace malha {

/// The surface's elements (`faces` over `num_dofs` DOFs, each seam pair as one node) with every
/// mesh obstacle's faces after them, its vertices numbered from num_dofs on, in the order of
/// `obstacles` (named "obstacles[k]"), contact with each under its own friction.
SurfaceElements contact_elements(const FaceList& faces, std::size_t num_dofs,
                                 const std::vector<std::pair<std::uint32_t, std::uint32_t>>& seam_pairs,
                                 const std::vector<Obstacle>& obstacles);

/// Whether any obstacle joins the pass.
bool has_contact_faces(const std::vector<Obstacle>& obstacles);

/// `R` (one row per DOF) with every mesh obstacle's vertices at time t after it, in
/// contact_elements' numbering; with `positions` false their rows are zero (a velocity field).
Points with_contact_faces(const Points& R, const std::vector<Obstacle>& obstacles, double t, bool positions = true);

/// Each mesh obstacle's displacement from t0 to t1, in contact_elements' order.
std::vector<SolidStep> contact_face_steps(const std::vector<Obstacle>& obstacles, double t0, double t1);

}  // namespace malha
