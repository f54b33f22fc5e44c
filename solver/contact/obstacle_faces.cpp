#include "malha/solver/contact/obstacle_faces.hpp"

namespace malha {

SurfaceElements contact_elements(const FaceList& faces, std::size_t num_dofs,
                                 const std::vector<std::pair<std::uint32_t, std::uint32_t>>& seam_pairs,
                                 const std::vector<Obstacle>& obstacles) {
  SurfaceElements e(faces, num_dofs, seam_pairs);
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    if (!obstacles[k].from_mesh()) continue;
    const ObstacleDrawing& d = obstacles[k].drawing();
    e.add_solid(d.triangles, static_cast<std::size_t>(d.vertices.rows()), "obstacles[" + std::to_string(k) + "]",
                obstacles[k].parameters().friction);
  }
  return e;
}

bool has_contact_faces(const std::vector<Obstacle>& obstacles) {
  for (const Obstacle& o : obstacles)
    if (o.from_mesh()) return true;
  return false;
}

Points with_contact_faces(const Points& R, const std::vector<Obstacle>& obstacles, double t, bool positions) {
  Eigen::Index rows = R.rows();
  for (const Obstacle& o : obstacles)
    if (o.from_mesh()) rows += o.drawing().vertices.rows();
  Points X(rows, 3);
  X.topRows(R.rows()) = R;
  Eigen::Index at = R.rows();
  for (const Obstacle& o : obstacles) {
    if (!o.from_mesh()) continue;
    const Points& v = o.drawing().vertices;
    if (positions) {
      // world = Q modelled + o, row by row.
      const Eigen::Matrix<double, 3, 4> pose = o.pose(t);
      X.middleRows(at, v.rows()) = (v * pose.leftCols<3>().transpose()).rowwise() + pose.col(3).transpose();
    } else {
      X.middleRows(at, v.rows()).setZero();
    }
    at += v.rows();
  }
  return X;
}

std::vector<SolidStep> contact_face_steps(const std::vector<Obstacle>& obstacles, double t0, double t1) {
  std::vector<SolidStep> steps;
  for (const Obstacle& o : obstacles) {
    if (!o.from_mesh()) continue;
    // x1 = Q1 Q0^T (x0 - o0) + o1, so x1 - x0 = (Q1 Q0^T - I) x0 + o1 - Q1 Q0^T o0.
    const Eigen::Matrix<double, 3, 4> p0 = o.pose(t0), p1 = o.pose(t1);
    const Eigen::Matrix3d Q = p1.leftCols<3>() * p0.leftCols<3>().transpose();
    SolidStep s;
    s.leftCols<3>() = Q - Eigen::Matrix3d::Identity();
    s.col(3) = p1.col(3) - Q * p0.col(3);
    steps.push_back(s);
  }
  return steps;
}

}  // namespace malha
