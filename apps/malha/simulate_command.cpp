// `malha simulate SCENE.json --out DIR`: run a scene, write frames and summary.json.
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "apps/malha/commands.hpp"
#include "apps/malha/run_directory.hpp"
#include "io/mesh_io.hpp"
#include "io/scene.hpp"
#include "solver/simulation.hpp"

namespace malha::app {

namespace {

namespace fs = std::filesystem;

struct SimulateOptions {
  std::string scene, out;
  long steps = -1, every = -1;
  double dt = -1;
  bool overwrite = false, quiet = false;
};

// SIGINT and SIGTERM end a run after the step in progress: its frame and a summary that says
// so are written (exit 130 / 143) instead of the process dying mid-run.
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int sig) { g_signal = sig; }

void write_frame(const Problem& p, const io::Scene& scene, RunDirectory& dir, long index, const Points& R) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%05ld", index);
  const PolygonSoup frame = p.output_frame(R);
  for (const io::MeshFormat fmt : scene.formats) io::write_mesh(dir.file(std::string(name) + "." + name_of(fmt)), frame);
}

double kinetic_energy(const Eigen::VectorXd& mass, const Points& V) {
  return 0.5 * (mass.array() * V.rowwise().squaredNorm().array()).sum();
}

// DIR/energy.csv, one row per frame: the energy balance so far (EnergyBalance), appended a
// whole row at a time.
class EnergyLog {
 public:
  explicit EnergyLog(std::string path) : path_(std::move(path)) {
    io::write_file_atomically(path_, "step,t,kinetic,stretch,bending,gravity,loads_work,contact_work,net_work,handle_work,"
                                     "damping_dissipated,residual\n");
  }
  void add(long step, double t, const EnergyLedger& e) {
    char row[512];
    std::snprintf(row, sizeof row, "%ld,%.9g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", step, t, e.kinetic,
                  e.stretch, e.bending, e.gravity, e.loads_work, e.contact_work, e.net_work, e.handle_work,
                  e.damping_dissipated, e.residual);
    io::append_to_file(path_, row);
  }

 private:
  std::string path_;
};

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
  io::Scene scene = io::read_scene(o.scene);
  double& dt = scene.problem.dt;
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
  const std::shared_ptr<const Problem> problem = io::build_problem(scene);
  const Problem& s = *problem;
  Simulation sim(problem);
  // Only now, with the scene read and its problem built, may an earlier run's files go.
  RunDirectory dir(o.out, o.overwrite);
  const Collisions& collisions = sim.collisions();
  State st = s.initial_state();
  const auto t0 = std::chrono::steady_clock::now();
  long frames = 0;
  sim.begin(st);
  EnergyLog energy_log(dir.file("energy.csv"));
  write_frame(s, scene, dir, frames++, st.R);
  energy_log.add(0, st.t, sim.energy().ledger());
  double max_drift = 0, max_gap = s.max_seam_gap(st.R);
  // Exact node-obstacle distance at every frame; between frames the simulation tracks the
  // nodes in contact.
  double frame_distance = collisions.empty() ? 0.0 : collisions.min_distance(st.R, st.t);
  std::string error;
  long done = 0;
  g_signal = 0;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  for (long k = 1; k <= scene.steps; ++k) {
    try {
      sim.advance(st);
    } catch (const SolverError& e) {
      error = e.what();
      break;
    }
    done = k;
    max_drift = std::max(max_drift, s.fixed.max_drift(st.R, st.t));
    max_gap = std::max(max_gap, s.max_seam_gap(st.R));
    if (k % scene.output_every == 0 || k == scene.steps || g_signal) {
      write_frame(s, scene, dir, frames++, st.R);
      energy_log.add(k, st.t, sim.energy().ledger());
      if (!collisions.empty()) frame_distance = std::min(frame_distance, collisions.min_distance(st.R, st.t));
    }
    if (g_signal) break;
  }
  const int interrupted = g_signal;
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const RunStatistics& tm = sim.statistics();
  nlohmann::json j;
  j["scene"] = o.scene;
  j["surface"] = s.description;
  j["dofs"] = s.num_dofs();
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
  j["unconverged_steps"] = tm.unconverged_steps;
  j["integrator"] = to_string(s.integrator.kind);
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
  nlohmann::json formats = nlohmann::json::array();
  for (const io::MeshFormat f : scene.formats) formats.push_back(name_of(f));
  j["frame_formats"] = formats;
  io::write_file_atomically(dir.file("summary.json"), j.dump(2) + "\n");
  if (!o.quiet)
    std::cout << s.description << ": " << done << " steps of " << dt << " s in " << wall << " s ("
              << (done ? 1e3 * wall / static_cast<double>(done) : 0.0) << " ms/step), " << frames << " frames in " << o.out
              << "\n  max fixed-point drift " << max_drift << ", max seam gap " << max_gap << "\n";
  if (!error.empty()) {
    std::cerr << "malha: " << o.scene << ": " << error << " (summary.json says how far it got)\n";
    return 3;
  }
  if (interrupted) {
    std::cerr << "malha: " << o.scene << ": interrupted by signal " << interrupted << " after step " << done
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
  sub->add_option("SCENE", o->scene, "scene file (.json); see data/scenes/")->required();
  sub->add_option("--out", o->out, "output directory (created; must be empty unless --overwrite)")->required();
  sub->add_option("--steps", o->steps, "number of time steps (overrides the scene)")->check(CLI::NonNegativeNumber);
  sub->add_option("--dt", o->dt, "time step in seconds (overrides the scene; a scene's duration is kept)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--every", o->every, "write a frame every K steps (overrides the scene)")->check(CLI::PositiveNumber);
  sub->add_flag("--overwrite", o->overwrite,
                "replace an earlier run in DIR: exactly the files its manifest lists (a user's files stay)");
  sub->add_flag("--quiet", o->quiet, "print nothing on success");
  sub->footer("Exit status: 0 on success; 2 for a bad scene, mesh or option, or an output directory in\n"
              "use; 3 when the run became singular, non-finite or diverged (by its motion or its energy\n"
              "balance; summary.json is still written and says where); 130 / 143 after SIGINT / SIGTERM\n"
              "(the run stops after the step in progress, writes its frame and a summary that says so).");
  return {sub, [o]() { return run(*o); }};
}

}  // namespace malha::app
