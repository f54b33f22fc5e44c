#include "apps/malha/progress.hpp"

#include <unistd.h>

namespace malha::app {

Progress::Progress(bool enabled, double after, long first_step, long total_steps)
    : enabled_(enabled), terminal_(isatty(STDERR_FILENO) != 0), after_(after), first_(first_step), total_(total_steps),
      start_(std::chrono::steady_clock::now()), last_draw_(start_) {}

double Progress::elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

bool Progress::due() { return enabled_ && elapsed() >= after_; }

void Progress::line(char* buf, std::size_t size, long k, double t, long substeps) const {
  const long done = k - first_ + 1;
  const double wall = elapsed(), per_step = done > 0 ? wall / static_cast<double>(done) : 0.0;
  const double left = per_step * static_cast<double>(total_ - k);
  std::snprintf(buf, size, "step %ld/%ld  t = %.4g s  %.3g ms/step  %ld substeps  %.0f s left", k, total_, t, 1e3 * per_step,
                substeps, left);
}

void Progress::step(long k, double t, long substeps) {
  substeps_ = substeps;
  if (!terminal_ || !due()) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && std::chrono::duration<double>(now - last_draw_).count() < 0.2 && k != total_) return;
  last_draw_ = now;
  char buf[200];
  line(buf, sizeof buf, k, t, substeps);
  std::fprintf(stderr, "\r%-79s", buf);
  std::fflush(stderr);
  drawn_ = true;
}

void Progress::inside(long k, double t, long substep, long substeps, long work) {
  const auto now = std::chrono::steady_clock::now();
  if (k != step_) {  // a new step: its clock starts (the per-step line keeps its own)
    step_ = k;
    step_start_ = now;
    inside_draw_ = now;
    return;
  }
  const double in_step = std::chrono::duration<double>(now - step_start_).count();
  const double since = std::chrono::duration<double>(now - inside_draw_).count();
  if (!enabled_ || in_step < 1.0 || since < (terminal_ ? 0.2 : 10.0)) return;
  inside_draw_ = now;
  char buf[200];
  std::snprintf(buf, sizeof buf, "step %ld/%ld  t = %.4g s  substep %ld/%ld  %ld iterations  %.0f s in this step", k, total_, t,
                substep, substeps, work, in_step);
  if (terminal_) {
    std::fprintf(stderr, "\r%-79s", buf);
    drawn_ = true;
  } else {
    std::fprintf(stderr, "%s\n", buf);
  }
  std::fflush(stderr);
}

void Progress::frame(long index, long k, double t) {
  if (terminal_ || !due()) return;
  char buf[200];
  line(buf, sizeof buf, k, t, substeps_);
  std::fprintf(stderr, "frame %ld: %s\n", index, buf);
}

void Progress::finish() {
  if (drawn_) std::fprintf(stderr, "\n");
  drawn_ = false;
}

}  // namespace malha::app
