#pragma once
// One run of a scene into a run directory, what `malha simulate` does, for any caller: the
// scene read once (or a checkpoint's copy of it), "integrator": "auto" resolved from its sweep,
// the problem and its simulation built, then frames, DIR/energy.csv, DIR/steps.csv,
// DIR/summary.json (atomically, "complete": false while it runs) and checkpoints written as the
// run goes. A resumed run continues with frames bit-identical to an uninterrupted one.
// Not thread-safe; one SceneRun per directory (RunDirectory locks it).
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "malha/solver/simulation.hpp"

namespace malha::io {

struct RunOptions {
  std::string scene;   ///< the scene file of a fresh run
  std::string out;     ///< the run directory of a fresh run (created; empty unless overwrite)
  std::string resume;  ///< instead: continue the run in this directory from its checkpoint
  long steps = -1;     ///< steps to run to (-1: the scene's, or the checkpoint's)
  long every = -1;     ///< a frame every K steps (-1: the scene's)
  long checkpoint_every = 0;  ///< write DIR/checkpoint.json every K steps (0: the checkpoint's, or never)
  double dt = -1;      ///< the step length (-1: the scene's; a scene's duration is kept)
  bool overwrite = false;  ///< replace an earlier run's files in `out` (only those)
};

/// What run() reports after every step (for progress displays).
struct RunProgress {
  long step = 0, steps_requested = 0, substeps_taken = 0;
  double t = 0;
  bool frame_written = false;
  long frame = -1;  ///< the frame's number when one was written
  /// Inside a long step (heard only with a stop): its substep of how many, and its work so far
  /// (StepPosition); step is then the step under way.
  struct InStep {
    long substep = 0, substeps = 0, work = 0;
  };
  std::optional<InStep> in_step;
};

class SceneRun {
 public:
  /// Everything before the first step. Throws InputError (a bad scene, mesh, option or
  /// checkpoint, naming the file) or Error (a bad option, a directory in use). Nothing in the
  /// directory is touched until the scene is read and its problem built.
  explicit SceneRun(const RunOptions& options);
  ~SceneRun();
  SceneRun(const SceneRun&) = delete;
  SceneRun& operator=(const SceneRun&) = delete;

  enum class Ending { complete, stopped, failed };
  /// Runs the remaining steps. After each step `stop()` (when given) may end the run there:
  /// that step's frame, checkpoint and summary are written as at the end. With a stop, it is
  /// also asked at every substep and inner iteration, and `progress` hears of them: true there
  /// ends the step under way at once, and the run as a stop after the step before it. `progress`
  /// (when given) hears of every step. A SolverError ends the run as `failed` (error() says why; the
  /// summary is written), not as an exception.
  Ending run(const std::function<bool()>& stop = {}, const std::function<void(const RunProgress&)>& progress = {});

  /// The summary.json last written (JSON text).
  const std::string& summary() const;
  const std::string& error() const;
  const std::string& scene_file() const;
  const std::string& directory() const;
  const Problem& problem() const;
  const Simulation& simulation() const;
  const State& state() const;
  long first_step() const;       ///< 1, or the step after the checkpoint
  long steps_requested() const;
  long steps_done() const;
  long frames() const;
  bool checkpoints() const;     ///< whether the run writes checkpoints
  double dt() const;
  double wall_seconds() const;   ///< this run's and, resumed, the earlier ones'
  double max_fixed_point_drift() const;
  double max_seam_gap() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace malha::io
