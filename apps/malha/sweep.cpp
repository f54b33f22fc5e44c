#include "apps/malha/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <tuple>
#include <sstream>

#include "malha/io/json_text_impl.hpp"
#include "malha/io/mesh_io.hpp"
#include "malha/io/scene.hpp"
#include "malha/solver/simulation.hpp"

namespace malha::app {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string entry_dir(const std::string& dir, int index) {
  char name[32];
  std::snprintf(name, sizeof name, "runs/%04d", index);
  return (fs::path(dir) / name).string();
}

// A generator's grid resized to `nodes` per side, every node reference moved to the same
// parameter point: index i of a direction with n0 nodes becomes i (N - 1) / (n0 - 1), or
// i N / n0 around a periodic one; it must land on a node.
void resize_grid(ProblemOptions& p, int nodes) {
  GridSpec* g = std::get_if<GridSpec>(&p.surface);
  if (!g) throw Error("--grid: the scene's surface is a mesh file; only generated grids can be refined");
  const MaterialOptions& m = p.material;
  if (!m.eta_per_node.empty() || !m.xi_per_node.empty() || !m.density_per_node.empty() || !m.damping_per_node.empty())
    throw Error("--grid: the scene gives per-node material fields, which belong to its own grid");
  const bool rows_periodic = g->kind == GridKind::torus;
  const bool cols_periodic = g->kind != GridKind::plane;
  auto map = [&](long i, int n0, bool periodic, const std::string& where) {
    const long num = periodic ? i * nodes : i * (nodes - 1);
    const long den = periodic ? n0 : n0 - 1;
    if (den <= 0 || num % den != 0)
      throw Error("--grid " + std::to_string(nodes) + ": " + where + " index " + std::to_string(i) +
                  " of the scene's grid is no node of the new one (use grids whose spacing divides the scene's)");
    return num / den;
  };
  auto move = [&](NodeRef& r) {
    if (r.by != NodeRef::By::node) return;
    r.m = map(r.m, g->rows, rows_periodic, r.key_path + " row");
    r.n = map(r.n, g->cols, cols_periodic, r.key_path + " column");
  };
  for (FixedOptions& f : p.fixed) move(f.at);
  for (ForceOptions& f : p.forces) move(f.at);
  g->rows = nodes;
  g->cols = nodes;
}

struct Built {
  io::Scene scene;
  std::shared_ptr<const Problem> problem;
};

Built build_entry(const SweepPlan& plan, const SweepEntry& e) {
  Built b{io::parse_scene(plan.scene_text, plan.scene_file), nullptr};
  b.scene.auto_integrator.reset();  // the entry names its own method and dt
  ProblemOptions& p = b.scene.problem;
  p.integrator = e.method.kind;
  p.time_scheme = e.method.scheme;
  p.dt = e.dt;
  if (e.step_tolerance > 0) {  // an entry's own tolerance replaces the scene's, a rate included
    p.step_tolerance = e.step_tolerance;
    p.solver_error_per_second = 0;
  }
  if (e.solver) p.solver = *e.solver;
  if (e.eta > 0) {
    if (!(p.material.eta[0] > 0)) throw Error("--eta: the scene's eta_11 is not > 0, so it cannot be scaled");
    const double f = e.eta / p.material.eta[0];
    for (double& v : p.material.eta) v *= f;
    for (double& v : p.material.eta_per_node) v *= f;
  }
  if (e.grid > 0) resize_grid(p, e.grid);
  b.problem = io::build_problem(b.scene);
  return b;
}

long steps_of(const SweepPlan& plan, double dt) { return std::lround(plan.duration / dt); }

}  // namespace

SweepPlan plan_sweep(const std::string& scene_file, const SweepChoices& c) {
  SweepPlan plan;
  plan.scene_file = scene_file;
  plan.scene_text = io::read_file(scene_file);
  const io::Scene scene = io::parse_scene(plan.scene_text, scene_file);
  plan.duration = c.duration ? *c.duration : (scene.duration ? *scene.duration : static_cast<double>(scene.steps) * scene.problem.dt);
  if (!(std::isfinite(plan.duration) && plan.duration > 0)) throw Error("--duration: must be a finite number > 0");
  if (c.samples < 1 || c.samples > 1000) throw Error("--samples: must be 1 to 1000");
  plan.samples = c.samples;
  auto check_dt = [&](double dt, const std::string& what) {
    if (!(std::isfinite(dt) && dt > 0)) throw Error(what + ": " + std::to_string(dt) + " is not a finite number > 0");
    const double n = plan.duration / dt;
    if (!(n <= 1e8)) throw Error(what + ": " + std::to_string(dt) + " gives more than 1e8 steps");
    const long steps = std::lround(n);
    if (steps < plan.samples || std::abs(n - static_cast<double>(steps)) > 1e-6 * n || steps % plan.samples != 0)
      throw Error(what + ": " + std::to_string(dt) + " does not divide the duration " + std::to_string(plan.duration) +
                  " s into " + std::to_string(plan.samples) + " equal sample intervals of whole steps");
  };
  std::vector<SweepMethod> methods = c.methods;
  if (methods.empty())
    for (const char* m : {"explicit", "paper", "implicit", "implicit:bdf2", "quasi_newton", "quasi_newton:bdf2"})
      methods.push_back(parse_sweep_method(m));
  std::vector<double> dts = c.dts.empty() ? std::vector<double>{scene.problem.dt} : c.dts;
  for (const double dt : dts) check_dt(dt, "--dt");
  std::vector<int> grids = c.grids.empty() ? std::vector<int>{0} : c.grids;
  // 0 is the scene's own grid: named by its size among others, so the finest is the finest.
  if (grids.size() > 1)
    if (const GridSpec* g = std::get_if<GridSpec>(&scene.problem.surface))
      for (int& n : grids)
        if (n == 0) n = g->rows;
  for (const int g : grids)
    if (g != 0 && (g < 3 || g > 4096)) throw Error("--grid: " + std::to_string(g) + " is not 3 to 4096 nodes per side");
  const std::vector<double> etas = c.etas.empty() ? std::vector<double>{0.0} : c.etas;
  for (const double e : etas)
    if (e != 0 && !(std::isfinite(e) && e > 0)) throw Error("--eta: " + std::to_string(e) + " is not a finite number > 0");
  std::vector<std::optional<LinearSolverKind>> solvers;
  for (const LinearSolverKind s : c.solvers) solvers.emplace_back(s);
  if (solvers.empty()) solvers.emplace_back(std::nullopt);
  for (const double eta : etas)
    for (const int grid : grids)
      for (const auto& solver : solvers)
        for (const SweepMethod& m : methods)
          for (const double dt : dts) {
            SweepEntry e;
            e.index = static_cast<int>(plan.entries.size());
            e.method = m;
            e.dt = dt;
            e.grid = grid;
            e.eta = eta;
            e.solver = solver;
            plan.entries.push_back(e);
          }
  if (c.reference) {
    const double ref_dt = c.reference_dt > 0 ? c.reference_dt : *std::min_element(dts.begin(), dts.end()) / 4;
    check_dt(ref_dt, "--reference-dt");
    check_dt(2 * ref_dt, "--reference-dt (twice it, the check run)");
    const int finest = *std::max_element(grids.begin(), grids.end());
    for (const double eta : etas)
      for (const char* role : {"reference", "reference_check"}) {
        SweepEntry e;
        e.index = static_cast<int>(plan.entries.size());
        e.role = role;
        e.method = c.reference_method;
        e.dt = std::string(role) == "reference" ? ref_dt : 2 * ref_dt;
        e.grid = finest;
        e.eta = eta;
        e.step_tolerance = 1e-10;
        plan.entries.push_back(e);
      }
  }
  // Every entry must build (a grid that cannot take the scene's nodes, a method the scene's
  // terms refuse is an error of the sweep, found before anything runs).
  std::set<std::tuple<int, double, IntegratorKind, TimeScheme, std::optional<LinearSolverKind>>> checked;
  for (const SweepEntry& e : plan.entries)
    if (checked.insert({e.grid, e.eta, e.method.kind, e.method.scheme, e.solver}).second) {
      try {
        const Built b = build_entry(plan, e);
        check_integrator_inputs(*b.problem, b.problem->integrator);
      } catch (const InputError&) {
        throw;
      } catch (const Error& err) {
        throw Error(scene_file + ": " + e.method.name() + (e.grid ? ", grid " + std::to_string(e.grid) : "") + ": " + err.what());
      }
    }
  return plan;
}

json plan_to_json(const SweepPlan& plan) {
  json entries = json::array();
  for (const SweepEntry& e : plan.entries)
    entries.push_back({{"index", e.index},
                       {"role", e.role},
                       {"method", e.method.name()},
                       {"dt", e.dt},
                       {"grid", e.grid},
                       {"eta", e.eta},
                       {"solver", e.solver ? json(to_string(*e.solver)) : json(nullptr)},
                       {"step_tolerance", e.step_tolerance}});
  return {{"malha_sweep", 1}, {"scene_file", plan.scene_file}, {"scene_text", plan.scene_text},
          {"duration", plan.duration}, {"samples", plan.samples}, {"entries", entries}};
}

SweepPlan read_plan(const std::string& dir) {
  const std::string file = (fs::path(dir) / "manifest.json").string();
  const std::string text = io::read_file(file);
  const json j = io::parse_json(text, file);
  try {
    if (!j.is_object() || j.value("malha_sweep", 0) != 1) throw Error("not a sweep manifest (no \"malha_sweep\": 1)");
    SweepPlan p;
    p.scene_file = j.at("scene_file").get<std::string>();
    p.scene_text = j.at("scene_text").get<std::string>();
    p.duration = j.at("duration").get<double>();
    p.samples = j.at("samples").get<int>();
    if (!(p.duration > 0) || p.samples < 1) throw Error("duration and samples must be positive");
    for (const json& e : j.at("entries")) {
      SweepEntry x;
      x.index = e.at("index").get<int>();
      if (x.index != static_cast<int>(p.entries.size())) throw Error("entries out of order");
      x.role = e.at("role").get<std::string>();
      x.method = parse_sweep_method(e.at("method").get<std::string>());
      x.dt = e.at("dt").get<double>();
      if (!(x.dt > 0)) throw Error("entry " + std::to_string(x.index) + ": dt must be > 0");
      x.grid = e.at("grid").get<int>();
      x.eta = e.at("eta").get<double>();
      if (!e.at("solver").is_null()) {
        const std::string s = e.at("solver").get<std::string>();
        bool found = false;
        for (const auto& [kind, name] : EnumNames<LinearSolverKind>::table)
          if (s == name) x.solver = kind, found = true;
        if (!found) throw Error("entry " + std::to_string(x.index) + ": unknown solver '" + s.substr(0, 40) + "'");
      }
      x.step_tolerance = e.at("step_tolerance").get<double>();
      const std::string at = "entry " + std::to_string(x.index) + ": ";
      if (x.role != "run" && x.role != "reference" && x.role != "reference_check") throw Error(at + "unknown role '" + x.role.substr(0, 40) + "'");
      if (x.grid != 0 && (x.grid < 3 || x.grid > 4096)) throw Error(at + "grid must be 0 or 3 to 4096");
      if (!(x.eta >= 0 && std::isfinite(x.eta)) || !(x.step_tolerance >= 0 && x.step_tolerance < 1))
        throw Error(at + "eta and step_tolerance must be finite and >= 0");
      const double n = p.duration / x.dt;
      if (!(n <= 1e8) || std::lround(n) < p.samples || std::lround(n) % p.samples != 0)
        throw Error(at + "dt does not divide the duration into the samples (or gives more than 1e8 steps)");
      p.entries.push_back(x);
    }
    if (p.entries.empty()) throw Error("no entries");
    if (p.samples > 1000) throw Error("samples must be 1 to 1000");
    return p;
  } catch (const json::exception& e) {
    throw Error(file + ": " + e.what());
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {
    throw Error(file + ": " + e.what());
  }
}

bool sweep_entry_done(const std::string& dir, int index) { return fs::exists(fs::path(entry_dir(dir, index)) / "result.json"); }

void run_sweep_entry(const SweepPlan& plan, const std::string& dir, int index) {
  if (index < 0 || index >= static_cast<int>(plan.entries.size()))
    throw Error("--index " + std::to_string(index) + ": the sweep has entries 0 to " + std::to_string(plan.entries.size() - 1));
  const SweepEntry& e = plan.entries[static_cast<std::size_t>(index)];
  const std::string out = entry_dir(dir, index);
  fs::create_directories(out);
  fs::remove(fs::path(out) / "result.json");  // written last: until then the entry has no result
  json r = plan_to_json(SweepPlan{"", "", plan.duration, plan.samples, {e}})["entries"][0];
  const Built b = build_entry(plan, e);
  const Problem& p = *b.problem;
  // Dimensionless dt of the stability map: dt over the time a stretch wave takes to cross one
  // node spacing, h sqrt(mu / eta).
  const double eta = b.scene.problem.material.eta[0], mu = b.scene.problem.material.density;
  const double h = p.grid ? std::min(p.grid->h1, p.grid->h2) : std::nan("");
  r["eta"] = eta;
  r["h"] = h;
  r["dimensionless_dt"] = e.dt / (h * std::sqrt(mu / eta));
  r["grid"] = p.grid ? p.grid->spec.rows : 0;
  r["node_rows"] = p.grid ? p.grid->node_rows : static_cast<int>(p.num_dofs());
  r["node_cols"] = p.grid ? p.grid->node_cols : 1;
  // The positions compared: the grid's nodes (parameter points common to refined grids), or
  // every vertex of a mesh.
  std::vector<std::uint32_t> nodes = p.grid ? p.grid->node_vertex : std::vector<std::uint32_t>();
  if (!p.grid)
    for (std::uint32_t v = 0; v < p.num_dofs(); ++v) nodes.push_back(v);
  const Points& rest = p.rest;
  const double size = std::max(1e-3, (rest.colwise().maxCoeff() - rest.colwise().minCoeff()).norm());
  const long steps = steps_of(plan, e.dt), every = steps / plan.samples;
  std::string trajectory;
  std::vector<double> times;
  bool finite = true, bounded = true;
  std::string message;
  long failed_step = -1, done = 0;
  const auto t0 = std::chrono::steady_clock::now();
  Simulation sim(b.problem);
  State s = p.initial_state();
  sim.begin(s);
  for (long k = 1; k <= steps; ++k) {
    try {
      sim.advance(s);
    } catch (const SolverError& err) {
      finite = false;
      message = err.what();
      failed_step = k;
      break;
    }
    done = k;
    if (k % every == 0) {
      const Eigen::RowVector3d centroid = s.R.colwise().mean();
      if ((s.R.rowwise() - centroid).rowwise().norm().maxCoeff() > 10 * size) {
        bounded = false;
        message = "step " + std::to_string(k) + ": a node is more than ten times the surface's size from its centroid";
        failed_step = k;
        break;
      }
      times.push_back(s.t);
      for (const std::uint32_t v : nodes)
        trajectory.append(reinterpret_cast<const char*>(Eigen::RowVector3d(s.R.row(v)).data()), 3 * sizeof(double));
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const RunStatistics& st = sim.statistics();
  r["solver"] = to_string(st.active_solver);
  r["wall_seconds"] = wall;
  r["steps"] = done;
  r["steps_requested"] = steps;
  r["substeps"] = done + sim.extra_substeps();
  r["linear_solves"] = st.linear_solves;
  r["factorizations"] = st.factorizations;
  r["iterations"] = st.iterations;
  r["unconverged_steps"] = st.unconverged_steps;
  const EnergyBalance::Snapshot energy = sim.energy().snapshot();
  r["energy_checked"] = sim.energy().checked();
  r["energy_residual"] = energy.ledger.residual;
  r["energy_throughput"] = energy.throughput;
  r["finite"] = finite;
  r["bounded"] = bounded;
  r["failed_step"] = failed_step >= 0 ? json(failed_step) : json(nullptr);
  r["message"] = message;
  r["sample_times"] = times;
  r["nodes"] = nodes.size();
  io::write_file_atomically((fs::path(out) / "trajectory.f64").string(), trajectory);
  io::write_file_atomically((fs::path(out) / "result.json").string(), r.dump(1) + "\n");  // last: the entry is done
}

namespace {

struct Loaded {
  json result;
  std::vector<double> xyz;  // samples x nodes x 3
};

std::optional<Loaded> load_entry(const std::string& dir, int index) {
  if (!sweep_entry_done(dir, index)) return std::nullopt;
  const fs::path d = entry_dir(dir, index);
  Loaded l;
  const std::string file = (d / "result.json").string();
  l.result = io::parse_json(io::read_file(file), file);
  std::size_t expect = 0;
  try {
    // Sizes and names checked before they index or reach results.csv (a result is a file
    // anyone can edit): rows and columns as a sweep's grids have them, a known solver.
    const io::JsonFields f(l.result, "", file);
    const long rows = f.integer("node_rows", 2, 1L << 20), cols = f.integer("node_cols", 2, 1L << 20);
    const std::size_t nodes = static_cast<std::size_t>(f.integer("nodes", 4, 1L << 40));
    if (rows * cols != static_cast<long>(nodes)) f.fail("nodes", "is not node_rows x node_cols");
    if (!from_name<LinearSolverKind>(f.string("solver"))) f.fail("solver", "not a solver malha has");
    if (!f.at("sample_times").is_array()) f.fail("sample_times", "expected an array of times");
    for (const json& t : f.at("sample_times"))
      if (!t.is_number() || !std::isfinite(t.get<double>())) f.fail("sample_times", "expected an array of finite times");
    for (const char* key : {"finite", "bounded", "energy_checked"}) (void)l.result.at(key).get<bool>();
    for (const char* key : {"wall_seconds", "energy_residual", "energy_throughput", "eta"}) (void)l.result.at(key).get<double>();
    for (const char* key : {"steps", "substeps", "linear_solves", "factorizations", "iterations", "unconverged_steps"})
      (void)l.result.at(key).get<long>();
    (void)l.result.at("grid").get<int>();
    (void)l.result.at("solver").get<std::string>();
    (void)l.result.at("message").get<std::string>();
    (void)l.result.at("failed_step");
    (void)l.result.at("dimensionless_dt");
    expect = l.result.at("sample_times").size() * nodes * 3;
  } catch (const json::exception& e) {
    throw Error(file + ": " + e.what());
  }
  const std::string bytes = io::read_file((d / "trajectory.f64").string());
  if (bytes.size() != expect * sizeof(double)) throw Error((d / "trajectory.f64").string() + ": size does not match result.json");
  l.xyz.resize(expect);
  if (expect) std::memcpy(l.xyz.data(), bytes.data(), bytes.size());
  return l;
}

// RMS and largest node distance between a run and a reference over the samples both have, at
// the run's nodes (each a node of the reference's finer grid). nullopt when nothing matches.
struct Difference {
  double rms = 0, max = 0;
};
std::optional<Difference> difference(const Loaded& a, const Loaded& ref) {
  const std::size_t samples = std::min(a.result["sample_times"].size(), ref.result["sample_times"].size());
  const long ar = a.result["node_rows"], ac = a.result["node_cols"], rr = ref.result["node_rows"], rc = ref.result["node_cols"];
  if (samples == 0 || a.result["sample_times"].size() < ref.result["sample_times"].size()) return std::nullopt;
  auto ratio = [](long coarse, long fine) { return coarse == fine ? 1L : (coarse > 1 && (fine - 1) % (coarse - 1) == 0 ? (fine - 1) / (coarse - 1) : 0L); };
  const long fr = ratio(ar, rr), fc = ratio(ac, rc);
  if (fr == 0 || fc == 0) return std::nullopt;
  Difference d;
  double sum = 0;
  long count = 0;
  const std::size_t an = static_cast<std::size_t>(ar * ac), rn = static_cast<std::size_t>(rr * rc);
  for (std::size_t k = 0; k < samples; ++k)
    for (long i = 0; i < ar; ++i)
      for (long j = 0; j < ac; ++j) {
        const double* x = &a.xyz[3 * (k * an + static_cast<std::size_t>(i * ac + j))];
        const double* y = &ref.xyz[3 * (k * rn + static_cast<std::size_t>(i * fr * rc + j * fc))];
        const double e2 = (x[0] - y[0]) * (x[0] - y[0]) + (x[1] - y[1]) * (x[1] - y[1]) + (x[2] - y[2]) * (x[2] - y[2]);
        sum += e2;
        d.max = std::max(d.max, std::sqrt(e2));
        ++count;
      }
  d.rms = std::sqrt(sum / static_cast<double>(count));
  return d;
}

std::string csv_text(const std::string& s) {
  std::string q = "\"";
  for (const char c : s.substr(0, 300)) {
    if (c == '"') q += "\"\"";
    else if (c == '\n' || c == '\r') q += ' ';
    else q += c;
  }
  return q + "\"";
}

std::string exact(double v) {  // the shortest text that reads back to the same double
  char b[40];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(b, sizeof b, "%.*g", digits, v);
    if (std::strtod(b, nullptr) == v) break;
  }
  return b;
}

std::string number(double v) {
  if (!std::isfinite(v)) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

}  // namespace

int collect_sweep(const std::string& dir) {
  const SweepPlan plan = read_plan(dir);
  std::vector<std::optional<Loaded>> all;
  for (const SweepEntry& e : plan.entries) all.push_back(load_entry(dir, e.index));
  // The reference of each stiffness, and how far it is from its check run at twice its dt.
  std::map<double, std::pair<int, int>> refs;  // eta -> (reference, check)
  for (const SweepEntry& e : plan.entries) {
    if (e.role == "reference") refs[e.eta].first = e.index + 1;
    if (e.role == "reference_check") refs[e.eta].second = e.index + 1;
  }
  std::string csv =
      "index,role,method,integrator,time_scheme,dt,grid,eta,solver,dimensionless_dt,wall_seconds,steps,substeps,linear_solves,"
      "factorizations,iterations,unconverged_steps,error_rms,error_max,reference_uncertainty,energy_residual,energy_drift,"
      "finite,bounded,failed_step,message\n";
  int missing = 0;
  for (const SweepEntry& e : plan.entries) try {
    const std::optional<Loaded>& l = all[static_cast<std::size_t>(e.index)];
    const bool implicit = e.method.kind == IntegratorKind::implicit || e.method.kind == IntegratorKind::quasi_newton;
    std::string row = std::to_string(e.index) + "," + e.role + "," + e.method.name() + "," + to_string(e.method.kind) + "," +
                      (implicit ? to_string(e.method.scheme) : std::string("")) + "," + exact(e.dt) + ",";
    if (!l) {
      ++missing;
      csv += row + std::to_string(e.grid) + "," + number(e.eta) + ",,,,,,,,,,,,,,,,,,\"no result: not run yet\"\n";
      continue;
    }
    const json& r = l->result;
    double rms = NAN, max = NAN, uncertainty = NAN;
    const auto it = refs.find(e.eta);
    if (it != refs.end() && it->second.first && all[static_cast<std::size_t>(it->second.first - 1)]) {
      const Loaded& ref = *all[static_cast<std::size_t>(it->second.first - 1)];
      // A reference that did not run to the end measures nothing.
      const bool complete = ref.result.at("finite").get<bool>() && ref.result.at("bounded").get<bool>() &&
                            ref.result.at("sample_times").size() == static_cast<std::size_t>(plan.samples);
      if (complete && r["finite"].get<bool>() && r["bounded"].get<bool>())
        if (const std::optional<Difference> d = difference(*l, ref)) rms = d->rms, max = d->max;
      if (complete && it->second.second && all[static_cast<std::size_t>(it->second.second - 1)])
        if (const std::optional<Difference> d = difference(*all[static_cast<std::size_t>(it->second.second - 1)], ref))
          uncertainty = d->rms;
    }
    const double throughput = r["energy_throughput"].get<double>();
    const double drift = r["energy_checked"].get<bool>() && throughput > 0 ? r["energy_residual"].get<double>() / throughput : NAN;
    row += std::to_string(r["grid"].get<int>()) + "," + number(r["eta"].get<double>()) + "," + r["solver"].get<std::string>() + "," +
           number(r["dimensionless_dt"].is_number() ? r["dimensionless_dt"].get<double>() : NAN) + "," +
           number(r["wall_seconds"].get<double>()) + "," + std::to_string(r["steps"].get<long>()) + "," +
           std::to_string(r["substeps"].get<long>()) + "," + std::to_string(r["linear_solves"].get<long>()) + "," +
           std::to_string(r["factorizations"].get<long>()) + "," + std::to_string(r["iterations"].get<long>()) + "," +
           std::to_string(r["unconverged_steps"].get<long>()) + "," + number(rms) + "," + number(max) + "," + number(uncertainty) +
           "," + number(r["energy_residual"].get<double>()) + "," + number(drift) + "," +
           (r["finite"].get<bool>() ? "true" : "false") + "," + (r["bounded"].get<bool>() ? "true" : "false") + "," +
           (r["failed_step"].is_null() ? std::string("") : std::to_string(r["failed_step"].get<long>())) + "," +
           csv_text(r["message"].get<std::string>()) + "\n";
    csv += row;
  } catch (const json::exception& x) {
    throw Error(entry_dir(dir, e.index) + "/result.json: " + x.what());
  }
  io::write_file_atomically((fs::path(dir) / "results.csv").string(), csv);
  return missing;
}

}  // namespace malha::app
