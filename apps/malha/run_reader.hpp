#pragma once
// A finished (or interrupted) run directory read back for drawing and export: its summary
// checked field by field, its frames (OBJ, OFF or VTU) and their times, and the problem its scene
// builds when the scene can still be read (fixed points, seams, obstacles).
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "malha/solver/problem.hpp"
#include "malha/topology/polygon_soup.hpp"

namespace malha::app {

struct RunFrames {
  std::string dir;
  nlohmann::json summary;
  long frames = 0;
  std::vector<double> times;               ///< each frame's simulated time
  std::shared_ptr<const Problem> problem;  ///< null when the scene cannot be read or no longer fits
  std::vector<std::string> notes;          ///< what cannot be shown, and why
  /// Frame k's file (OBJ if the run wrote OBJ, else OFF, else VTU).
  std::string frame_path(long k) const;
  /// Frame k's surface, read from that file. Throws InputError for a malformed frame.
  PolygonSoup read_frame(long k) const;
};

/// Reads DIR/summary.json (refused unless it is a run's, with its last frame there) and what the
/// frames need. Throws Error / InputError.
RunFrames read_run(const std::string& dir);

}  // namespace malha::app
