// `malha sweep`: plan, run and collect a sweep (sweep.hpp); `malha collect DIR`: its
// results.csv, charts and the cheapest configuration within a tolerance.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <memory>

#include "apps/malha/commands.hpp"
#include "apps/malha/sweep.hpp"
#include "malha/io/mesh_io.hpp"
#include "malha/solver/parallel.hpp"
#include "sweep_charts_py.hpp"

extern char** environ;

namespace malha::app {

namespace {

namespace fs = std::filesystem;

struct SweepOptions {
  std::string scene, out, run_dir;
  std::vector<std::string> integrators, solvers;
  std::vector<double> dts, etas;
  std::vector<int> grids;
  double duration = 0, reference_dt = 0, tolerance = -1;
  std::string reference_method = "implicit:bdf2";
  int samples = 4, jobs = 1, index = -1, threads = 1;
  bool plan_only = false, no_reference = false, no_charts = false, quiet = false;
};

struct CollectOptions {
  std::string dir, title;
  double tolerance = -1;
  bool no_charts = false;
};

// Runs argv (no shell) and waits; returns its exit status (-1 when it could not start).
int spawn_and_wait(const std::vector<std::string>& args, pid_t* started = nullptr) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  if (started) {
    *started = pid;
    return 0;
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

void draw_charts(const std::string& dir, const std::string& title) {
  const fs::path charts = fs::path(dir) / "charts";
  fs::create_directories(charts);
  const std::string script = (charts / ".sweep_charts.py").string();
  io::write_file_atomically(script, kSweepChartsPy);
  const char* python = std::getenv("MALHA_PYTHON");
  const int rc = spawn_and_wait({python && *python ? python : "/usr/bin/python3", script, dir, title});
  fs::remove(script);
  if (rc != 0)
    throw Error("charts: " + std::string(python && *python ? python : "/usr/bin/python3") +
                " with matplotlib failed (exit " + std::to_string(rc) +
                "; quickstart.sh installs python3-matplotlib); results.csv is written, --no-charts skips the charts");
}

void say_choice(const std::string& dir, double tolerance) {
  const std::vector<SweepRow> rows = read_sweep_results((fs::path(dir) / "results.csv").string());
  const std::optional<SweepRow> best = cheapest_within(rows, tolerance);
  if (!best) {
    double least = INFINITY;
    for (const SweepRow& r : rows)
      if (r.role == "run" && r.measured) least = std::min(least, r.error_rms);
    throw Error("--tolerance " + std::to_string(tolerance) + ": no run of the sweep is within it (the least error measured is " +
                (std::isfinite(least) ? std::to_string(least) : std::string("none")) + " m)");
  }
  std::printf("cheapest within %g m: %s, dt %g%s (error %.3g m, %.3g s; entry %d)\n", tolerance, best->method.c_str(), best->dt,
              best->grid ? (", grid " + std::to_string(best->grid)).c_str() : "", best->error_rms, best->wall_seconds,
              best->index);
}

// SIGTERM or SIGINT to a sweep running entries in processes of their own: the signal's
// number, passed on to every entry running (which ends after its step, as simulate does).
volatile std::sig_atomic_t stop_signal = 0;
extern "C" void on_stop_signal(int sig) { stop_signal = sig; }

// Handlers installed for the life of a scope (no SA_RESTART: waitpid returns on a signal).
class StopSignals {
 public:
  StopSignals() {
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGTERM, &sa, &term_);
    sigaction(SIGINT, &sa, &int_);
  }
  ~StopSignals() {
    sigaction(SIGTERM, &term_, nullptr);
    sigaction(SIGINT, &int_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction term_ {}, int_ {};
};

// Runs every entry without a result, `jobs` at a time (each in its own process when jobs > 1).
// Returns 0, or 128 + the signal that stopped it (its running entries stopped with it).
int run_missing(const SweepPlan& plan, const std::string& dir, int jobs, bool quiet) {
  std::vector<int> todo;
  for (const SweepEntry& e : plan.entries)
    if (!sweep_entry_done(dir, e.index)) todo.push_back(e.index);
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t finished = 0;
  auto report = [&](int index, int rc) {
    ++finished;
    if (quiet) return;
    const SweepEntry& e = plan.entries[static_cast<std::size_t>(index)];
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "sweep [%zu/%zu] entry %d %s dt %g%s%s %s; %.0f s so far, about %.0f s left\n", finished, todo.size(),
                 index, e.method.name().c_str(), e.dt, e.grid ? (" grid " + std::to_string(e.grid)).c_str() : "",
                 e.role == "run" ? "" : (" (" + e.role + ")").c_str(), rc == 0 ? "done" : "FAILED TO RUN", elapsed,
                 elapsed / static_cast<double>(finished) * static_cast<double>(todo.size() - finished));
  };
  if (jobs <= 1) {
    for (const int k : todo) {
      run_sweep_entry(plan, dir, k);
      report(k, 0);
    }
    return 0;
  }
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  std::map<pid_t, int> running;
  std::size_t next = 0;
  int failures = 0;
  stop_signal = 0;
  const StopSignals handlers;
  bool passed_on = false;
  while ((next < todo.size() && !stop_signal) || !running.empty()) {
    if (stop_signal && !passed_on) {  // no new entries; the running ones told once
      for (const auto& [pid, index] : running) kill(pid, stop_signal);
      passed_on = true;
    }
    while (!stop_signal && next < todo.size() && static_cast<int>(running.size()) < jobs) {
      pid_t pid = 0;
      // The threads shared among the jobs: oversubscribed threads would time each other.
      const std::string per_job = std::to_string(std::max(1, malha::threads() / jobs));
      if (spawn_and_wait({self, "sweep", "--run", dir, "--index", std::to_string(todo[next]), "--threads", per_job, "--quiet"},
                         &pid) != 0)
        throw Error("sweep: could not start " + self);
      running[pid] = todo[next++];
    }
    if (running.empty()) continue;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;  // a signal: pass it on first
      break;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (rc != 0 && !stop_signal) ++failures;
    if (!stop_signal) report(it->second, rc);
    running.erase(it);
  }
  if (stop_signal) {
    std::fprintf(stderr, "malha: sweep interrupted by signal %d: its running entries were stopped; `malha sweep --run %s` "
                         "runs the rest\n", static_cast<int>(stop_signal), dir.c_str());
    return 128 + stop_signal;
  }
  if (failures) throw Error("sweep: " + std::to_string(failures) + " entries could not be run (their messages are above)");
  return 0;
}

int collect(const std::string& dir, const std::string& title, bool charts, double tolerance, bool quiet) {
  const int missing = collect_sweep(dir);
  if (!quiet) std::printf("%s/results.csv written%s\n", dir.c_str(), missing ? (" (" + std::to_string(missing) + " entries not run yet)").c_str() : "");
  if (charts) draw_charts(dir, title.empty() ? fs::path(read_plan(dir).scene_file).stem().string() : title);
  if (tolerance >= 0) say_choice(dir, tolerance);
  return 0;
}

template <class T, class Same>
std::vector<T> first_of_each(const std::vector<T>& values, Same same) {
  std::vector<T> out;
  for (const T& v : values)
    if (std::none_of(out.begin(), out.end(), [&](const T& u) { return same(u, v); })) out.push_back(v);
  return out;
}

int run_sweep(const SweepOptions& o) {
  set_threads(o.threads);
  if (!o.run_dir.empty()) {
    if (!o.scene.empty() || !o.out.empty()) throw Error("--run DIR runs a planned sweep: give no SCENE or --out");
    const SweepPlan plan = read_plan(o.run_dir);
    if (o.index >= 0) {
      run_sweep_entry(plan, o.run_dir, o.index);
      return 0;
    }
    if (const int stopped = run_missing(plan, o.run_dir, o.jobs, o.quiet)) return stopped;
    return collect(o.run_dir, "", !o.no_charts, o.tolerance, o.quiet);
  }
  if (o.index >= 0) throw Error("--index K runs one entry of a planned sweep: give --run DIR");
  if (o.scene.empty() || o.out.empty()) throw Error("give SCENE and --out DIR (or --run DIR of a planned sweep)");
  std::error_code ec;
  if (fs::exists(o.out, ec) && !(fs::is_directory(o.out, ec) && fs::is_empty(o.out, ec)))
    throw Error("--out " + o.out + ": exists and is not an empty directory (a sweep never replaces files)");
  SweepChoices c;
  for (const std::string& m : o.integrators) c.methods.push_back(parse_sweep_method(m));
  // Each value once, in the order first given: a list that repeats one is one run, not many.
  c.methods = first_of_each(c.methods, [](const SweepMethod& a, const SweepMethod& b) { return a.name() == b.name(); });
  c.dts = first_of_each(o.dts, std::equal_to<>());
  c.etas = first_of_each(o.etas, std::equal_to<>());
  c.grids = first_of_each(o.grids, std::equal_to<>());
  for (const std::string& s : o.solvers) {
    bool found = false;
    for (const auto& [kind, name] : EnumNames<LinearSolverKind>::table)
      if (s == name) c.solvers.push_back(kind), found = true;
    if (!found) throw Error("--solver: '" + s.substr(0, 40) + "' is not a linear solver's name");
  }
  c.solvers = first_of_each(c.solvers, std::equal_to<>());
  if (o.duration > 0) c.duration = o.duration;
  c.samples = o.samples;
  c.reference = !o.no_reference;
  c.reference_dt = o.reference_dt;
  c.reference_method = parse_sweep_method(o.reference_method);
  const SweepPlan plan = plan_sweep(o.scene, c);
  fs::create_directories(o.out);
  io::write_file_atomically((fs::path(o.out) / "manifest.json").string(), plan_to_json(plan).dump(1) + "\n");
  if (o.plan_only) {
    std::printf("%s/manifest.json: %zu entries; run entry K with `malha sweep --run %s --index K` (K = 0..%zu), then "
                "`malha collect %s`\n",
                o.out.c_str(), plan.entries.size(), o.out.c_str(), plan.entries.size() - 1, o.out.c_str());
    return 0;
  }
  if (const int stopped = run_missing(plan, o.out, o.jobs, o.quiet)) return stopped;
  return collect(o.out, "", !o.no_charts, o.tolerance, o.quiet);
}

}  // namespace

Command add_sweep_command(CLI::App& app) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* sub = app.add_subcommand(
      "sweep",
      "Run a scene under every combination of integrators, time steps, grids, stiffnesses and\n"
      "solvers, each against a converged reference run, into DIR/results.csv and DIR/charts/.");
  sub->add_option("SCENE", o->scene, "scene file (.json)");
  sub->add_option("--out", o->out, "sweep directory (created; must not exist or be empty)");
  sub->add_option("--integrators", o->integrators,
                  "methods: explicit, paper, implicit, implicit:bdf2, quasi_newton, quasi_newton:bdf2 (default: all)")
      ->delimiter(',');
  sub->add_option("--dt", o->dts, "time steps (default: the scene's); each must divide the duration into the samples")
      ->delimiter(',');
  sub->add_option("--grid", o->grids, "nodes per side of a generated grid (default: the scene's)")->delimiter(',');
  sub->add_option("--eta", o->etas, "stretch stiffness eta_11 the material is scaled to (default: the scene's)")
      ->delimiter(',');
  sub->add_option("--solver", o->solvers, "linear solvers (default: the scene's)")->delimiter(',');
  sub->add_option("--duration", o->duration, "simulated seconds of every run (default: the scene's)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--samples", o->samples, "times at which positions are compared, evenly spaced (default 4)")
      ->check(CLI::Range(1, 1000));
  sub->add_option("--reference-dt", o->reference_dt, "the reference run's dt (default: a quarter of the smallest)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--reference-method", o->reference_method, "the reference's method (default implicit:bdf2)");
  sub->add_flag("--no-reference", o->no_reference, "no reference runs (costs and stability only)");
  sub->add_flag("--plan-only", o->plan_only, "write DIR/manifest.json and stop (run entries with --run DIR --index K)");
  sub->add_option("--run", o->run_dir, "run the entries of the planned sweep in DIR that have no result yet")
      ->type_name("DIR");
  sub->add_option("--index", o->index, "with --run: only entry K (a job array's task)")->check(CLI::NonNegativeNumber);
  sub->add_option("--jobs", o->jobs, "entries run at once, each in its own process (default 1)")->check(CLI::Range(1, 256));
  sub->add_option("--threads", o->threads,
                  "threads of each entry's kernels, shared among --jobs (default 1); results do not depend on it")
      ->check(CLI::Range(1, 1024));
  sub->add_option("--tolerance", o->tolerance, "print the cheapest configuration whose RMS error is within E metres")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--no-charts", o->no_charts, "results.csv only");
  sub->add_flag("--quiet", o->quiet, "no progress lines");
  sub->footer("Exit status: 0 when every entry ran (a run that diverges is a result, not a failure); 2 for a bad\n"
              "scene, option or directory, or a tolerance no run meets.");
  return {sub, [o]() { return run_sweep(*o); }};
}

Command add_collect_command(CLI::App& app) {
  auto o = std::make_shared<CollectOptions>();
  CLI::App* sub = app.add_subcommand("collect",
                                     "Merge a sweep's per-run results (however they were run) into DIR/results.csv\n"
                                     "and draw DIR/charts/.");
  sub->add_option("DIR", o->dir, "sweep directory (with manifest.json)")->required();
  sub->add_option("--title", o->title, "chart title (default: the scene's name)");
  sub->add_option("--tolerance", o->tolerance, "print the cheapest configuration whose RMS error is within E metres")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--no-charts", o->no_charts, "results.csv only");
  return {sub, [o]() { return collect(o->dir, o->title, !o->no_charts, o->tolerance, false); }};
}

}  // namespace malha::app
