// `malha simulate SCENE.json --out DIR`: run a scene, write frames and summary.json.
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <nlohmann/json.hpp>

#include "apps/malha/checkpoint.hpp"
#include "apps/malha/commands.hpp"
#include "apps/malha/csv_log.hpp"
#include "apps/malha/paraview_output.hpp"
#include "apps/malha/progress.hpp"
#include "apps/malha/run_directory.hpp"
#include "apps/malha/sweep.hpp"
#include "malha/io/mesh_io.hpp"
#include "malha/io/scene.hpp"
#include "malha/solver/parallel.hpp"
#include "malha/solver/simulation.hpp"

namespace malha::app {

namespace {

namespace fs = std::filesystem;

struct SimulateOptions {
  std::string scene, out, resume;
  long steps = -1, every = -1, checkpoint_every = 0;
  int threads = 1;
  double dt = -1;
  bool overwrite = false, quiet = false, progress = false;
};

// SIGINT and SIGTERM end a run after the step in progress: its frame and a summary that says
// so are written (exit 130 / 143) instead of the process dying mid-run.
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int sig) { g_signal = sig; }

void write_frame(const Problem& p, const io::Scene& scene, RunDirectory& dir, long index, const State& s,
                 ParaViewOutput* paraview, const Collisions& collisions) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%05ld", index);
  const PolygonSoup frame = p.output_frame(s.R);
  for (const io::MeshFormat fmt : scene.formats) {
    const std::string path = dir.file(std::string(name) + "." + name_of(fmt));
    // An imported mesh's frames in its own format are its file with the positions changed.
    if (scene.surface_layout && scene.surface_layout->format() == fmt)
      io::write_file_atomically(path, scene.surface_layout->format_with(frame.positions));
    else
      io::write_mesh(path, frame);
  }
  if (paraview) paraview->write(index, s, frame, collisions);
}

double kinetic_energy(const Eigen::VectorXd& mass, const Points& V) {
  return 0.5 * (mass.array() * V.rowwise().squaredNorm().array()).sum();
}

// DIR/energy.csv, one row per frame: the energy balance so far (EnergyBalance).
std::string energy_row(long step, double t, const EnergyLedger& e) {
  char row[512];
  std::snprintf(row, sizeof row, "%ld,%.9g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", step, t, e.kinetic,
                e.stretch, e.bending, e.gravity, e.loads_work, e.contact_work, e.net_work, e.handle_work,
                e.damping_dissipated, e.residual);
  return row;
}
const char* const kEnergyHeader =
    "step,t,kinetic,stretch,bending,gravity,loads_work,contact_work,net_work,handle_work,damping_dissipated,residual\n";

// DIR/steps.csv, one row per step: what the integrator did (Simulation::StepReport) and the
// energy it created so far.
std::string step_row(long step, double t, const Simulation::StepReport& r, double energy_residual) {
  char row[160];
  std::snprintf(row, sizeof row, "%ld,%.9g,%ld,%ld,%.6g,%.9g\n", step, t, r.substeps, r.iterations, r.residual, energy_residual);
  return row;
}
const char* const kStepsHeader = "step,t,substeps,iterations,residual,energy_residual\n";

nlohmann::json ledger_json(const EnergyBalance& b) {
  const EnergyLedger& e = b.ledger();
  return {{"kinetic", e.kinetic},
          {"stretch", e.stretch},
          {"bending", e.bending},
          {"gravity", e.gravity},
          {"loads_work", e.loads_work},
          {"contact_work", e.contact_work},
          {"net_work", e.net_work},
          {"handle_work", e.handle_work},
          {"damping_dissipated", e.damping_dissipated},
          {"residual", e.residual},
          {"checked", b.checked()}};
}

int run(const SimulateOptions& o) {
  // The kernels' results do not depend on the thread count (solver/parallel.hpp): a resumed
  // run may take another.
  set_threads(o.threads);
  // A fresh run reads its scene; a resumed one takes the scene's text and its run options from
  // the checkpoint, so it continues the same run even if the file changed since.
  std::optional<Checkpoint> resumed;
  std::string out = o.out;
  if (!o.resume.empty()) {
    if (!o.scene.empty() || !o.out.empty() || o.dt != -1 || o.every > 0 || o.overwrite)
      throw Error("--resume DIR continues the run in DIR as it was started: give no SCENE, --out, --dt, --every or --overwrite");
    out = o.resume;
    resumed = read_checkpoint((fs::path(out) / "checkpoint.json").string());
  } else if (o.scene.empty() || o.out.empty()) {
    throw Error("give SCENE and --out DIR (or --resume DIR)");
  }
  const std::string scene_text = resumed ? resumed->scene_text : io::read_file(o.scene);  // read once
  io::Scene scene = io::parse_scene(scene_text, resumed ? resumed->scene_file : o.scene);
  double& dt = scene.problem.dt;
  if (resumed) {
    dt = resumed->dt;
    scene.steps = resumed->steps_requested;
    scene.output_every = resumed->output_every;
  }
  // "integrator": "auto": the cheapest configuration of a sweep's front within the tolerance.
  nlohmann::json auto_report = nullptr;
  if (scene.auto_integrator) {
    const std::string scene_file = resumed ? resumed->scene_file : o.scene;
    if (o.dt != -1) throw Error("--dt: the scene's integrator is \"auto\", which chooses dt from its front");
    const std::vector<SweepRow> rows = read_sweep_results(scene.auto_integrator->front);
    const std::optional<SweepRow> best = cheapest_within(rows, scene.auto_integrator->tolerance);
    if (!best)
      throw InputError(scene_file, 0, "integrator: auto: no run of " + scene.auto_integrator->front + " is within the tolerance " +
                                          (std::ostringstream() << scene.auto_integrator->tolerance).str() + " m");
    if (resumed && best->dt != resumed->dt)
      throw Error(scene.auto_integrator->front + ": its cheapest run within the tolerance has changed since the run started "
                  "(dt " + std::to_string(best->dt) + ", the run's " + std::to_string(resumed->dt) + "): resuming would change method");
    const SweepMethod m = parse_sweep_method(best->method);
    const double scene_dt = scene.problem.dt;
    scene.problem.integrator = m.kind;
    scene.problem.time_scheme = m.scheme;
    if (!resumed) {
      dt = best->dt;
      // The same simulated time at the chosen dt.
      const double seconds = scene.duration ? *scene.duration : static_cast<double>(scene.steps) * scene_dt;
      if (!(seconds / dt <= 1e8)) throw Error("integrator: auto: the chosen dt gives more than 1e8 steps");
      scene.steps = std::lround(seconds / dt);
    }
    auto_report = {{"front", scene.auto_integrator->front}, {"tolerance", scene.auto_integrator->tolerance},
                   {"method", best->method}, {"dt", best->dt}, {"front_error_rms", best->error_rms},
                   {"front_wall_seconds", best->wall_seconds}, {"front_entry", best->index}, {"scene_dt", scene_dt}};
  }
  if (o.dt != -1) {  // given: every number is checked before it is used or converted
    if (!(std::isfinite(o.dt) && o.dt > 0)) throw Error("--dt: " + std::to_string(o.dt) + " is not a finite number > 0");
    dt = o.dt;
    if (scene.duration) {  // keep the duration
      if (!(*scene.duration / dt <= 1e8)) throw Error("--dt: duration / dt is more than 1e8 steps");
      scene.steps = std::lround(*scene.duration / dt);
    }
  }
  if (o.steps >= 0) scene.steps = o.steps;
  if (scene.steps > 100000000) throw Error(std::to_string(scene.steps) + " steps requested: more than 1e8");
  if (o.every > 0) scene.output_every = o.every;
  const long checkpoint_every = o.checkpoint_every > 0 ? o.checkpoint_every : (resumed ? resumed->checkpoint_every : 0);
  const std::shared_ptr<const Problem> problem = io::build_problem(scene);
  const Problem& s = *problem;
  if (resumed && resumed->state.R.rows() != static_cast<Eigen::Index>(s.num_dofs()))
    throw Error(out + "/checkpoint.json: its state does not fit the scene's surface");
  // A run that had fallen back to LU goes on with LU (the factorization is redone every step,
  // so that is all the solver carries).
  IntegratorOptions integrator = s.integrator;
  if (resumed && resumed->simulation.statistics.fallback_step >= 0) integrator.solver = resumed->simulation.statistics.active_solver;
  // Every set-up error names the scene (what an integrator refuses at construction included).
  std::unique_ptr<Simulation> sim_owner;
  try {
    sim_owner = std::make_unique<Simulation>(problem, integrator);
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {
    throw InputError(resumed ? resumed->scene_file : o.scene, 0, e.what());
  }
  Simulation& sim = *sim_owner;
  // Only now, with the scene read and its problem built, may an earlier run's files go.
  RunDirectory dir(out, o.overwrite, resumed.has_value());
  const Collisions& collisions = sim.collisions();
  State st = resumed ? resumed->state : s.initial_state();
  const auto t0 = std::chrono::steady_clock::now();
  long frames = 0, first = 1;
  bool extra_frame = false;
  double max_drift = 0, max_gap = 0, frame_distance = 0, earlier_wall = 0;
  const long resumed_step = resumed ? resumed->step : -1;
  // A resumed log keeps the regular frames' rows (an interrupted run's last frame is not an
  // uninterrupted run's) and every step's.
  CsvLog energy_log(dir.file("energy.csv"), kEnergyHeader, resumed_step, [&](long k) { return k % scene.output_every == 0; });
  CsvLog steps_log(dir.file("steps.csv"), kStepsHeader, resumed_step, [](long) { return true; });
  std::optional<ParaViewOutput> paraview_output;
  if (scene.vtu) paraview_output.emplace(s, dir, resumed ? resumed->frames : -1);
  ParaViewOutput* paraview = paraview_output ? &*paraview_output : nullptr;
  if (resumed) {
    sim.restore(resumed->simulation);
    frames = resumed->frames;
    first = resumed->step + 1;
    max_drift = resumed->max_drift;
    max_gap = resumed->max_gap;
    frame_distance = resumed->frame_distance;
    earlier_wall = resumed->wall_seconds;
  } else {
    sim.begin(st);
    write_frame(s, scene, dir, frames++, st, paraview, collisions);
    energy_log.add(energy_row(0, st.t, sim.energy().ledger()));
    energy_log.flush();
    max_gap = s.max_seam_gap(st.R);
    // Exact node-obstacle distance at every frame; between frames the simulation tracks the
    // nodes in contact.
    frame_distance = collisions.empty() ? 0.0 : collisions.min_distance(st.R, st.t);
  }
  auto checkpoint = [&](long step) {
    steps_log.flush();  // every row up to the checkpoint is on disk before it is
    Checkpoint c;
    c.scene_file = resumed ? resumed->scene_file : o.scene;
    c.scene_text = scene_text;
    c.dt = dt;
    c.steps_requested = scene.steps;
    c.output_every = scene.output_every;
    c.checkpoint_every = checkpoint_every;
    c.step = step;
    c.frames = frames;
    c.state = st;
    c.simulation = sim.snapshot();
    c.max_drift = max_drift;
    c.max_gap = max_gap;
    c.frame_distance = frame_distance;
    c.wall_seconds = earlier_wall + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    write_checkpoint(dir.file("checkpoint.json"), c);
  };
  std::string error;
  long done = first - 1;
  // DIR/summary.json: written when the run starts and every few frames with "complete":
  // false (a long run can be inspected), and at the end with true. Always atomically, so a
  // reader never sees half of one.
  int interrupted = 0;
  auto summary = [&](bool complete) {
    const double wall = earlier_wall + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const RunStatistics& tm = sim.statistics();
    nlohmann::json j;
    j["scene"] = resumed ? resumed->scene_file : o.scene;
    j["resumed_from_step"] = resumed ? nlohmann::json(resumed->step) : nlohmann::json(nullptr);
    j["surface"] = s.description;
    j["dofs"] = s.num_dofs();
    j["threads"] = threads();
    j["quadrature_points"] = s.elastic->operators().num_rows();
    j["bending"] = s.elastic->has_bending();
    j["steps"] = done;
    j["steps_requested"] = scene.steps;
    j["dt"] = dt;
    j["simulated_seconds"] = st.t;
    j["wall_seconds"] = wall;
    j["seconds_per_step"] = done ? wall / static_cast<double>(done) : 0.0;
    j["assembly_seconds"] = tm.assembly;
    j["factorization_seconds"] = tm.factorization;
    j["solve_seconds"] = tm.solve;
    j["symbolic_analyses"] = tm.symbolic_analyses;
    j["linear_solves"] = tm.linear_solves;
    j["factorizations"] = tm.factorizations;
    j["iterations"] = tm.iterations;
    j["unconverged_steps"] = tm.unconverged_steps;
    j["integrator"] = to_string(s.integrator.kind);
    j["auto_integrator"] = auto_report;
    // What the scene does not need and so does not pay for.
    nlohmann::json left_out = nlohmann::json::array();
    if (!s.elastic->has_bending()) left_out.push_back("bending: xi = 0, no bending term is built or evaluated");
    if (s.obstacles.empty()) left_out.push_back("collisions: no obstacles, no contact search or substeps");
    if (s.seam_pairs.empty()) left_out.push_back("seam tracking: no unwelded seam pairs");
    if (s.fixed.empty()) left_out.push_back("fixed points: none, no elimination");
    if (!auto_report.is_null() && auto_report["dt"].get<double>() > auto_report["scene_dt"].get<double>())
      left_out.push_back("time resolution: dt " + std::to_string(auto_report["dt"].get<double>()) + " meets the tolerance, not the scene's " +
                         std::to_string(auto_report["scene_dt"].get<double>()));
    j["left_out"] = left_out;
    const bool implicit = s.integrator.kind == IntegratorKind::implicit || s.integrator.kind == IntegratorKind::quasi_newton;
    j["time_scheme"] = !implicit ? nlohmann::json(nullptr) : nlohmann::json(to_string(s.integrator.time_scheme));
    j["linear_tolerance"] = s.integrator.linear_tolerance;
    j["step_tolerance"] = s.integrator.step_tolerance;
    j["constraints"] = to_string(s.integrator.constraints);
    j["solver_requested"] = to_string(s.integrator.solver);
    j["solver"] = to_string(tm.active_solver);
    j["solver_fallback_step"] = tm.fallback_step >= 0 ? nlohmann::json(tm.fallback_step) : nlohmann::json(nullptr);
    j["mass_lumping"] = to_string(s.mass_lumping);
    j["total_mass"] = s.mass.sum();
    j["fixed_points"] = s.fixed.size();
    j["max_fixed_point_drift"] = max_drift;
    j["max_seam_gap"] = max_gap;
    j["seam_pairs"] = s.seam_pairs.size();
    j["reoriented_components"] = s.reoriented_components;
    j["kinetic_energy"] = kinetic_energy(s.mass, st.V);
    j["elastic_energy"] = s.elastic->energy(st.R);
    j["energy"] = ledger_json(sim.energy());
    j["finite"] = error.empty();
    j["interrupted"] = interrupted != 0;
    j["error"] = error.empty() ? nlohmann::json(nullptr) : nlohmann::json(error);
    j["obstacles"] = collisions.obstacles().size();
    j["min_obstacle_distance"] = collisions.empty() ? nlohmann::json(nullptr) : nlohmann::json(std::min(frame_distance, sim.min_obstacle_distance()));
    j["substeps_taken"] = done + sim.extra_substeps();
    j["most_substeps"] = sim.most_substeps();
    j["max_substeps"] = s.max_substeps;
    j["collision_seconds"] = sim.collision_seconds();
    j["contact_projections"] = sim.projections();
    j["frames"] = frames;
    j["output_every"] = scene.output_every;
    nlohmann::json formats = nlohmann::json::array();
    for (const io::MeshFormat f : scene.formats) formats.push_back(name_of(f));
    if (scene.vtu) formats.push_back("vtu");
    j["frame_formats"] = formats;
    j["complete"] = complete;
    io::write_file_atomically(dir.file("summary.json"), j.dump(2) + "\n");
    return j;
  };

  summary(false);
  // Runs of more than 2 s say how far they have got (--progress: from the start).
  Progress progress(!o.quiet, o.progress ? 0.0 : 2.0, first, scene.steps);
  g_signal = 0;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  for (long k = first; k <= scene.steps; ++k) {
    try {
      sim.advance(st);
    } catch (const SolverError& e) {
      error = e.what();
      break;
    }
    done = k;
    steps_log.add(step_row(k, st.t, sim.last_step(), sim.energy().ledger().residual));
    progress.step(k, st.t, k + sim.extra_substeps());
    max_drift = std::max(max_drift, s.fixed.max_drift(st.R, st.t));
    max_gap = std::max(max_gap, s.max_seam_gap(st.R));
    // Frames every output_every steps, plus the last step's (the run's end, or a signal's). That
    // last one takes the next number but is not counted in a checkpoint: a resumed run writes
    // its regular frame there, as an uninterrupted run would have.
    const bool regular = k % scene.output_every == 0;
    if (regular || k == scene.steps || g_signal) {
      write_frame(s, scene, dir, frames, st, paraview, collisions);
      energy_log.add(energy_row(k, st.t, sim.energy().ledger()));
      energy_log.flush();
      steps_log.flush();
      if (!collisions.empty()) frame_distance = std::min(frame_distance, collisions.min_distance(st.R, st.t));
      progress.frame(frames, k, st.t);
      if (regular) ++frames;
      else extra_frame = true;
      if (regular && frames % 5 == 0) summary(false);
    }
    if (checkpoint_every > 0 && (k % checkpoint_every == 0 || k == scene.steps || g_signal)) checkpoint(k);
    if (g_signal) break;
  }
  steps_log.flush();
  progress.finish();
  if (extra_frame && done % scene.output_every != 0) ++frames;
  interrupted = g_signal;
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  const double wall = earlier_wall + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const nlohmann::json j = summary(true);
  if (!o.quiet)
    std::cout << s.description << ": " << done << " steps of " << dt << " s in " << wall << " s ("
              << (done ? 1e3 * wall / static_cast<double>(done) : 0.0) << " ms/step), " << frames << " frames in " << out
              << "\n  max fixed-point drift " << max_drift << ", max seam gap " << max_gap << "\n";
  if (!error.empty()) {
    std::cerr << "malha: " << j["scene"].get<std::string>() << ": " << to_string(s.integrator.kind) << " integrator: " << error
              << " (summary.json says how far it got)\n";
    return 3;
  }
  if (interrupted) {
    std::cerr << "malha: " << j["scene"].get<std::string>() << ": interrupted by signal " << interrupted << " after step " << done
              << "; its frame and summary.json are written\n";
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
  sub->add_option("SCENE", o->scene, "scene file (.json); see data/scenes/");
  sub->add_option("--out", o->out, "output directory (created; must be empty unless --overwrite)");
  sub->add_option("--checkpoint-every", o->checkpoint_every,
                  "write DIR/checkpoint.json every K steps (and at the end or on a signal)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--resume", o->resume,
                  "continue the run in DIR from its checkpoint (--steps may extend it); frames as an\n"
                  "uninterrupted run's")
      ->type_name("DIR");
  sub->add_option("--steps", o->steps, "number of time steps (overrides the scene)")->check(CLI::NonNegativeNumber);
  sub->add_option("--dt", o->dt, "time step in seconds (overrides the scene; a scene's duration is kept)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--every", o->every, "write a frame every K steps (overrides the scene)")->check(CLI::PositiveNumber);
  sub->add_option("--threads", o->threads,
                  "threads the kernels run on (default 1; on a busy machine more can be slower); frames are\n"
                  "bit-identical for any count")
      ->check(CLI::Range(1, 1024));
  sub->add_flag("--overwrite", o->overwrite,
                "replace an earlier run in DIR: exactly the files its manifest lists (a user's files stay)");
  sub->add_flag("--quiet", o->quiet, "print nothing on success, and no progress");
  sub->add_flag("--progress", o->progress,
                "show progress from the start (otherwise once a run has taken 2 s): one updating line on a terminal, "
                "a line per frame elsewhere");
  sub->footer("Exit status: 0 on success; 2 for a bad scene, mesh or option, or an output directory in\n"
              "use; 3 when the run became singular, non-finite or diverged (by its motion or its energy\n"
              "balance; summary.json is still written and says where); 130 / 143 after SIGINT / SIGTERM\n"
              "(the run stops after the step in progress, writes its frame and a summary that says so).");
  return {sub, [o]() { return run(*o); }};
}

}  // namespace malha::app
