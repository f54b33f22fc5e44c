#pragma once
// A run's frames for ParaView: DIR/frame_NNNNN.vtu beside the OBJ/OFF frames and DIR/frames.pvd,
// rewritten (atomically) at every frame, listing them with their simulated times. With
// obstacles, also DIR/obstacles.pvd: their shapes as triangles (Obstacle::drawing) in their pose
// at each frame, with each vertex's obstacle number; one DIR/obstacles.vtu when none moves, else
// DIR/obstacles_NNNNN.vtu per frame. Besides the
// surface a frame shows per vertex the velocity, the stretch ratio (sqrt of the deformed over
// the rest area of the faces around it), the signed distance to the nearest obstacle, with
// self-contact the distance to the nearest element sharing no node (SelfContact::
// separation_field) and whether it is fixed; per face the area ratio; the seams as lines.
#include "malha/io/run_directory.hpp"
#include "malha/io/vtk_io.hpp"
#include "malha/solver/simulation.hpp"

namespace malha::io {

class FrameFields {
 public:
  explicit FrameFields(const Problem& problem);
  /// The frame of state `s` in the output layout; `frame` is problem.output_frame(s.R) (kept
  /// alive by the caller: the result points into it).
  io::VtkFrame at(const State& s, const PolygonSoup& frame, const Collisions& collisions) const;
  const Problem& problem() const { return problem_; }
  /// Per output vertex: whether its DOF is fixed.
  const std::vector<char>& fixed() const { return fixed_; }
  /// Output edges along seams (welded or open).
  const std::vector<std::pair<std::uint32_t, std::uint32_t>>& seam_lines() const { return seam_lines_; }
  /// Per output vertex of `frame`: sqrt of the deformed over the rest area of its faces.
  std::vector<double> stretch_ratio(const PolygonSoup& frame) const;
  /// The same with the frame's face areas already at hand.
  std::vector<double> stretch_ratio(const PolygonSoup& frame, const std::vector<double>& area) const;
  /// Per output vertex of `frame`: the signed distance to the nearest obstacle at t
  /// (infinity without obstacles).
  static std::vector<double> contact_distance(const PolygonSoup& frame, const std::vector<Obstacle>& obstacles, double t);
  /// Per output vertex of `frame`: SelfContact::separation_field (empty without self-contact).
  /// Mesh obstacles' faces count, at time t.
  std::vector<double> self_contact_distance(const PolygonSoup& frame, double t) const;
  /// The same from the DOFs' positions R.
  std::vector<double> self_contact_distance_at(const Points& R, double t) const;

 private:
  const Problem& problem_;
  std::vector<double> rest_area_;      // per output face
  std::vector<char> fixed_;            // per output vertex
  std::vector<std::pair<std::uint32_t, std::uint32_t>> seam_lines_;
  std::optional<SelfContact> self_contact_;
};

/// The series of one run directory.
class ParaViewOutput {
 public:
  /// `resumed_frames` >= 0: a resumed run, whose frames.pvd lists that many frames to keep.
  ParaViewOutput(const Problem& problem, RunDirectory& dir, long resumed_frames, VtkEncoding encoding = VtkEncoding::binary);
  /// Writes frame `index`, `frame` being the state's output frame.
  void write(long index, const State& s, const PolygonSoup& frame, const Collisions& collisions);

 private:
  void write_obstacles(long index, double t);

  FrameFields fields_;
  RunDirectory& dir_;
  VtkEncoding encoding_;
  std::vector<std::pair<double, std::string>> entries_, obstacle_entries_;
  bool obstacles_move_ = false;
};

}  // namespace malha::io
