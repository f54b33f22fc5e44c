// `malha simulate SCENE.json --out DIR`: run a scene, write frames and summary.json.
#include <unistd.h>

#include <csignal>
#include <iostream>
#include <memory>

#include "apps/malha/commands.hpp"
#include "apps/malha/progress.hpp"
#include "malha/io/mesh_io.hpp"
#include "malha/io/scene_run.hpp"
#include "malha/solver/parallel.hpp"

namespace malha::app {

namespace {

struct SimulateOptions {
  io::RunOptions run;  // what the library's run takes; the rest is the program's own
  int threads = 1;
  bool quiet = false, progress = false, no_fsync = false;
};

// SIGINT and SIGTERM end a run at once, back at the start of the step in progress: that
// step's predecessor's frame, checkpoint and a summary that says so are written (exit 130 /
// 143) instead of the process dying mid-run. A second signal while they are written ends the
// process there: every file is written atomically, so the last checkpoint stays whole.
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int sig) {
  if (g_signal != 0) _exit(128 + sig);
  g_signal = sig;
}

int run(const SimulateOptions& o) {
  // The kernels' results do not depend on the thread count (solver/parallel.hpp): a resumed
  // run may take another.
  set_threads(o.threads);
  io::set_durable_writes(!o.no_fsync);
  io::SceneRun scene_run(o.run);
  // Runs of more than 2 s say how far they have got (--progress: from the start).
  Progress progress(!o.quiet, o.progress ? 0.0 : 2.0, scene_run.first_step(), scene_run.steps_requested());
  g_signal = 0;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const io::SceneRun::Ending ending = scene_run.run([] { return g_signal != 0; }, [&](const io::RunProgress& p) {
    if (p.in_step) return progress.inside(p.step, p.t, p.in_step->substep, p.in_step->substeps, p.in_step->work);
    progress.step(p.step, p.t, p.substeps_taken);
    if (p.frame_written) progress.frame(p.frame, p.step, p.t);
  });
  progress.finish();
  const int interrupted = g_signal;
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  const long done = scene_run.steps_done();
  const double wall = scene_run.wall_seconds();
  if (!o.quiet)
    std::cout << scene_run.problem().description << ": " << done << " steps of " << scene_run.dt() << " s in " << wall << " s ("
              << (done ? 1e3 * wall / static_cast<double>(done) : 0.0) << " ms/step), " << scene_run.frames() << " frames in "
              << scene_run.directory() << "\n  max fixed-point drift " << scene_run.max_fixed_point_drift() << ", max seam gap "
              << scene_run.max_seam_gap() << "\n";
  if (ending == io::SceneRun::Ending::failed) {
    std::cerr << "malha: " << scene_run.scene_file() << ": " << to_string(scene_run.problem().integrator.kind) << " integrator: " << scene_run.error()
              << " (summary.json says how far it got)\n";
    return 3;
  }
  if (ending == io::SceneRun::Ending::stopped) {
    std::cerr << "malha: " << scene_run.scene_file() << ": interrupted by signal " << interrupted << " after step " << done
              << "; its frame, summary.json" << (scene_run.checkpoints() ? " and checkpoint.json" : "") << " are written\n";
    return 128 + interrupted;
  }
  return 0;
}

}  // namespace

Command add_simulate_command(CLI::App& app) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* sub = app.add_subcommand("simulate",
                                     "Run a scene (JSON): write frames (OBJ/OFF, every k steps, in the surface's\n"
                                     "vertex layout) and DIR/summary.json.");
  sub->add_option("SCENE", o->run.scene, "scene file (.json); see data/scenes/");
  sub->add_option("--out", o->run.out, "output directory (created; must be empty unless --overwrite)");
  sub->add_option("--checkpoint-every", o->run.checkpoint_every,
                  "write DIR/checkpoint.json every K steps (and at the end or on a signal)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--resume", o->run.resume,
                  "continue the run in DIR from its checkpoint (--steps may extend it); frames as an\n"
                  "uninterrupted run's")
      ->type_name("DIR");
  sub->add_option("--steps", o->run.steps, "number of time steps (overrides the scene)")->check(CLI::NonNegativeNumber);
  sub->add_option("--dt", o->run.dt, "time step in seconds (overrides the scene; a scene's duration is kept)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--every", o->run.every, "write a frame every K steps (overrides the scene)")->check(CLI::PositiveNumber);
  sub->add_option("--threads", o->threads,
                  "threads the kernels run on (default 1; on a busy machine more can be slower); frames are\n"
                  "bit-identical for any count")
      ->check(CLI::Range(1, 1024));
  sub->add_flag("--overwrite", o->run.overwrite,
                "replace an earlier run in DIR: exactly the files its manifest lists (a user's files stay)");
  sub->add_flag("--no-fsync", o->no_fsync,
                "do not wait for frames, logs, summary and checkpoints to reach the disk (a scratch run: after a\n"
                "power loss its last files may be lost or empty)");
  sub->add_flag("--quiet", o->quiet, "print nothing on success, and no progress");
  sub->add_flag("--progress", o->progress,
                "show progress from the start (otherwise once a run has taken 2 s): one updating line on a terminal, "
                "a line per frame elsewhere");
  sub->footer("Exit status: 0 on success; 2 for a bad scene, mesh or option, or an output directory in\n"
              "use; 3 when the run became singular, non-finite or diverged (by its motion or its energy\n"
              "balance; summary.json is still written and says where); 130 / 143 after SIGINT / SIGTERM\n"
              "(the run stops at once, back at the start of the step in progress, and writes that state's\n"
              "frame, checkpoint and a summary that says so; a second signal ends it at once).");
  return {sub, [o]() { return run(*o); }};
}

}  // namespace malha::app
