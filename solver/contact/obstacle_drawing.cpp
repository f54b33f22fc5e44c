#include "malha/solver/contact/obstacle_drawing.hpp"

#include <cmath>

namespace malha {

namespace {
constexpr double kPi = 3.14159265358979323846;

void add_quad(ObstacleDrawing& d, std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t e) {
  d.triangles.insert(d.triangles.end(), {a, b, c, a, c, e});
}
}  // namespace

ObstacleDrawing sphere_drawing(const Eigen::Vector3d& center, double radius, int rings) {
  const int cols = 2 * rings;
  ObstacleDrawing d;
  // Rows 1 .. rings - 1 of cols vertices each, then the two poles.
  d.vertices.resize((rings - 1) * cols + 2, 3);
  for (int i = 1; i < rings; ++i)
    for (int j = 0; j < cols; ++j) {
      const double theta = kPi * i / rings, phi = 2 * kPi * j / cols;
      d.vertices.row((i - 1) * cols + j) =
          (center + radius * Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi)))
              .transpose();
    }
  const auto top = static_cast<std::uint32_t>((rings - 1) * cols), bottom = top + 1;
  d.vertices.row(top) = (center + radius * Eigen::Vector3d::UnitY()).transpose();
  d.vertices.row(bottom) = (center - radius * Eigen::Vector3d::UnitY()).transpose();
  auto at = [cols](int i, int j) { return static_cast<std::uint32_t>((i - 1) * cols + (j % cols)); };
  for (int j = 0; j < cols; ++j) {
    d.triangles.insert(d.triangles.end(), {top, at(1, j), at(1, j + 1)});
    d.triangles.insert(d.triangles.end(), {bottom, at(rings - 1, j + 1), at(rings - 1, j)});
    for (int i = 1; i + 1 < rings; ++i) add_quad(d, at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
  }
  return d;
}

ObstacleDrawing box_drawing(const Eigen::Vector3d& center, const Eigen::Vector3d& size) {
  ObstacleDrawing d;
  d.smooth = false;
  d.vertices.resize(8, 3);
  for (int k = 0; k < 8; ++k)
    d.vertices.row(k) = (center + 0.5 * size.cwiseProduct(Eigen::Vector3d(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1))).transpose();
  // Corner k has x from bit 0, y from bit 1, z from bit 2; each face counter-clockwise outward.
  add_quad(d, 0, 4, 6, 2);  // -x
  add_quad(d, 1, 3, 7, 5);  // +x
  add_quad(d, 0, 1, 5, 4);  // -y
  add_quad(d, 2, 6, 7, 3);  // +y
  add_quad(d, 0, 2, 3, 1);  // -z
  add_quad(d, 4, 5, 7, 6);  // +z
  return d;
}

ObstacleDrawing rectangle_drawing(const Eigen::Vector3d& origin, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  ObstacleDrawing d;
  d.smooth = false;
  d.vertices.resize(4, 3);
  d.vertices.row(0) = origin.transpose();
  d.vertices.row(1) = (origin + a).transpose();
  d.vertices.row(2) = (origin + a + b).transpose();
  d.vertices.row(3) = (origin + b).transpose();
  add_quad(d, 0, 1, 2, 3);
  return d;
}

}  // namespace malha
