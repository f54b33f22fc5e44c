// `malha simulate SCENE.json --out DIR`: run a scene, write frames and summary.json.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "apps/malha/commands.hpp"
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

// Output a user already has is never lost by accident: a non-empty DIR needs --overwrite, and
// then only Malha's own files (frames, summary) are replaced.
void prepare_output(const SimulateOptions& o) {
  std::error_code ec;
  if (fs::exists(o.out, ec) && !fs::is_directory(o.out, ec)) throw Error(o.out + ": exists and is not a directory");
  if (fs::is_directory(o.out, ec) && !fs::is_empty(o.out, ec)) {
    if (!o.overwrite) throw Error(o.out + ": directory is not empty (pass --overwrite to replace an earlier run)");
    for (const auto& e : fs::directory_iterator(o.out)) {
      const std::string name = e.path().filename().string();
      if ((name.rfind("frame_", 0) == 0 && (e.path().extension() == ".obj" || e.path().extension() == ".off")) ||
          name == "summary.json" || name == "energy.csv")
        fs::remove(e.path());
    }
  }
  fs::create_directories(o.out, ec);
  if (ec) throw Error(o.out + ": cannot create directory: " + ec.message());
}

void write_frame(const Problem& p, const io::Scene& scene, const std::string& dir, long index, const Points& R) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%05ld", index);
  const PolygonSoup frame = p.output_frame(R);
  for (const io::MeshFormat fmt : scene.formats)
    io::write_mesh((fs::path(dir) / (std::string(name) + "." + name_of(fmt))).string(), frame);
}

double kinetic_energy(const Eigen::VectorXd& mass, const Points& V) {
  return 0.5 * (mass.array() * V.rowwise().squaredNorm().array()).sum();
}

// DIR/energy.csv, one row per frame: the energy balance so far (EnergyBalance).
class EnergyLog {
 public:
  explicit EnergyLog(std::string path)
      : path_(std::move(path)),
        text_("step,t,kinetic,stretch,bending,gravity,loads_work,contact_work,net_work,handle_work,damping_dissipated,residual\n") {}
  void add(long step, double t, const EnergyLedger& e) {
    char row[512];
    std::snprintf(row, sizeof row, "%ld,%.9g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", step, t, e.kinetic,
                  e.stretch, e.bending, e.gravity, e.loads_work, e.contact_work, e.net_work, e.handle_work,
                  e.damping_dissipated, e.residual);
    text_ += row;
    io::write_file_atomically(path_, text_);
  }

 private:
  std::string path_, text_;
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
  if (o.dt > 0) {
    dt = o.dt;
    if (scene.duration) scene.steps = std::lround(*scene.duration / dt);  // keep the duration
  }
  if (o.steps >= 0) scene.steps = o.steps;
  if (scene.steps > 100000000) throw Error(std::to_string(scene.steps) + " steps requested: more than 1e8");
  if (o.every > 0) scene.output_every = o.every;
  const std::shared_ptr<const Problem> problem = io::build_problem(scene);
  const Problem& s = *problem;
  Simulation sim(problem);
  prepare_output(o);
  const Collisions& collisions = sim.collisions();
  State st = s.initial_state();
  const auto t0 = std::chrono::steady_clock::now();
  long frames = 0;
  sim.begin(st);
  EnergyLog energy_log((fs::path(o.out) / "energy.csv").string());
  write_frame(s, scene, o.out, frames++, st.R);
  energy_log.add(0, st.t, sim.energy().ledger());
  double max_drift = 0, max_gap = s.max_seam_gap(st.R);
  // Exact node-obstacle distance at every frame; between frames the simulation tracks the
  // nodes in contact.
  double frame_distance = collisions.empty() ? 0.0 : collisions.min_distance(st.R, st.t);
  std::string error;
  long done = 0;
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
    if (k % scene.output_every == 0 || k == scene.steps) {
      write_frame(s, scene, o.out, frames++, st.R);
      energy_log.add(k, st.t, sim.energy().ledger());
      if (!collisions.empty()) frame_distance = std::min(frame_distance, collisions.min_distance(st.R, st.t));
    }
  }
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
  j["kinetic_energy"] = kinetic_energy(s.mass, st.V);
  j["elastic_energy"] = s.elastic->energy(st.R);
  j["energy"] = ledger_json(sim.energy());
  j["finite"] = error.empty();
  j["error"] = error.empty() ? nlohmann::json(nullptr) : nlohmann::json(error);
  j["obstacles"] = collisions.obstacles().size();
  j["min_obstacle_distance"] = collisions.empty() ? nlohmann::json(nullptr) : nlohmann::json(std::min(frame_distance, sim.min_obstacle_distance()));
  j["substeps_taken"] = done + sim.extra_substeps();
  j["collision_seconds"] = sim.collision_seconds();
  j["contact_projections"] = sim.projections();
  j["frames"] = frames;
  nlohmann::json formats = nlohmann::json::array();
  for (const io::MeshFormat f : scene.formats) formats.push_back(name_of(f));
  j["frame_formats"] = formats;
  io::write_file_atomically((fs::path(o.out) / "summary.json").string(), j.dump(2) + "\n");
  if (!o.quiet)
    std::cout << s.description << ": " << done << " steps of " << dt << " s in " << wall << " s ("
              << (done ? 1e3 * wall / static_cast<double>(done) : 0.0) << " ms/step), " << frames << " frames in " << o.out
              << "\n  max fixed-point drift " << max_drift << ", max seam gap " << max_gap << "\n";
  if (!error.empty()) {
    std::cerr << "malha: " << o.scene << ": " << error << " (summary.json says how far it got)\n";
    return 3;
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
  sub->add_flag("--overwrite", o->overwrite, "replace the frames and summary of an earlier run in DIR");
  sub->add_flag("--quiet", o->quiet, "print nothing on success");
  sub->footer("Exit status: 0 on success; 2 for a bad scene, mesh or option; 3 when the run became\n"
              "singular or non-finite (summary.json is still written and says where).");
  return {sub, [o]() { return run(*o); }};
}

}  // namespace malha::app
