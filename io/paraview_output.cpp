#include "malha/io/paraview_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <regex>
#include <set>

#include "malha/io/mesh_io.hpp"
#include "malha/solver/contact/obstacle_faces.hpp"

namespace malha::io {

namespace {

// |vector area| of every polygon (a non-planar polygon's projected area, the same for a fan).
std::vector<double> face_areas(const PolygonSoup& s) {
  std::vector<double> area(s.num_faces());
  for (std::size_t f = 0; f < s.num_faces(); ++f) {
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    const Eigen::Vector3d o = s.positions.row(s.face_vertices[s.face_start[f]]).transpose();
    for (std::uint32_t k = s.face_start[f] + 1; k + 1 < s.face_start[f + 1]; ++k)
      a += (s.positions.row(s.face_vertices[k]).transpose() - o).cross(s.positions.row(s.face_vertices[k + 1]).transpose() - o);
    area[f] = 0.5 * a.norm();
  }
  return area;
}

}  // namespace

FrameFields::FrameFields(const Problem& p) : problem_(p) {
  const PolygonSoup rest = p.output_frame(p.rest);
  rest_area_ = face_areas(rest);
  const std::size_t n = p.output_dof.size();
  if (p.self_contact) {
    SurfaceElements elements = contact_elements(p.faces, p.num_dofs(), p.seam_pairs, p.obstacles);
    const auto nodes = static_cast<Eigen::Index>(elements.num_nodes());
    self_contact_.emplace(std::move(elements), *p.self_contact, Eigen::VectorXd::Ones(nodes));
  }
  fixed_.assign(n, 0);
  std::vector<char> held(p.num_dofs(), 0);
  for (const FixedPoint& f : p.fixed.points()) held[f.dof] = 1;
  // A vertex is on a seam when another output vertex stands for its DOF (an imported mesh's
  // welded vertices), its DOF coincides with another at rest (an open seam) or closes a
  // welded grid.
  std::vector<int> uses(p.num_dofs(), 0);
  for (std::uint32_t d : p.output_dof) ++uses[d];
  std::vector<char> seam_dof(p.num_dofs(), 0);
  for (const auto& [a, b] : p.seam_pairs) seam_dof[a] = seam_dof[b] = 1;
  // A welded grid closes its periodic directions by nodes that are another node's vertex
  // (a cylinder's column N is column 0): those vertices are the seam.
  if (p.grid)
    for (std::size_t node = 0; node < p.grid->num_nodes(); ++node)
      if (!p.grid->node_is_quadrature[node]) seam_dof[p.grid->node_vertex[node]] = 1;
  std::vector<char> on_seam(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t d = p.output_dof[i];
    fixed_[i] = held[d];
    on_seam[i] = uses[d] > 1 || seam_dof[d];
  }
  std::set<std::pair<std::uint32_t, std::uint32_t>> lines;
  for (std::size_t f = 0; f < rest.num_faces(); ++f) {
    const std::uint32_t b = rest.face_start[f], e = rest.face_start[f + 1];
    for (std::uint32_t k = b; k < e; ++k) {
      const std::uint32_t u = rest.face_vertices[k], v = rest.face_vertices[k + 1 < e ? k + 1 : b];
      if (on_seam[u] && on_seam[v] && p.output_dof[u] != p.output_dof[v]) lines.insert({std::min(u, v), std::max(u, v)});
    }
  }
  seam_lines_.assign(lines.begin(), lines.end());
}

std::vector<double> FrameFields::stretch_ratio(const PolygonSoup& frame) const { return stretch_ratio(frame, face_areas(frame)); }

std::vector<double> FrameFields::stretch_ratio(const PolygonSoup& frame, const std::vector<double>& area) const {
  const std::size_t n = static_cast<std::size_t>(frame.positions.rows());
  std::vector<double> around(n, 0.0), around_rest(n, 0.0), out(n);
  for (std::size_t f = 0; f < frame.num_faces(); ++f)
    for (std::uint32_t k = frame.face_start[f]; k < frame.face_start[f + 1]; ++k) {
      around[frame.face_vertices[k]] += area[f];
      around_rest[frame.face_vertices[k]] += rest_area_[f];
    }
  for (std::size_t i = 0; i < n; ++i) out[i] = around_rest[i] > 0 ? std::sqrt(around[i] / around_rest[i]) : std::nan("");
  return out;
}

std::vector<double> FrameFields::contact_distance(const PolygonSoup& frame, const std::vector<Obstacle>& obstacles, double t) {
  std::vector<double> out(static_cast<std::size_t>(frame.positions.rows()), std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < out.size(); ++i)
    for (const Obstacle& o : obstacles)
      out[i] = std::min(out[i], o.signed_distance(frame.positions.row(static_cast<Eigen::Index>(i)).transpose(), t));
  return out;
}

std::vector<double> FrameFields::self_contact_distance(const PolygonSoup& frame, double t) const {
  if (!self_contact_) return {};
  // DOFs no output vertex stands for (split off a non-manifold vertex) keep their rest place.
  Points R = problem_.rest;
  for (std::size_t i = 0; i < problem_.output_dof.size(); ++i) R.row(problem_.output_dof[i]) = frame.positions.row(static_cast<Eigen::Index>(i));
  return self_contact_distance_at(R, t);
}

std::vector<double> FrameFields::self_contact_distance_at(const Points& R, double t) const {
  const Eigen::VectorXd d = self_contact_->separation_field(with_contact_faces(R, problem_.obstacles, t));
  std::vector<double> out;
  for (std::uint32_t dof : problem_.output_dof) out.push_back(d[dof]);
  return out;
}

io::VtkFrame FrameFields::at(const State& s, const PolygonSoup& frame, const Collisions& collisions) const {
  const std::size_t n = problem_.output_dof.size();
  io::VtkFrame out;
  out.surface = &frame;
  out.time = s.t;
  out.lines = seam_lines_;
  io::VtkField velocity{"velocity", 3, {}}, fixed{"fixed", 1, {}}, stretch{"stretch_ratio", 1, {}};
  velocity.values.reserve(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) velocity.values.push_back(s.V(problem_.output_dof[i], k));
    fixed.values.push_back(fixed_[i]);
  }
  io::VtkField area_ratio{"area_ratio", 1, {}};
  const std::vector<double> area = face_areas(frame);
  for (std::size_t f = 0; f < frame.num_faces(); ++f)
    area_ratio.values.push_back(rest_area_[f] > 0 ? area[f] / rest_area_[f] : std::nan(""));
  stretch.values = stretch_ratio(frame, area);
  out.point_fields = {std::move(velocity), std::move(stretch), std::move(fixed)};
  if (!collisions.empty()) out.point_fields.push_back({"contact_distance", 1, contact_distance(frame, collisions.obstacles(), s.t)});
  if (self_contact_) out.point_fields.push_back({"self_contact_distance", 1, self_contact_distance_at(s.R, s.t)});
  out.cell_fields = {std::move(area_ratio)};
  return out;
}

namespace {

// A series' entries as this class writes them (one DataSet line each), the first `count` of them;
// Error when it lists fewer.
std::vector<std::pair<double, std::string>> read_series(const std::string& pvd, long count) {
  if (!std::filesystem::exists(pvd)) throw Error(pvd + ": missing; the run being resumed wrote ParaView frames");
  const std::string text = io::read_file(pvd);
  const std::regex entry("timestep=\"([^\"]+)\" part=\"0\" file=\"([^\"]+)\"");
  std::vector<std::pair<double, std::string>> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), entry); it != std::sregex_iterator(); ++it) {
    if (static_cast<long>(out.size()) == count) break;
    out.emplace_back(std::stod((*it)[1].str()), (*it)[2].str());
  }
  if (static_cast<long>(out.size()) != count)
    throw Error(pvd + ": lists " + std::to_string(out.size()) + " frames, the checkpoint " + std::to_string(count));
  return out;
}

}  // namespace

ParaViewOutput::ParaViewOutput(const Problem& problem, RunDirectory& dir, long resumed_frames, VtkEncoding encoding)
    : fields_(problem), dir_(dir), encoding_(encoding) {
  for (const Obstacle& o : problem.obstacles) obstacles_move_ = obstacles_move_ || o.moves();
  if (resumed_frames < 0) return;
  entries_ = read_series(dir_.file("frames.pvd"), resumed_frames);
  if (!fields_.problem().obstacles.empty()) obstacle_entries_ = read_series(dir_.file("obstacles.pvd"), resumed_frames);
}

void ParaViewOutput::write(long index, const State& s, const PolygonSoup& frame, const Collisions& collisions) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%05ld.vtu", index);
  io::write_file_atomically(dir_.file(name), io::format_vtu(fields_.at(s, frame, collisions), encoding_));
  // A frame written again (a resumed run's, at the same index) replaces its entry.
  while (!entries_.empty() && entries_.size() > static_cast<std::size_t>(index)) entries_.pop_back();
  entries_.emplace_back(s.t, name);
  io::write_file_atomically(dir_.file("frames.pvd"), io::format_pvd(entries_));
  if (!fields_.problem().obstacles.empty()) write_obstacles(index, s.t);
}

// The obstacles at frame `index` (time t): static ones once, in one file every entry names.
void ParaViewOutput::write_obstacles(long index, double t) {
  char name[32];
  std::snprintf(name, sizeof name, obstacles_move_ ? "obstacles_%05ld.vtu" : "obstacles.vtu", index);
  if (obstacles_move_ || index == 0 || !std::filesystem::exists(dir_.file(name))) {
    const std::vector<Obstacle>& obstacles = fields_.problem().obstacles;
    PolygonSoup shapes;
    VtkField which{"obstacle", 1, {}};
    std::vector<Eigen::RowVector3d> world;
    for (std::size_t k = 0; k < obstacles.size(); ++k) {
      const Eigen::Matrix<double, 3, 4> pose = obstacles[k].pose(t);
      const ObstacleDrawing& d = obstacles[k].drawing();
      const auto first = static_cast<std::uint32_t>(world.size());
      for (Eigen::Index i = 0; i < d.vertices.rows(); ++i) {
        world.push_back((pose.leftCols<3>() * d.vertices.row(i).transpose() + pose.col(3)).transpose());
        which.values.push_back(static_cast<double>(k));
      }
      for (std::size_t j = 0; j < d.triangles.size(); j += 3)
        shapes.add_face({first + d.triangles[j], first + d.triangles[j + 1], first + d.triangles[j + 2]});
    }
    shapes.positions.resize(static_cast<Eigen::Index>(world.size()), 3);
    for (std::size_t i = 0; i < world.size(); ++i) shapes.positions.row(static_cast<Eigen::Index>(i)) = world[i];
    io::VtkFrame frame;
    frame.surface = &shapes;
    frame.time = t;
    frame.point_fields = {std::move(which)};
    io::write_file_atomically(dir_.file(name), io::format_vtu(frame, encoding_));
  }
  while (!obstacle_entries_.empty() && obstacle_entries_.size() > static_cast<std::size_t>(index)) obstacle_entries_.pop_back();
  obstacle_entries_.emplace_back(t, name);
  io::write_file_atomically(dir_.file("obstacles.pvd"), io::format_pvd(obstacle_entries_));
}

}  // namespace malha::io
