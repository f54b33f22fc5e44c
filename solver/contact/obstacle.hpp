#pragma once
// Rigid obstacles given only as samples (MODEL.md section 4.3): a CGAL point set of surface
// samples with outward normals and a spatial search tree built once per obstacle, so any
// geometry works. CGAL stays inside obstacle.cpp.
#include <memory>
#include <optional>
#include <string>

#include "malha/solver/contact/obstacle_drawing.hpp"
#include "malha/solver/contact/rigid_motion.hpp"
#include "malha/solver/types.hpp"
#include "malha/topology/enum_names.hpp"
#include "malha/topology/halfedge_mesh.hpp"

namespace malha {

/// How an obstacle pushes the surface away.
enum class ContactForce {
  smooth,       ///< the default: the samples' tangent planes blended (moving least squares) into
                ///< a smooth distance and normal, the surface offset by epsilon
  samples,      ///< the paper's: a rigid sphere of radius epsilon around every sample
  terzopoulos,  ///< Terzopoulos's: exp(-h(r)/decay) along the deformable surface's own normal,
                ///< from the implicit function h of an analytic obstacle (sphere, plane)
};
template <>
struct EnumNames<ContactForce> {
  static constexpr std::pair<ContactForce, const char*> table[] = {{ContactForce::smooth, "smooth"},
                                                                   {ContactForce::samples, "samples"},
                                                                   {ContactForce::terzopoulos, "terzopoulos"}};
};

/// Force constants. Force on a node of mass m at distance d from the obstacle offset by
/// epsilon (`smooth`: d = the blended signed distance - epsilon; `samples`: d = |p - s| -
/// epsilon from the nearest sample s, negative inside its sphere):
///   f = m * strength * (exp(-d / decay) - exp(-cutoff_decays)) along (p - s) / |p - s|
/// for d < cutoff_decays * decay, zero beyond (the subtraction makes it continuous there).
/// A node at rest on top of an obstacle sits where f balances gravity:
///   d = decay * ln(strength / g), i.e. gap = epsilon + decay * ln(strength / g).
struct ContactParameters {
  double epsilon = 0.02;      ///< radius of the rigid sphere around each sample
  double strength = 980.0;    ///< acceleration at contact (100 g by default)
  double decay = 0.0;         ///< exponential length; 0 means epsilon / 10
  double cutoff_decays = 8;   ///< no force beyond this many decay lengths
  double friction = 0;        ///< Coulomb coefficient
  ContactForce force = ContactForce::smooth;

  double decay_length() const { return decay > 0 ? decay : epsilon / 10; }
  double cutoff() const { return cutoff_decays * decay_length(); }
};

/// Where a query point is against the obstacle, within the force's reach: from the nearest
/// sample s (`samples`), or from the blend of the samples near p (`smooth`).
struct SampleContact {
  bool found = false;
  double gap = 0;               ///< |p - s| - epsilon, or the blended distance - epsilon
  double signed_distance = 0;   ///< (p - s) . n_s, or the blend: negative behind (inside)
  Eigen::Vector3d direction{0, 0, 0};  ///< the force's: from the sample towards p, or the blended normal
  Eigen::Vector3d normal{0, 0, 0};     ///< n_s, or the blended normal
};

class Obstacle {
 public:
  /// Analytic shapes, sampled with spacing <= `spacing` (0: epsilon). Throws Error for
  /// non-positive sizes, epsilon <= 0, or a spacing too sparse for epsilon (> sqrt(2) epsilon:
  /// a node could slip between the sample spheres).
  static Obstacle sphere(const Eigen::Vector3d& center, double radius, const ContactParameters& p, double spacing = 0);
  static Obstacle box(const Eigen::Vector3d& center, const Eigen::Vector3d& size, const ContactParameters& p, double spacing = 0);
  /// A square plate of side `size` through `point` with unit `normal` (samples on one layer).
  static Obstacle plane(const Eigen::Vector3d& point, const Eigen::Vector3d& normal, double size,
                        const ContactParameters& p, double spacing = 0);
  /// Vertices plus samples on every face, dense enough for epsilon (or the vertices alone with
  /// `vertices_only`, which must then be dense enough). A closed mesh is oriented outward
  /// whatever its file says. Throws Error for an empty mesh or samples too sparse.
  static Obstacle mesh(const HalfedgeMesh& mesh, const Points& positions, const ContactParameters& p,
                       double spacing = 0, bool vertices_only = false);

  const ContactParameters& parameters() const { return params_; }
  /// Whether the obstacle encloses a solid (sphere, box, closed mesh): its inside is never a
  /// place for a node, from whichever side the node came. A plane plate has two sides.
  bool closed() const { return closed_; }
  /// Whether it was built from a mesh, whose faces are then its shape exactly (a sphere's
  /// drawing is only inscribed in it): with self-contact on, they join its pass.
  bool from_mesh() const { return from_mesh_; }
  /// Samples in the search tree (after thinning to one per (epsilon/4)^3 cell) and before.
  std::size_t num_samples() const;
  std::size_t num_input_samples() const;
  /// Rigid motion over time from the modelled pose (default: static), rotating about
  /// reference_point(): a sphere's or box's centre, a plane's point, a mesh's bounding-box centre.
  void set_motion(const std::vector<double>& times, const std::vector<Eigen::Vector3d>& offsets,
                  const std::vector<Eigen::Vector3d>& rotations);
  Eigen::Vector3d reference_point() const { return reference_; }
  /// Whether a path moves it (set_motion with two or more keyframes).
  bool moves() const { return motion_.moves(); }
  /// The shape itself as triangles in the modelled pose, for drawing: a sphere, box or plate
  /// as what it models, a mesh as its faces (oriented outward when closed).
  const ObstacleDrawing& drawing() const { return *drawing_; }
  /// The pose at t as a 3 x 4 matrix [Q | o]: world = Q * modelled + o.
  Eigen::Matrix<double, 3, 4> pose(double t) const;
  /// Velocity of the obstacle's surface point at `world`, over [t, t + dt].
  Eigen::Vector3d velocity(const Eigen::Vector3d& world, double t, double dt) const {
    return motion_.velocity(world, t, dt);
  }

  /// Where world point p is at time t, if within epsilon + cutoff of the obstacle (direction
  /// and normal in world coordinates). `smooth`: the samples within the fit's radius
  /// (max(2 epsilon, 1.1 reach + epsilon / 2)), weighted (1 - r^2/radius^2)^4, fitted by an algebraic sphere
  /// (blend()), which decides alone whether p is in reach: a plane's or a sphere's fit is the
  /// plane or the sphere however it is sampled. `samples`: the nearest sample within reach.
  /// Visits only tree nodes near p; a point outside the bounding box grown by the radius
  /// returns at once.
  SampleContact nearest(const Eigen::Vector3d& p, double t) const;
  /// Signed distance (the blend's where samples are near enough, else the highest tangent
  /// plane of the 8 nearest samples, no farther than the nearest; unbounded search), for
  /// reports and the start's check.
  double signed_distance(const Eigen::Vector3d& p, double t) const;
  /// Distance from p to the nearest sample (unbounded search).
  double sample_distance(const Eigen::Vector3d& p, double t) const;
  /// The implicit function h (signed distance to the analytic surface); nullopt for meshes and boxes.
  std::optional<double> implicit(const Eigen::Vector3d& p, double t) const;

 private:
  struct Impl;
  static Obstacle from_samples(Points samples, Points normals, const ContactParameters& p);
  /// The blended signed distance and unit normal at local point p; false with no sample within
  /// the blend's radius (or normals that cancel).
  bool blend(const Eigen::Vector3d& p, double& distance, Eigen::Vector3d& normal) const;
  /// The radius of the samples the blend takes: max(2 epsilon, 1.1 (epsilon + cutoff) + epsilon / 2).
  double blend_radius() const;
  std::shared_ptr<const Impl> impl_;
  std::shared_ptr<const ObstacleDrawing> drawing_;
  ContactParameters params_;
  RigidMotion motion_;
  Eigen::Vector3d reference_{0, 0, 0};
  // Analytic description for the implicit force.
  enum class Shape { sphere, plane, other } shape_ = Shape::other;
  Eigen::Vector3d center_{0, 0, 0}, normal_{0, 1, 0};
  double radius_ = 0;
  bool closed_ = true;
  bool from_mesh_ = false;
};

}  // namespace malha
