#include "malha/io/scene_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>
#include <nlohmann/json.hpp>

#include "malha/io/checkpoint.hpp"
#include "malha/io/json_text_impl.hpp"
#include "malha/io/version.hpp"
#include "malha/io/csv_log.hpp"
#include "malha/io/mesh_io.hpp"
#include "malha/io/paraview_output.hpp"
#include "malha/io/run_directory.hpp"
#include "malha/io/scene.hpp"
#include "malha/io/sweep_results.hpp"
#include "malha/solver/parallel.hpp"

namespace malha::io {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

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
// energy it created so far; then self-contact's pairs closer than h, impulses, impact-zone
// rounds and smallest separation (empty where no pair was closer than h).
std::string step_row(long step, double t, const Simulation::StepReport& r, double energy_residual) {
  char row[256];
  char separation[32] = "";
  if (std::isfinite(r.min_separation)) std::snprintf(separation, sizeof separation, "%.9g", r.min_separation);
  std::snprintf(row, sizeof row, "%ld,%.9g,%ld,%ld,%.6g,%.9g,%ld,%ld,%ld,%s\n", step, t, r.substeps, r.iterations, r.residual,
                energy_residual, r.close_pairs, r.impulses, r.zone_rounds, separation);
  return row;
}
// DIR/frames.csv, one row per frame: its number, the step it was taken after and its simulated
// time (exact), for readers that do not parse frames.pvd.
std::string frame_row(long step, long frame, double t) {
  char row[96];
  std::snprintf(row, sizeof row, "%ld,%ld,%.17g\n", step, frame, t);
  return row;
}
const char* const kFramesHeader = "step,frame,t\n";

const char* const kStepsHeader =
    "step,t,substeps,iterations,residual,energy_residual,close_pairs,impulses,zone_rounds,min_separation\n";

json ledger_json(const EnergyBalance& b) {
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

// "integrator": "auto": the cheapest configuration of the scene's sweep front within its
// tolerance, applied to the scene (method, and dt and steps for the same simulated time on a
// fresh run). Returns what the summary reports of the choice.
json resolve_auto(Scene& scene, const std::string& scene_file, const std::optional<Checkpoint>& resumed, double dt_option) {
  const Scene::AutoIntegrator& a = *scene.auto_integrator;
  if (dt_option != -1) throw Error("--dt: the scene's integrator is \"auto\", which chooses dt from its front");
  const std::optional<SweepRow> best = cheapest_within(read_sweep_results(a.front), a.tolerance);
  if (!best)
    throw InputError(scene_file, 0, "integrator: auto: no run of " + a.front + " is within the tolerance " +
                                        (std::ostringstream() << a.tolerance).str() + " m");
  if (resumed && best->dt != resumed->dt)
    throw Error(a.front + ": its cheapest run within the tolerance has changed since the run started (dt " +
                std::to_string(best->dt) + ", the run's " + std::to_string(resumed->dt) + "): resuming would change method");
  const SweepMethod m = parse_sweep_method(best->method);
  const double scene_dt = scene.problem.dt;
  scene.problem.integrator = m.kind;
  scene.problem.time_scheme = m.scheme;
  if (!resumed) {
    scene.problem.dt = best->dt;
    // The same simulated time at the chosen dt.
    const double seconds = scene.duration ? *scene.duration : static_cast<double>(scene.steps) * scene_dt;
    if (!(seconds / best->dt <= 1e8)) throw Error("integrator: auto: the chosen dt gives more than 1e8 steps");
    scene.steps = std::lround(seconds / best->dt);
  }
  json report = {{"front", a.front},           {"tolerance", a.tolerance},
                 {"method", best->method},      {"dt", best->dt},
                 {"front_error_rms", best->error_rms}, {"front_wall_seconds", best->wall_seconds},
                 {"front_entry", best->index},  {"scene_dt", scene_dt}};
  scene.auto_integrator.reset();  // resolved (a refers to it no more)
  return report;
}

}  // namespace

struct SceneRun::Impl {
  RunOptions options;
  std::optional<Checkpoint> resumed;
  std::string scene_file, scene_text, out;
  Scene scene;
  json auto_report = nullptr;
  long checkpoint_every = 0;
  std::shared_ptr<const Problem> problem;
  IntegratorOptions integrator;  // the simulation's (a resumed LU fallback's solver)
  std::unique_ptr<Simulation> sim;
  std::optional<RunDirectory> dir;
  State st;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  long frames = 0, first = 1, done = 0;
  bool extra_frame = false, stopped = false;
  long abandoned_step = -1;  // the step a stop abandoned midway, or -1
  double max_drift = 0, max_gap = 0, frame_distance = 0, earlier_wall = 0;
  std::optional<CsvLog> energy_log, steps_log, frames_log;
  std::optional<ParaViewOutput> paraview;
  std::string error, summary;

  explicit Impl(const RunOptions& o);
  void read_scene();
  void apply_options();
  void build();
  void start_directory();
  void write_frame(long index);
  void steps_through(const std::function<bool()>& stop, const std::function<void(const RunProgress&)>& progress);
  void frame_at(long step);
  void stop_in_step(const State& before, const Simulation::Snapshot& snapshot);
  void back_to(const State& before, const Simulation::Snapshot& snapshot);
  void checkpoint(long step);
  void write_summary(bool complete);
  double wall() const {
    return earlier_wall + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
};

SceneRun::Impl::Impl(const RunOptions& o) : options(o) {
  read_scene();
  apply_options();
  build();
  start_directory();  // only now, with the scene read and its problem built, may an earlier run's files go
}

namespace {

// A resume continues the run only over the files it started with: a mesh scaled since, or
// an obstacle swapped, would give frames of another run.
void check_inputs(const Checkpoint& c, const std::vector<InputFile>& now, const std::string& checkpoint) {
  for (std::size_t k = 0; k < std::max(c.inputs.size(), now.size()); ++k) {
    if (k >= c.inputs.size() || k >= now.size() || c.inputs[k].path != now[k].path)
      throw InputError(checkpoint, 0, "inputs: the scene now reads other files than when the run started");
    if (c.inputs[k].hash != now[k].hash)
      throw InputError(checkpoint, 0, "inputs: " + now[k].path + " changed since the run started (content hash " + c.inputs[k].hash +
                                          ", now " + now[k].hash + "): resuming would not continue the same run");
  }
}

}  // namespace

// A fresh run reads its scene; a resumed one takes the scene's text and its run options from
// the checkpoint, so it continues the same run even if the file changed since.
void SceneRun::Impl::read_scene() {
  const RunOptions& o = options;
  out = o.out;
  if (!o.resume.empty()) {
    if (!o.scene.empty() || !o.out.empty() || o.dt != -1 || o.every > 0 || o.overwrite)
      throw Error("--resume DIR continues the run in DIR as it was started: give no SCENE, --out, --dt, --every or --overwrite");
    out = o.resume;
    const std::string file = (fs::path(out) / "checkpoint.json").string();
    resumed = read_checkpoint(file);
    // Bit for bit only with the program that began the run.
    if (resumed->malha_version != version())
      throw InputError(file, 0, "malha_version: written by malha " + quote_token(resumed->malha_version) + ", this is " +
                                    version() + ": finish the run with the program that began it, or start it again");
  } else if (o.scene.empty() || o.out.empty()) {
    throw Error("give SCENE and --out DIR (or --resume DIR)");
  }
  // Absolute from the start: a resume from another working directory finds the same files.
  scene_file = resumed ? resumed->scene_file : fs::absolute(o.scene).lexically_normal().string();
  scene_text = resumed ? resumed->scene_text : read_file(o.scene);  // read once
  scene = parse_scene(scene_text, scene_file);
  // The run's JSON files record these paths: refused up front when JSON cannot hold them.
  if (!valid_utf8(scene_file)) throw InputError(quote_token(scene_file), 0, "the scene's path is not valid UTF-8; rename it");
  for (const InputFile& input : scene.inputs)
    if (!valid_utf8(input.path)) throw InputError(scene_file, 0, quote_token(input.path) + ": a path that is not valid UTF-8; rename it");
  if (resumed) check_inputs(*resumed, scene.inputs, (fs::path(out) / "checkpoint.json").string());
  if (resumed) {
    scene.problem.dt = resumed->dt;
    scene.steps = resumed->steps_requested;
    scene.output_every = resumed->output_every;
  }
  if (scene.auto_integrator) auto_report = resolve_auto(scene, scene_file, resumed, o.dt);
}

// The caller's overrides, every number checked before it is used or converted.
void SceneRun::Impl::apply_options() {
  const RunOptions& o = options;
  double& dt = scene.problem.dt;
  if (o.dt != -1) {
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
  checkpoint_every = o.checkpoint_every > 0 ? o.checkpoint_every : (resumed ? resumed->checkpoint_every : 0);
}

void SceneRun::Impl::build() {
  problem = build_problem(scene);
  if (resumed && resumed->state.R.rows() != static_cast<Eigen::Index>(problem->num_dofs()))
    throw Error(out + "/checkpoint.json: its state does not fit the scene's surface");
  // A run that had fallen back to LU goes on with LU (the factorization is redone every step,
  // so that is all the solver carries).
  integrator = problem->integrator;
  if (resumed && resumed->simulation.statistics.fallback_step >= 0) integrator.solver = resumed->simulation.statistics.active_solver;
  // Every set-up error names the scene (what an integrator refuses at construction included).
  try {
    sim = std::make_unique<Simulation>(problem, integrator);
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {
    throw InputError(scene_file, 0, e.what());
  }
}

void SceneRun::Impl::start_directory() {
  dir.emplace(out, options.overwrite, resumed.has_value());
  t0 = std::chrono::steady_clock::now();
  const Problem& s = *problem;
  const Collisions& collisions = sim->collisions();
  st = resumed ? resumed->state : s.initial_state();
  const long resumed_step = resumed ? resumed->step : -1;
  // A resumed log keeps the regular frames' rows (an interrupted run's last frame is not an
  // uninterrupted run's) and every step's.
  const long every = scene.output_every;
  energy_log.emplace(dir->file("energy.csv"), kEnergyHeader, resumed_step, [every](long k) { return k % every == 0; });
  steps_log.emplace(dir->file("steps.csv"), kStepsHeader, resumed_step, [](long) { return true; });
  frames_log.emplace(dir->file("frames.csv"), kFramesHeader, resumed_step, [every](long k) { return k % every == 0; });
  if (scene.vtu) paraview.emplace(s, *dir, resumed ? resumed->frames : -1, scene.vtu_encoding);
  if (resumed) {
    sim->restore(resumed->simulation);
    frames = resumed->frames;
    first = resumed->step + 1;
    max_drift = resumed->max_drift;
    max_gap = resumed->max_gap;
    frame_distance = resumed->frame_distance;
    earlier_wall = resumed->wall_seconds;
  } else {
    sim->begin(st);
    frames_log->add(frame_row(0, frames, st.t));
    frames_log->flush();
    write_frame(frames++);
    energy_log->add(energy_row(0, st.t, sim->energy().ledger()));
    energy_log->flush();
    max_gap = s.max_seam_gap(st.R);
    // Exact node-obstacle distance at every frame; between frames the simulation tracks the
    // nodes in contact.
    frame_distance = collisions.empty() ? 0.0 : collisions.min_distance(st.R, st.t);
  }
  done = first - 1;
  write_summary(false);
}

void SceneRun::Impl::write_frame(long index) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%05ld", index);
  const PolygonSoup frame = problem->output_frame(st.R);
  for (const MeshFormat fmt : scene.formats) {
    const std::string path = dir->file(std::string(name) + "." + name_of(fmt));
    // An imported mesh's frames in its own format are its file with the positions changed.
    if (scene.surface_layout && scene.surface_layout->format() == fmt)
      write_file_atomically(path, scene.surface_layout->format_with(frame.positions));
    else
      write_mesh(path, frame);
  }
  if (paraview) paraview->write(index, st, frame, sim->collisions());
}

// The state and counters saved at a step's start, in a new simulation (the one the step ran in
// is mid-step), with the solver those counters say was in use (an LU fallback's).
void SceneRun::Impl::back_to(const State& before, const Simulation::Snapshot& snapshot) {
  st = before;
  IntegratorOptions solver_options = integrator;
  if (snapshot.statistics.fallback_step >= 0) solver_options.solver = snapshot.statistics.active_solver;
  sim = std::make_unique<Simulation>(problem, solver_options);
  sim->restore(snapshot);
}

// Frame number `frames` after step k, with its energy row and exact obstacle distance.
void SceneRun::Impl::frame_at(long k) {
  write_frame(frames);
  frames_log->add(frame_row(k, frames, st.t));
  frames_log->flush();
  energy_log->add(energy_row(k, st.t, sim->energy().ledger()));
  energy_log->flush();
  steps_log->flush();
  const Collisions& collisions = sim->collisions();
  if (!collisions.empty()) frame_distance = std::min(frame_distance, collisions.min_distance(st.R, st.t));
}

void SceneRun::Impl::checkpoint(long step) {
  dir->check_in_place();  // the rows flushed next go by path
  steps_log->flush();     // every row up to the checkpoint is on disk before it is
  Checkpoint c;
  c.scene_file = scene_file;
  c.scene_text = scene_text;
  c.inputs = scene.inputs;
  c.dt = scene.problem.dt;
  c.steps_requested = scene.steps;
  c.output_every = scene.output_every;
  c.checkpoint_every = checkpoint_every;
  c.step = step;
  c.frames = frames;
  c.state = st;
  c.simulation = sim->snapshot();
  c.max_drift = max_drift;
  c.max_gap = max_gap;
  c.frame_distance = frame_distance;
  c.wall_seconds = wall();
  write_checkpoint(dir->file("checkpoint.json"), c);
}

// DIR/summary.json: written when the run starts and every few frames with "complete": false
// (a long run can be inspected), and at the end with true. Always atomically, so a reader never
// sees half of one.
void SceneRun::Impl::write_summary(bool complete) {
  const Problem& s = *problem;
  const Simulation& sm = *sim;
  const Collisions& collisions = sm.collisions();
  const RunStatistics& tm = sm.statistics();
  const double w = wall();
  json j;
  j["malha_version"] = version();
  j["scene"] = scene_file;
  j["resumed_from_step"] = resumed ? json(resumed->step) : json(nullptr);
  j["surface"] = s.description;
  j["dofs"] = s.num_dofs();
  j["threads"] = threads();
  j["quadrature_points"] = s.elastic->operators().num_rows();
  j["bending"] = s.elastic->has_bending();
  j["steps"] = done;
  j["steps_requested"] = scene.steps;
  j["dt"] = scene.problem.dt;
  j["simulated_seconds"] = st.t;
  j["wall_seconds"] = w;
  j["seconds_per_step"] = done ? w / static_cast<double>(done) : 0.0;
  j["assembly_seconds"] = tm.assembly;
  j["factorization_seconds"] = tm.factorization;
  j["solve_seconds"] = tm.solve;
  j["symbolic_analyses"] = tm.symbolic_analyses;
  j["linear_solves"] = tm.linear_solves;
  j["factorizations"] = tm.factorizations;
  j["iterations"] = tm.iterations;
  j["unconverged_steps"] = tm.unconverged_steps;
  // What the stopping tests left, summed over the steps (metres), and per simulated second.
  j["solver_error_estimate"] = tm.solver_error_sum;
  j["solver_error_rate"] = st.t > 0 ? tm.solver_error_sum / st.t : 0.0;
  j["integrator"] = to_string(s.integrator.kind);
  j["auto_integrator"] = auto_report;
  // What the scene does not need and so does not pay for.
  json left_out = json::array();
  if (!s.elastic->has_bending()) left_out.push_back("bending: xi = 0, no bending term is built or evaluated");
  if (s.obstacles.empty()) left_out.push_back("collisions: no obstacles, no contact search or substeps");
  if (!s.self_contact) left_out.push_back("self-collision: off, no element pairs are searched");
  if (s.seam_pairs.empty()) left_out.push_back("seam tracking: no unwelded seam pairs");
  if (s.fixed.empty()) left_out.push_back("fixed points: none, no elimination");
  if (!auto_report.is_null() && auto_report["dt"].get<double>() > auto_report["scene_dt"].get<double>())
    left_out.push_back("time resolution: dt " + std::to_string(auto_report["dt"].get<double>()) +
                       " meets the tolerance, not the scene's " + std::to_string(auto_report["scene_dt"].get<double>()));
  j["left_out"] = left_out;
  const bool implicit = s.integrator.kind == IntegratorKind::implicit || s.integrator.kind == IntegratorKind::quasi_newton;
  j["time_scheme"] = !implicit ? json(nullptr) : json(to_string(s.integrator.time_scheme));
  j["linear_tolerance"] = s.integrator.linear_tolerance;
  // The stopping test the run used: the relative tolerance or the rate the scene stated.
  const bool rate = s.integrator.solver_error_per_second > 0;
  j["step_tolerance"] = rate ? json(nullptr) : json(s.integrator.step_tolerance);
  j["solver_error_per_second"] = rate ? json(s.integrator.solver_error_per_second) : json(nullptr);
  j["constraints"] = to_string(s.integrator.constraints);
  j["solver_requested"] = to_string(s.integrator.solver);
  j["solver"] = to_string(tm.active_solver);
  j["solver_fallback_step"] = tm.fallback_step >= 0 ? json(tm.fallback_step) : json(nullptr);
  j["mass_lumping"] = to_string(s.mass_lumping);
  j["total_mass"] = s.mass.sum();
  j["fixed_points"] = s.fixed.size();
  j["max_fixed_point_drift"] = max_drift;
  j["max_seam_gap"] = max_gap;
  j["seam_pairs"] = s.seam_pairs.size();
  j["reoriented_components"] = s.reoriented_components;
  j["kinetic_energy"] = kinetic_energy(s.mass, st.V);
  j["elastic_energy"] = s.elastic->energy(st.R);
  j["energy"] = ledger_json(sm.energy());
  j["finite"] = error.empty();
  j["interrupted"] = stopped;
  j["abandoned_step"] = abandoned_step >= 0 ? json(abandoned_step) : json(nullptr);
  j["error"] = error.empty() ? json(nullptr) : json(error);
  j["obstacles"] = collisions.obstacles().size();
  j["min_obstacle_distance"] =
      collisions.empty() ? json(nullptr) : json(std::min(frame_distance, sm.min_obstacle_distance()));
  j["substeps_taken"] = done + sm.extra_substeps();
  j["most_substeps"] = sm.most_substeps();
  j["max_substeps"] = s.max_substeps;
  j["max_step_iterations"] = s.max_step_iterations;
  j["collision_seconds"] = sm.collision_seconds();
  j["contact_projections"] = sm.projections();
  j["self_collision"] = nullptr;
  if (s.self_contact) {
    const SelfContactTotals& c = sm.self_contact();
    j["self_collision"] = {{"thickness", s.self_contact->thickness},
                           {"friction", s.self_contact->friction},
                           {"guaranteed_separation", SelfContactParameters::kGuarantee * s.self_contact->thickness},
                           {"min_separation", std::isfinite(c.min_separation) ? json(c.min_separation) : json(nullptr)},
                           {"impulses", c.impulses},
                           {"zone_rounds", c.zone_rounds},
                           {"most_close_pairs", c.most_close_pairs},
                           {"most_zone_nodes", c.most_zone_nodes},
                           {"broad_phases", c.broad_phases},
                           {"seconds", c.seconds}};
  }
  j["frames"] = frames;
  j["output_every"] = scene.output_every;
  json formats = json::array();
  for (const MeshFormat f : scene.formats) formats.push_back(name_of(f));
  if (scene.vtu) formats.push_back("vtu");
  j["frame_formats"] = formats;
  j["complete"] = complete;
  summary = j.dump(2) + "\n";
  write_file_atomically(dir->file("summary.json"), summary);
}

SceneRun::SceneRun(const RunOptions& options) : impl_(std::make_unique<Impl>(options)) {}
SceneRun::~SceneRun() = default;

SceneRun::Ending SceneRun::run(const std::function<bool()>& stop, const std::function<void(const RunProgress&)>& progress) {
  Impl& r = *impl_;
  const long every = r.scene.output_every, total = r.scene.steps;
  // With a stop, a long step is watched: it shows its progress and a stop ends it at once,
  // back at the step's start (steps_through keeps the state and counters there for that).
  if (stop) {
    r.sim->set_watch([&](const StepPosition& at) {
      if (progress) {
        RunProgress p{at.step, total, at.step - 1 + r.sim->extra_substeps() + at.substep, at.t, false, -1, {}};
        p.in_step = RunProgress::InStep{at.substep, at.substeps, at.work};
        progress(p);
      }
      return !stop();
    });
  }
  try {
    r.steps_through(stop, progress);
  } catch (const Error&) {
    // A write that failed because the directory was moved mid-write says so.
    r.dir->check_in_place();
    throw;
  }
  r.sim->set_watch({});   // it refers to this call's stop and progress
  r.dir->check_in_place();  // the rows flushed next go by path
  r.steps_log->flush();
  if (r.extra_frame && r.done % every != 0) ++r.frames;
  r.write_summary(true);
  if (!r.error.empty()) return Ending::failed;
  return r.stopped ? Ending::stopped : Ending::complete;
}

// Steps first..total with their frames, checkpoints and progress, until the end, a stop or a
// solver failure.
void SceneRun::Impl::steps_through(const std::function<bool()>& stop, const std::function<void(const RunProgress&)>& progress) {
  Impl& r = *this;
  const Problem& s = *r.problem;
  const long every = r.scene.output_every, total = r.scene.steps;
  State before;  // with a stop: the step's start, to go back to when it is abandoned
  Simulation::Snapshot snapshot;
  for (long k = r.first; k <= total; ++k) {
    Simulation& simulation = *r.sim;
    if (stop) {
      before = r.st;
      snapshot = simulation.snapshot();
    }
    try {
      simulation.advance(r.st);
    } catch (const SolverError& e) {
      r.error = e.what();
      // Mid-step (a singular system, the work bound): the summary says the state it stopped
      // at, the last whole step's, where that was kept.
      if (stop) r.back_to(before, snapshot);
      break;
    } catch (const StepAbandoned&) {
      r.stop_in_step(before, snapshot);
      break;
    }
    r.done = k;
    r.steps_log->add(step_row(k, r.st.t, simulation.last_step(), simulation.energy().ledger().residual));
    r.max_drift = std::max(r.max_drift, s.fixed.max_drift(r.st.R, r.st.t));
    r.max_gap = std::max(r.max_gap, s.max_seam_gap(r.st.R));
    r.stopped = stop && stop();
    RunProgress p{k, total, k + simulation.extra_substeps(), r.st.t, false, -1, {}};
    // Frames every output_every steps, plus the last step's (the run's end, or a stop's). That
    // last one takes the next number but is not counted in a checkpoint: a resumed run writes
    // its regular frame there, as an uninterrupted run would have.
    const bool regular = k % every == 0;
    if (regular || k == total || r.stopped) {
      r.frame_at(k);
      p.frame_written = true;
      p.frame = r.frames;
      if (regular) ++r.frames;
      else r.extra_frame = true;
      if (regular && r.frames % 5 == 0) r.write_summary(false);
    }
    if (r.checkpoint_every > 0 && (k % r.checkpoint_every == 0 || k == total || r.stopped)) r.checkpoint(k);
    if (progress) progress(p);
    if (r.stopped) break;
  }
}

// A stop inside step done + 1: the run goes back to where that step started, in a new
// simulation restored from the counters saved there (the abandoned one is mid-step), and ends
// as a stop after step `done` would: that step's frame (unless it has one), and a checkpoint.
void SceneRun::Impl::stop_in_step(const State& before, const Simulation::Snapshot& snapshot) {
  stopped = true;
  abandoned_step = done + 1;
  back_to(before, snapshot);
  // A regular frame (step 0's included) is written; any other step's frame is this stop's
  // extra frame, also after a resume from such a step (its frame and rows were dropped then).
  const bool has_frame = done % scene.output_every == 0;
  if (!has_frame) {
    frame_at(done);
    extra_frame = true;
  }
  if (checkpoint_every > 0) checkpoint(done);
}

const std::string& SceneRun::summary() const { return impl_->summary; }
const std::string& SceneRun::error() const { return impl_->error; }
const std::string& SceneRun::scene_file() const { return impl_->scene_file; }
const std::string& SceneRun::directory() const { return impl_->out; }
const Problem& SceneRun::problem() const { return *impl_->problem; }
const Simulation& SceneRun::simulation() const { return *impl_->sim; }
const State& SceneRun::state() const { return impl_->st; }
long SceneRun::first_step() const { return impl_->first; }
long SceneRun::steps_requested() const { return impl_->scene.steps; }
long SceneRun::steps_done() const { return impl_->done; }
long SceneRun::frames() const { return impl_->frames; }
bool SceneRun::checkpoints() const { return impl_->checkpoint_every > 0; }
double SceneRun::dt() const { return impl_->scene.problem.dt; }
double SceneRun::wall_seconds() const { return impl_->wall(); }
double SceneRun::max_fixed_point_drift() const { return impl_->max_drift; }
double SceneRun::max_seam_gap() const { return impl_->max_gap; }

}  // namespace malha::io
