#pragma once
// Sweeps: the product of integrators, time steps, grids, stiffnesses and linear solvers on one
// scene, each run independent of the others (so a job array can spread them over machines),
// then measured against a converged reference run of the same sweep.
//  - plan: DIR/manifest.json lists every entry (and the scene's text, so the runs are the same
//    wherever they run);
//  - run: one entry by index writes DIR/runs/NNNN/result.json (costs, counters, energy, how it
//    ended) and trajectory.f64 (node positions at the sample times), atomically;
//  - collect: DIR/results.csv, one row per entry with its error against the reference.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "malha/io/sweep_results.hpp"
#include "malha/solver/integrators/integrator_options.hpp"
#include "malha/solver/linear/linear_solver.hpp"

namespace malha::app {

using io::SweepMethod;
using io::parse_sweep_method;
using io::SweepRow;
using io::read_sweep_results;
using io::cheapest_within;

struct SweepEntry {
  int index = 0;
  /// "run", or the two reference runs: "reference" (the finest) and "reference_check" (twice
  /// its dt, whose difference from it bounds the reference's own error).
  std::string role = "run";
  SweepMethod method;
  double dt = 0;
  int grid = 0;     ///< nodes per side for a generator's grid; 0: the scene's
  double eta = 0;   ///< eta_11 the material is scaled to; 0: the scene's
  std::optional<LinearSolverKind> solver;  ///< nullopt: the scene's
  double step_tolerance = 0;               ///< 0: the scene's
};

struct SweepPlan {
  std::string scene_file, scene_text;
  double duration = 0;  ///< simulated seconds of every run
  int samples = 4;      ///< positions compared at k duration / samples, k = 1..samples
  std::vector<SweepEntry> entries;
};

/// What the command line chose.
struct SweepChoices {
  std::vector<SweepMethod> methods;
  std::vector<double> dts, etas;
  std::vector<int> grids;
  std::vector<LinearSolverKind> solvers;
  std::optional<double> duration;
  int samples = 4;
  bool reference = true;
  /// The reference's dt; 0: a quarter of the smallest dt in the sweep.
  double reference_dt = 0;
  SweepMethod reference_method{IntegratorKind::implicit, TimeScheme::bdf2};
};

/// The entries for a scene: every run of the product, and, with choices.reference, the two
/// reference runs per stiffness on the finest grid. Throws Error when a dt does not divide the
/// duration into the samples, or a grid cannot take the scene's node references.
SweepPlan plan_sweep(const std::string& scene_file, const SweepChoices& choices);

nlohmann::json plan_to_json(const SweepPlan& plan);
/// Reads DIR/manifest.json. Throws Error naming the file and key when it is not a sweep's.
SweepPlan read_plan(const std::string& dir);

/// Runs entry `index` of the plan into DIR/runs/NNNN/ (an entry whose result exists is run
/// again). A run that diverges or is refused is a result, not an error.
void run_sweep_entry(const SweepPlan& plan, const std::string& dir, int index);
/// Whether entry `index` has its result in DIR.
bool sweep_entry_done(const std::string& dir, int index);

/// Reads every entry's result and writes DIR/results.csv; returns the number of entries
/// without a result (they get a row that says so).
int collect_sweep(const std::string& dir);

}  // namespace malha::app
