#include "malha/solver/contact/proximity.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace malha {

namespace {

// Closest point of segment (a, b) to p as the parameter along it.
double segment_parameter(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double l2 = ab.squaredNorm();
  return l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
}

PairGeometry from_barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, double u, double v, double w) {
  PairGeometry g;
  g.weights = {1.0, -u, -v, -w};
  g.distance = (p - (u * a + v * b + w * c)).norm();
  return g;
}

// A triangle too thin for its normal: the nearest of its three edges.
PairGeometry point_degenerate_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const double s = segment_parameter(p, a, b), t = segment_parameter(p, b, c), r = segment_parameter(p, c, a);
  PairGeometry best = from_barycentric(p, a, b, c, 1 - s, s, 0);
  for (const PairGeometry& g : {from_barycentric(p, a, b, c, 0, 1 - t, t), from_barycentric(p, a, b, c, r, 0, 1 - r)})
    if (g.distance < best.distance) best = g;
  return best;
}

}  // namespace

PairGeometry point_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  // Relative to the triangle's size: below this the plane's normal is noise.
  if (ab.cross(ac).squaredNorm() <= 1e-24 * ab.squaredNorm() * ac.squaredNorm()) return point_degenerate_triangle(p, a, b, c);
  // Voronoi regions of the corners, then of the edges, then the face (Ericson 2005, 5.1.5).
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return from_barycentric(p, a, b, c, 1, 0, 0);
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return from_barycentric(p, a, b, c, 0, 1, 0);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return from_barycentric(p, a, b, c, 1 - v, v, 0);
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return from_barycentric(p, a, b, c, 0, 0, 1);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return from_barycentric(p, a, b, c, 1 - w, 0, w);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return from_barycentric(p, a, b, c, 0, 1 - w, w);
  }
  const double denom = 1 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return from_barycentric(p, a, b, c, 1 - v - w, v, w);
}

PairGeometry edge_edge(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  const Vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a <= 0 && e <= 0) {
    s = t = 0;
  } else if (a <= 0) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 0) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      // Parallel segments (denom 0 up to rounding): any s works; 0, then t and s clamped.
      s = denom > 1e-14 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  PairGeometry g;
  g.weights = {1 - s, s, -(1 - t), -t};
  g.distance = ((p0 + s * d1) - (q0 + t * d2)).norm();
  return g;
}

PairGeometry closest(PairKind kind, const std::array<Vec3, 4>& x) {
  return kind == PairKind::point_triangle ? point_triangle(x[0], x[1], x[2], x[3]) : edge_edge(x[0], x[1], x[2], x[3]);
}

std::optional<double> approach_time(PairKind kind, const std::array<Vec3, 4>& x, const std::array<Vec3, 4>& dx, double delta,
                                    double stop, int max_iterations, double start_distance) {
  // Only the relative motion matters: remove the mean, then bound how fast the distance can
  // shrink by the two elements' largest displacements (each element is the convex hull of its
  // nodes, so no point of it moves farther than its farthest node).
  const Vec3 mean = (dx[0] + dx[1] + dx[2] + dx[3]) / 4;
  double first = 0, second = 0;
  const int split = kind == PairKind::point_triangle ? 1 : 2;
  for (int i = 0; i < 4; ++i) {
    const double l = (dx[i] - mean).norm();
    (i < split ? first : second) = std::max(i < split ? first : second, l);
  }
  const double rate = first + second;  // bound on |d distance / dt|
  const double d0 = start_distance >= 0 ? start_distance : closest(kind, x).distance;
  if (!(d0 > delta)) return 0.0;
  if (d0 - rate > delta + stop * (d0 - delta)) return std::nullopt;  // cannot come that close
  const double floor = delta + stop * (d0 - delta);
  std::array<Vec3, 4> y;
  double t = 0, d = d0;
  for (int k = 0; k < max_iterations; ++k) {
    // The distance stays above delta for every time until t + (d - delta) / rate; 0.9 of
    // that keeps the next distance measurably above it.
    t += 0.9 * (d - delta) / rate;
    if (t >= 1) {
      // The last bound covers [t_previous, 1]: the pair never came within delta. Within the
      // floor it may have: look at the end itself.
      for (int i = 0; i < 4; ++i) y[i] = x[i] + dx[i];
      if (closest(kind, y).distance <= floor) return 1.0;
      return std::nullopt;
    }
    for (int i = 0; i < 4; ++i) y[i] = x[i] + t * dx[i];
    d = closest(kind, y).distance;
    if (d <= floor) return t;
  }
  return t;
}

}  // namespace malha
