#include "malha/solver/contact/obstacle.hpp"

#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Point_set_3.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Simple_cartesian.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <vector>

#include "malha/topology/error.hpp"

namespace malha {

namespace {
using Kernel = CGAL::Simple_cartesian<double>;
using Point3 = Kernel::Point_3;
using Vector3 = Kernel::Vector_3;
using PointSet = CGAL::Point_set_3<Point3, Vector3>;
using Index = PointSet::Index;
using BaseTraits = CGAL::Search_traits_3<Kernel>;
using Traits = CGAL::Search_traits_adapter<Index, PointSet::Point_map, BaseTraits>;
using Neighbour = CGAL::Orthogonal_k_neighbor_search<Traits>;
using Tree = Neighbour::Tree;
using Distance = Neighbour::Distance;
using Ball = CGAL::Fuzzy_sphere<Traits>;

constexpr double kPi = 3.14159265358979323846;

// More samples than this would take gigabytes with their search tree (about 50 bytes a sample
// before CGAL's own): refused with the count instead of exhausting memory, or of sampling a huge
// plate with a handful of points after an overflow, which would let the surface fall through.
constexpr double kMaxSamples = 2e7;
void check_sample_count(double n, double spacing) {
  if (!(n <= kMaxSamples))
    throw Error("obstacle needs " + std::to_string(n) + " samples at spacing " + std::to_string(spacing) +
                ", more than the limit of 2e7: raise epsilon or spacing, or make the obstacle smaller");
}

void check_parameters(const ContactParameters& p, double& spacing) {
  if (!(p.epsilon > 0) || !std::isfinite(p.epsilon)) throw Error("obstacle epsilon must be > 0");
  if (!(p.strength > 0) || !std::isfinite(p.strength)) throw Error("obstacle strength must be > 0");
  if (p.decay < 0 || !std::isfinite(p.decay)) throw Error("obstacle decay must be >= 0");
  if (!(p.cutoff_decays > 0)) throw Error("obstacle cutoff must be > 0");
  if (!(p.friction >= 0)) throw Error("obstacle friction must be >= 0");
  if (spacing == 0) spacing = p.epsilon;
  if (!(spacing > 0)) throw Error("obstacle sample spacing must be > 0");
  // Square-grid samples leave surface points up to spacing / sqrt(2) from every sample.
  if (spacing > std::sqrt(2.0) * p.epsilon)
    throw Error("obstacle samples too sparse for epsilon: spacing " + std::to_string(spacing) + " > sqrt(2) * epsilon = " +
                std::to_string(std::sqrt(2.0) * p.epsilon) + " lets a node pass between the sample spheres");
}
}  // namespace

struct Obstacle::Impl {
  PointSet points;
  std::size_t input_samples = 0;
  std::unique_ptr<Tree> tree;
  Eigen::Vector3d lo, hi;  // bounding box of the samples
};

Obstacle Obstacle::from_samples(Points samples, Points normals, const ContactParameters& p) {
  if (samples.rows() == 0) throw Error("obstacle has no samples");
  // Thin to one sample per cell of side epsilon / 4: denser samples cannot move the union of
  // epsilon-spheres by more than (epsilon/4)^2 / (8 epsilon) = epsilon / 128, and without
  // thinning the nearest-sample search costs grow with the sample density instead of with the
  // contact region. Each kept sample is the cell's lowest in (x, y, z) order and carries the
  // cell's mean normal. Sorting first makes the kept set independent of the input order (a
  // flipped mesh collides exactly like the original).
  const double cell = 0.25 * p.epsilon;
  std::vector<std::size_t> order(static_cast<std::size_t>(samples.rows()));
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto coords = [&](std::size_t i) {
    const auto r = static_cast<Eigen::Index>(i);
    return std::array<double, 3>{samples(r, 0), samples(r, 1), samples(r, 2)};
  };
  auto cell_of = [&](std::size_t i) {
    const auto r = static_cast<Eigen::Index>(i);
    return std::array<std::int64_t, 3>{static_cast<std::int64_t>(std::floor(samples(r, 0) / cell)),
                                       static_cast<std::int64_t>(std::floor(samples(r, 1) / cell)),
                                       static_cast<std::int64_t>(std::floor(samples(r, 2) / cell))};
  };
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const auto ca = cell_of(a), cb = cell_of(b);
    return ca != cb ? ca < cb : coords(a) < coords(b);
  });
  auto impl = std::make_shared<Impl>();
  impl->points.add_normal_map();
  for (std::size_t k = 0; k < order.size();) {
    const std::array<std::int64_t, 3> c = cell_of(order[k]);
    const std::array<double, 3> x = coords(order[k]);
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    for (; k < order.size() && cell_of(order[k]) == c; ++k) n += normals.row(static_cast<Eigen::Index>(order[k])).transpose().normalized();
    if (n.norm() > 0) n.normalize();
    impl->points.insert(Point3(x[0], x[1], x[2]), Vector3(n.x(), n.y(), n.z()));
  }
  impl->input_samples = static_cast<std::size_t>(samples.rows());
  impl->tree = std::make_unique<Tree>(impl->points.begin(), impl->points.end(), Tree::Splitter(),
                                      Traits(impl->points.point_map()));
  impl->tree->build();
  impl->lo = samples.colwise().minCoeff().transpose();
  impl->hi = samples.colwise().maxCoeff().transpose();
  Obstacle o;
  o.reference_ = 0.5 * (impl->lo + impl->hi);
  o.impl_ = std::move(impl);
  o.params_ = p;
  return o;
}

std::size_t Obstacle::num_samples() const { return impl_->points.size(); }

Eigen::Matrix<double, 3, 4> Obstacle::pose(double t) const {
  Eigen::Matrix<double, 3, 4> m;
  const Eigen::Vector3d o = motion_.to_world(Eigen::Vector3d::Zero(), t);
  for (int k = 0; k < 3; ++k) m.col(k) = motion_.to_world(Eigen::Vector3d::Unit(k), t) - o;
  m.col(3) = o;
  return m;
}
std::size_t Obstacle::num_input_samples() const { return impl_->input_samples; }

void Obstacle::set_motion(const std::vector<double>& times, const std::vector<Eigen::Vector3d>& offsets,
                          const std::vector<Eigen::Vector3d>& rotations) {
  motion_ = RigidMotion(times, offsets, rotations, reference_);
}

// Half an epsilon beyond the reach: a node at the force's cutoff still sees a dozen samples, so
// the fit's ramp (blend()) never acts where the force does. Without it, the drape on Figure 5's
// sphere moved 80 um when its lattice turned; with it, by rounding.
double Obstacle::blend_radius() const {
  return std::max(2 * params_.epsilon, 1.1 * (params_.epsilon + params_.cutoff()) + 0.5 * params_.epsilon);
}

bool Obstacle::blend(const Eigen::Vector3d& p, double& distance, Eigen::Vector3d& normal) const {
  const double radius = blend_radius();
  std::vector<Index> near;
  impl_->tree->search(std::back_inserter(near), Ball(Point3(p.x(), p.y(), p.z()), radius, 0.0, Traits(impl_->points.point_map())));
  if (near.empty()) return false;
  // Sorted: the sums do not depend on the order the tree reports them in.
  std::sort(near.begin(), near.end());
  // Weighted moments of the samples' positions q (relative to p) and normals n.
  double weight = 0, qq = 0, qn = 0, heaviest = 0;
  Eigen::Vector3d q_mean = Eigen::Vector3d::Zero(), n_mean = Eigen::Vector3d::Zero();
  for (const Index& i : near) {
    const Point3& s = impl_->points.point(i);
    const Vector3& ns = impl_->points.normal(i);
    const Eigen::Vector3d q(s.x() - p.x(), s.y() - p.y(), s.z() - p.z()), m(ns.x(), ns.y(), ns.z());
    const double u = 1 - q.squaredNorm() / (radius * radius);
    if (u <= 0) continue;
    const double w = u * u * u * u;
    weight += w;
    heaviest = std::max(heaviest, w);
    q_mean += w * q;
    n_mean += w * m;
    qq += w * q.squaredNorm();
    qn += w * q.dot(m);
  }
  if (!(weight > 0)) return false;
  q_mean /= weight, n_mean /= weight, qq /= weight, qn /= weight;
  // The algebraic sphere s(x) = u0 + ul . x + uq |x|^2 whose gradient best fits the samples'
  // normals and whose zero set best passes through them, in the weighted least-squares sense
  // (Guennebaud and Gross, "Algebraic point set surfaces", 2007): exact on a sampled sphere
  // and on a sampled plane (uq = 0), where blending tangent planes left a curvature bias of
  // order rho^2 / (2 R) that moved with the samples' lattice.
  // Where one sample carries nearly all the weight (a second one entering the radius) the
  // sphere is ramped down to that sample's tangent plane, so the fit does not jump as samples
  // enter: full curvature once the heaviest sample holds less than 31/32 of the weight.
  const double spread = qq - q_mean.squaredNorm();
  const double others = std::min(1.0, 32 * (1 - heaviest / weight)), ramp = others * others * (3 - 2 * others);
  const double uq = spread > 1e-12 * radius * radius ? ramp * 0.5 * (qn - n_mean.dot(q_mean)) / spread : 0.0;
  const Eigen::Vector3d ul = n_mean - 2 * uq * q_mean;
  const double u0 = -ul.dot(q_mean) - uq * qq;
  const double g = ul.norm();
  if (!(g > 1e-12)) return false;  // normals that cancel
  // The signed distance from p (x = 0) to the sphere, in a form that stays exact as uq -> 0
  // (a plane: u0 / |ul|); where p sees no real point of the sphere (g^2 < 4 u0 uq), the limit
  // of the same expression, so the distance stays continuous.
  const double disc = g * g - 4 * u0 * uq;
  distance = 2 * u0 / (g + std::sqrt(std::max(disc, 0.0)));
  normal = ul / g;
  return true;
}

SampleContact Obstacle::nearest(const Eigen::Vector3d& world, double t) const {
  SampleContact c;
  const Eigen::Vector3d p = motion_.to_local(world, t);
  // The smooth force is decided by the blend's distance alone, so its early outs look as far
  // as the blend does: a nearest sample just beyond the reach (where the lattice puts it) must
  // not switch off a force the blended surface still exerts.
  const double reach = params_.force == ContactForce::smooth ? blend_radius() : params_.epsilon + params_.cutoff();
  // Broad phase: nothing to find farther than the reach from the samples' bounding box.
  const Eigen::Vector3d outside = (impl_->lo - p).cwiseMax(p - impl_->hi).cwiseMax(0.0);
  if (outside.squaredNorm() > reach * reach) return c;
  if (params_.force == ContactForce::smooth) {  // one ball query: the fit's own
    double d = 0;
    Eigen::Vector3d n;
    if (!blend(p, d, n) || d - params_.epsilon > params_.cutoff()) return c;
    c.found = true;
    c.gap = d - params_.epsilon;
    c.signed_distance = d;
    c.direction = c.normal = motion_.direction_to_world(n, t);
    return c;
  }
  // Any sample within reach at all? The ball query prunes the tree to the cells it meets, so a
  // node off the surface costs a short descent however many samples there are.
  const Point3 q(p.x(), p.y(), p.z());
  if (!impl_->tree->search_any_point(Ball(q, reach, 0.0, Traits(impl_->points.point_map())))) return c;
  const Distance dist(impl_->points.point_map());
  Neighbour search(*impl_->tree, q, 1, 0, true, dist);
  const auto it = search.begin();
  if (it == search.end()) return c;
  const double r = std::sqrt(it->second);
  if (r > reach) return c;
  const Point3& s = impl_->points.point(it->first);
  const Vector3& n = impl_->points.normal(it->first);
  c.found = true;
  c.gap = r - params_.epsilon;
  c.normal = {n.x(), n.y(), n.z()};
  const Eigen::Vector3d d(p.x() - s.x(), p.y() - s.y(), p.z() - s.z());
  c.direction = r > 1e-12 * params_.epsilon ? Eigen::Vector3d(d / r) : c.normal;
  c.signed_distance = d.dot(c.normal);
  c.direction = motion_.direction_to_world(c.direction, t);
  c.normal = motion_.direction_to_world(c.normal, t);
  return c;
}

double Obstacle::signed_distance(const Eigen::Vector3d& world, double t) const {
  const Eigen::Vector3d p = motion_.to_local(world, t);
  double blended = 0;
  Eigen::Vector3d unused;
  if (params_.force == ContactForce::smooth && blend(p, blended, unused)) return blended;
  // The highest of the nearest samples' tangent planes, no farther than the nearest sample:
  // beside a convex edge (a box's, a blade's) the single nearest sample may lie on the face
  // the point is not in front of, whose plane puts a point centimetres away within a
  // millimetre of the surface, or behind it; the plane of the face it is in front of does
  // not. Inside a convex part every plane is negative and the highest is the nearest face's
  // (near an inward corner a neighbouring face's plane may say a little more, within the
  // 8 samples' reach).
  const Distance dist(impl_->points.point_map());
  constexpr unsigned kPlanes = 8;
  Neighbour search(*impl_->tree, Point3(p.x(), p.y(), p.z()), kPlanes, 0, true, dist);
  double highest = -HUGE_VAL, nearest = HUGE_VAL;
  for (const auto& [index, squared] : search) {
    const Point3& s = impl_->points.point(index);
    const Vector3& n = impl_->points.normal(index);
    highest = std::max(highest, (p.x() - s.x()) * n.x() + (p.y() - s.y()) * n.y() + (p.z() - s.z()) * n.z());
    nearest = std::min(nearest, std::sqrt(squared));
  }
  return std::min(highest, nearest);
}

double Obstacle::sample_distance(const Eigen::Vector3d& world, double t) const {
  const Eigen::Vector3d p = motion_.to_local(world, t);
  const Distance dist(impl_->points.point_map());
  Neighbour search(*impl_->tree, Point3(p.x(), p.y(), p.z()), 1, 0, true, dist);
  return std::sqrt(search.begin()->second);
}

std::optional<double> Obstacle::implicit(const Eigen::Vector3d& world, double t) const {
  const Eigen::Vector3d p = motion_.to_local(world, t);
  switch (shape_) {
    case Shape::sphere: return (p - center_).norm() - radius_;
    case Shape::plane: return (p - center_).dot(normal_);
    case Shape::other: return std::nullopt;
  }
  return std::nullopt;
}

Obstacle Obstacle::sphere(const Eigen::Vector3d& center, double radius, const ContactParameters& p, double spacing) {
  check_parameters(p, spacing);
  if (!(radius > 0)) throw Error("obstacle sphere radius must be > 0");
  // A Fibonacci lattice: nearly uniform, one sample per spacing^2 of area.
  const double count = std::ceil(4 * kPi * radius * radius / (spacing * spacing)) + 2;
  check_sample_count(count, spacing);
  const auto n = static_cast<Eigen::Index>(count);
  Points s(n, 3), nn(n, 3);
  const double golden = kPi * (3 - std::sqrt(5.0));
  for (Eigen::Index i = 0; i < n; ++i) {
    const double y = 1 - 2 * (static_cast<double>(i) + 0.5) / static_cast<double>(n);
    const double r = std::sqrt(std::max(0.0, 1 - y * y)), phi = golden * static_cast<double>(i);
    nn.row(i) << r * std::cos(phi), y, r * std::sin(phi);
    s.row(i) = center.transpose() + radius * nn.row(i);
  }
  Obstacle o = from_samples(std::move(s), std::move(nn), p);
  o.shape_ = Shape::sphere;
  o.reference_ = center;
  o.center_ = center;
  o.radius_ = radius;
  o.drawing_ = std::make_shared<const ObstacleDrawing>(sphere_drawing(center, radius));
  return o;
}

namespace {
// Samples on the rectangle origin + u*a + v*b, u, v in [0, 1], at most `spacing` apart.
void sample_rectangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                      const Eigen::Vector3d& normal, double spacing, std::vector<Eigen::Vector3d>& pts,
                      std::vector<Eigen::Vector3d>& nrm) {
  const double ca = std::max(1.0, std::ceil(a.norm() / spacing)), cb = std::max(1.0, std::ceil(b.norm() / spacing));
  check_sample_count((ca + 1) * (cb + 1) + static_cast<double>(pts.size()), spacing);
  const int na = static_cast<int>(ca), nb = static_cast<int>(cb);
  for (int i = 0; i <= na; ++i)
    for (int j = 0; j <= nb; ++j) {
      pts.push_back(origin + a * (static_cast<double>(i) / na) + b * (static_cast<double>(j) / nb));
      nrm.push_back(normal);
    }
}

Points to_points(const std::vector<Eigen::Vector3d>& v) {
  Points p(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) p.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
  return p;
}
}  // namespace

Obstacle Obstacle::box(const Eigen::Vector3d& center, const Eigen::Vector3d& size, const ContactParameters& p, double spacing) {
  check_parameters(p, spacing);
  if (!(size.minCoeff() > 0)) throw Error("obstacle box sizes must be > 0");
  std::vector<Eigen::Vector3d> pts, nrm;
  const Eigen::Vector3d h = size / 2;
  for (int axis = 0; axis < 3; ++axis)
    for (int side : {-1, 1}) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[axis] = side;
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      Eigen::Vector3d origin = center - h;
      origin[axis] = center[axis] + side * h[axis];
      Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
      a[u] = size[u];
      b[v] = size[v];
      sample_rectangle(origin, a, b, n, spacing, pts, nrm);
    }
  Obstacle o = from_samples(to_points(pts), to_points(nrm), p);
  o.reference_ = center;
  o.drawing_ = std::make_shared<const ObstacleDrawing>(box_drawing(center, size));
  return o;
}

Obstacle Obstacle::plane(const Eigen::Vector3d& point, const Eigen::Vector3d& normal, double size,
                         const ContactParameters& p, double spacing) {
  check_parameters(p, spacing);
  if (!(size > 0)) throw Error("obstacle plane size must be > 0");
  if (!(normal.norm() > 0)) throw Error("obstacle plane normal must not be zero");
  const Eigen::Vector3d n = normal.normalized();
  const Eigen::Vector3d helper = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d a = n.cross(helper).normalized() * size, b = n.cross(a).normalized() * size;
  std::vector<Eigen::Vector3d> pts, nrm;
  sample_rectangle(point - a / 2 - b / 2, a, b, n, spacing, pts, nrm);
  Obstacle o = from_samples(to_points(pts), to_points(nrm), p);
  o.shape_ = Shape::plane;
  o.closed_ = false;
  o.reference_ = point;
  o.center_ = point;
  o.normal_ = n;
  // Facing the normal: with b = n x a, a x b = a x (n x a) = |a|^2 n.
  o.drawing_ = std::make_shared<const ObstacleDrawing>(rectangle_drawing(point - a / 2 - b / 2, a, b));
  return o;
}

Obstacle Obstacle::mesh(const HalfedgeMesh& mesh, const Points& positions, const ContactParameters& p, double spacing,
                        bool vertices_only) {
  check_parameters(p, spacing);
  if (mesh.num_faces() == 0) throw Error("obstacle mesh is empty");
  // Triangles fanned from each face's lowest-numbered vertex and sorted: the same set, bit for
  // bit, whichever vertex a face starts at and whichever way it runs, so a mesh and its flipped
  // copy get identical samples (a non-planar quad split along another diagonal would not).
  struct Triangle {
    std::array<std::uint32_t, 3> v;  // in the face's order
    std::array<std::uint32_t, 3> key;
  };
  std::vector<Triangle> triangles;
  double volume6 = 0;
  for (Face f : mesh.faces()) {
    std::vector<Vertex> vs = mesh.vertices(f);
    std::rotate(vs.begin(), std::min_element(vs.begin(), vs.end()), vs.end());
    const std::size_t first = triangles.size();
    for (std::size_t k = 1; k + 1 < vs.size(); ++k) {
      Triangle t{{vs[0].idx(), vs[k].idx(), vs[k + 1].idx()}, {}};
      t.key = t.v;
      std::sort(t.key.begin(), t.key.end());
      triangles.push_back(t);
    }
    std::sort(triangles.begin() + static_cast<long>(first), triangles.end(),
              [](const Triangle& x, const Triangle& y) { return x.key < y.key; });
  }
  auto cross = [&](const Triangle& t) {
    const Eigen::Vector3d a = positions.row(t.v[0]).transpose();
    return Eigen::Vector3d((positions.row(t.v[1]).transpose() - a).cross(positions.row(t.v[2]).transpose() - a));
  };
  for (const Triangle& t : triangles) volume6 += positions.row(t.v[0]).dot(cross(t));
  // Outward orientation for closed meshes, whatever the file says.
  const bool closed = mesh.boundary_loops().empty();
  const double sign = closed && volume6 < 0 ? -1.0 : 1.0;
  Points vn = Points::Zero(positions.rows(), 3);
  for (const Triangle& t : triangles) {
    const Eigen::RowVector3d c = sign * cross(t).transpose();
    for (std::uint32_t v : t.key) vn.row(v) += c;
  }
  auto drawing = std::make_shared<ObstacleDrawing>();
  drawing->vertices = positions;
  for (const Triangle& t : triangles)
    drawing->triangles.insert(drawing->triangles.end(), {t.v[0], sign > 0 ? t.v[1] : t.v[2], sign > 0 ? t.v[2] : t.v[1]});
  std::vector<Eigen::Vector3d> pts, nrm;
  for (Vertex v : mesh.vertices()) {
    if (mesh.is_isolated(v) || vn.row(v.idx()).norm() == 0) continue;
    pts.push_back(positions.row(v.idx()).transpose());
    nrm.push_back(vn.row(v.idx()).normalized().transpose());
  }
  double longest = 0;
  for (Edge e : mesh.edges()) {
    const Halfedge h = mesh.halfedge(e);
    longest = std::max(longest, (positions.row(mesh.tip(h).idx()) - positions.row(mesh.tail(h).idx())).norm());
  }
  if (vertices_only) {
    if (longest > std::sqrt(2.0) * p.epsilon)
      throw Error("obstacle samples too sparse for epsilon: the longest edge " + std::to_string(longest) +
                  " > sqrt(2) * epsilon; sample the faces (\"sampling\": \"faces\") or raise epsilon");
    Obstacle o = from_samples(to_points(pts), to_points(nrm), p);
    o.closed_ = closed;
    o.from_mesh_ = true;
    o.drawing_ = std::move(drawing);
    return o;
  }
  // Every triangle gets a barycentric lattice with k steps per edge, built from its vertices
  // in index order.
  for (const Triangle& t : triangles) {
    Eigen::Vector3d n = sign * cross(t);
    if (n.norm() == 0) continue;
    n.normalize();
    const Eigen::Vector3d a = positions.row(t.key[0]).transpose();
    const Eigen::Vector3d b = positions.row(t.key[1]).transpose(), c = positions.row(t.key[2]).transpose();
    const double edge = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    const double k = std::ceil(edge / spacing);
    check_sample_count(0.5 * (k + 1) * (k + 2) + static_cast<double>(pts.size()), spacing);
    const int steps = static_cast<int>(k);
    if (steps <= 1) continue;
    for (int i = 0; i <= steps; ++i)
      for (int j = 0; i + j <= steps; ++j) {
        if ((i == 0 && j == 0) || i == steps || j == steps) continue;  // the corners are vertices
        const double u = static_cast<double>(i) / steps, v = static_cast<double>(j) / steps;
        pts.push_back(a + u * (b - a) + v * (c - a));
        nrm.push_back(n);
      }
  }
  Obstacle o = from_samples(to_points(pts), to_points(nrm), p);
  o.closed_ = closed;
  o.from_mesh_ = true;
  o.drawing_ = std::move(drawing);
  return o;
}

}  // namespace malha
