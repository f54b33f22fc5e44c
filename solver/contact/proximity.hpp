#pragma once
// Exact narrow-phase primitives of self-contact: the closest points of a point and a
// triangle and of two segments, and the earliest time two such elements moving along straight
// lines come within a given distance (additive conservative advancement, Li, Kaufman and Jiang
// 2021: it never steps past the moment the distance reaches the bound).
//
// A pair is four nodes with four weights that sum to zero, so that the pair's separation
// vector is sum_i w_i x_i: a point p against a triangle (a, b, c) with the closest point's
// barycentric weights (u, v, w) has weights (1, -u, -v, -w); segments (p0, p1) and (q0, q1)
// with closest parameters s and t have (1 - s, s, -(1 - t), -t).
#include <array>
#include <cstdint>
#include <optional>

#include <Eigen/Core>

namespace malha {

using Vec3 = Eigen::Vector3d;

enum class PairKind : std::uint8_t {
  point_triangle,  ///< nodes: the point, then the triangle's corners
  edge_edge,       ///< nodes: the first segment's ends, then the second's
};

/// The closest points of one pair at one configuration.
struct PairGeometry {
  std::array<double, 4> weights{};  ///< sum to zero; sum_i w_i x_i is the separation vector
  double distance = 0;
};

/// Closest points of `p` and the triangle (a, b, c) (Ericson's region tests; a degenerate
/// triangle is handled as its edges).
PairGeometry point_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);
/// Closest points of the segments (p0, p1) and (q0, q1), parallel and degenerate ones included.
PairGeometry edge_edge(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1);
/// Either of the two, by kind.
PairGeometry closest(PairKind kind, const std::array<Vec3, 4>& x);

/// Where the pair at `x` moving by `dx` (over a unit of time, x + t dx) first comes within
/// `delta + stop * (d0 - delta)` of itself, d0 being its distance at t = 0 (> delta), as a
/// fraction t in [0, 1]; nullopt when it does not. Conservative: the distance never falls
/// below delta on [0, t], and a pair reported as not approaching stays above delta on [0, 1]
/// (between the times it looked at, possibly below that floor). A pair already within delta at t = 0 returns 0. A pair
/// that needs more than `max_iterations` advances is reported as approaching where it stopped.
/// `start_distance`, when given (>= 0), is the pair's distance at x, known to the caller.
std::optional<double> approach_time(PairKind kind, const std::array<Vec3, 4>& x, const std::array<Vec3, 4>& dx, double delta,
                                    double stop = 0.1, int max_iterations = 1000, double start_distance = -1);

}  // namespace malha
