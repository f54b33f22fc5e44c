#pragma once
// How far a run has got, on standard error: on a terminal one line rewritten in place (step of
// total, simulated time, ms per step, substeps so far, time left), elsewhere one plain line
// per frame. Shown once a run has taken longer than `after` seconds (0: from the start), and
// never when `enabled` is false (--quiet).
#include <chrono>
#include <cstdio>

namespace malha::app {

class Progress {
 public:
  Progress(bool enabled, double after, long first_step, long total_steps);
  /// After step k; `t` the simulated time, `substeps` taken so far.
  void step(long k, double t, long substeps);
  /// Inside step k (started at t): its substep of `substeps` and its work so far. Shown once
  /// the step has taken a second: on a terminal as the line, elsewhere a line every 10 s.
  void inside(long k, double t, long substep, long substeps, long work);
  /// After frame `index` was written at step k.
  void frame(long index, long k, double t);
  /// Ends the terminal line (before the run's own report).
  void finish();

 private:
  bool due();
  double elapsed() const;
  void line(char* buf, std::size_t size, long k, double t, long substeps) const;

  bool enabled_, terminal_;
  double after_;
  long first_, total_;
  long substeps_ = 0;
  std::chrono::steady_clock::time_point start_, last_draw_, step_start_, inside_draw_;
  long step_ = -1;  // the step inside() last heard of
  bool drawn_ = false;
};

}  // namespace malha::app
