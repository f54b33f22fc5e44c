#include "malha/io/checkpoint.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "malha/io/json_text_impl.hpp"
#include "malha/io/mesh_io.hpp"
#include "malha/io/version.hpp"

namespace malha::io {

namespace {
using json = nlohmann::json;

// Infinity (an obstacle never reached) has no JSON number: null stands for it.
json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json points(const Points& P) {
  json a = json::array();
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    for (int k = 0; k < 3; ++k) a.push_back(P(i, k));
  return a;
}
Points points(const json& a) {
  Points P(static_cast<Eigen::Index>(a.size() / 3), 3);
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    for (int k = 0; k < 3; ++k) P(i, k) = a.at(static_cast<std::size_t>(3 * i + k)).get<double>();
  return P;
}

// N x 3 finite numbers, flattened row by row, at `key` of `f`; `rows` < 0: any N >= 1. With
// `may_be_empty`, also none (a history state not taken yet).
Points points(const JsonFields& f, const std::string& key, long rows, bool may_be_empty = false) {
  const json& a = f.at(key);
  if (may_be_empty && a.is_array() && a.empty()) return Points(0, 3);
  if (!a.is_array() || a.size() % 3 != 0 || a.empty()) f.fail(key, "expected 3 N finite numbers");
  if (rows >= 0 && a.size() != static_cast<std::size_t>(3 * rows))
    f.fail(key, std::to_string(a.size() / 3) + " points for the state's " + std::to_string(rows));
  for (const json& x : a)
    if (!x.is_number() || !std::isfinite(x.get<double>())) f.fail(key, "expected 3 N finite numbers");
  return points(a);
}

const char* kLedger[] = {"kinetic", "stretch", "bending", "gravity", "loads_work", "contact_work", "net_work",
                         "handle_work", "damping_dissipated", "residual"};
double* ledger_field(EnergyLedger& e, int k) {
  double* f[] = {&e.kinetic, &e.stretch, &e.bending, &e.gravity, &e.loads_work, &e.contact_work, &e.net_work,
                 &e.handle_work, &e.damping_dissipated, &e.residual};
  return f[k];
}
}  // namespace

void write_checkpoint(const std::string& path, const Checkpoint& c) {
  const Simulation::Snapshot& s = c.simulation;
  const RunStatistics& r = s.statistics;
  json energy = {{"throughput", s.energy.throughput},
                 {"least_residual", s.energy.least_residual},
                 {"mechanical_at_least", s.energy.mechanical_at_least}};
  EnergyLedger ledger = s.energy.ledger;
  for (int k = 0; k < 10; ++k) energy[kLedger[k]] = *ledger_field(ledger, k);
  json history = {{"points", json::array()}, {"numbers", s.history.numbers}};
  for (const Points& P : s.history.points) history["points"].push_back(points(P));
  json inputs = json::array();
  for (const InputFile& in : c.inputs) inputs.push_back({{"file", in.path}, {"hash", in.hash}});
  const json j = {
      {"malha_checkpoint", 3},
      {"malha_version", version()},
      {"scene_file", c.scene_file},
      {"scene_text", c.scene_text},
      {"inputs", inputs},
      {"dt", c.dt},
      {"steps_requested", c.steps_requested},
      {"output_every", c.output_every},
      {"checkpoint_every", c.checkpoint_every},
      {"step", c.step},
      {"frames", c.frames},
      {"t", c.state.t},
      {"R", points(c.state.R)},
      {"V", points(c.state.V)},
      {"max_drift", c.max_drift},
      {"max_gap", c.max_gap},
      {"frame_distance", number(c.frame_distance)},
      {"wall_seconds", c.wall_seconds},
      {"simulation",
       {{"steps", s.steps},
        {"extra_substeps", s.extra_substeps},
        {"most_substeps", s.most_substeps},
        {"projections", s.projections},
        {"collision_seconds", s.collision_seconds},
        {"min_distance", number(s.min_distance)},
        {"self_contact",
         {{"impulses", s.self_contact.impulses},
          {"zone_rounds", s.self_contact.zone_rounds},
          {"most_close_pairs", s.self_contact.most_close_pairs},
          {"most_zone_nodes", s.self_contact.most_zone_nodes},
          {"broad_phases", s.self_contact.broad_phases},
          {"seconds", s.self_contact.seconds},
          {"min_separation", number(s.self_contact.min_separation)}}},
        {"statistics",
         {{"assembly", r.assembly},
          {"factorization", r.factorization},
          {"solve", r.solve},
          {"steps", r.steps},
          {"linear_solves", r.linear_solves},
          {"factorizations", r.factorizations},
          {"iterations", r.iterations},
          {"unconverged_steps", r.unconverged_steps},
          {"solver_error_sum", r.solver_error_sum},
          {"symbolic_analyses", r.symbolic_analyses},
          {"fallback_step", r.fallback_step},
          {"active_solver", to_string(r.active_solver)}}},
        {"history", history},
        {"energy", energy}}}};
  io::write_file_atomically(path, j.dump() + "\n");
}

Checkpoint read_checkpoint(const std::string& path) { return parse_checkpoint(io::read_file(path), path); }

Checkpoint parse_checkpoint(const std::string& text, const std::string& path) {
  const json j = parse_json(text, path);
  // Every field range-checked by its key path before it is converted or used (a checkpoint is
  // a file anyone can edit), like a scene key.
  const JsonFields f(j, "", path);
  if (!j.is_object() || f.integer("malha_checkpoint", 0, 1000) != 3)
    throw InputError(path, 0, "not a checkpoint this version of malha wrote");
  Checkpoint c;
  c.malha_version = f.string("malha_version");
  c.scene_file = f.string("scene_file");
  c.scene_text = f.string("scene_text");
  if (!f.at("inputs").is_array() || f.at("inputs").size() > 10000) f.fail("inputs", "expected an array of {file, hash}");
  for (std::size_t k = 0; k < f.at("inputs").size(); ++k) {
    const JsonFields in(f.at("inputs")[k], "inputs[" + std::to_string(k) + "].", path);
    c.inputs.push_back({in.string("file"), in.string("hash")});
    if (c.inputs.back().hash.size() != 16 || c.inputs.back().hash.find_first_not_of("0123456789abcdef") != std::string::npos)
      in.fail("hash", "expected 16 hexadecimal digits");
  }
  c.dt = f.finite("dt", 0);
  if (!(c.dt > 0)) f.fail("dt", "expected a number > 0");
  c.steps_requested = f.integer("steps_requested", 0, 100000000);
  c.output_every = f.integer("output_every", 1, 100000000);
  c.checkpoint_every = f.integer("checkpoint_every", 0, 100000000);
  c.step = f.integer("step", 0, c.steps_requested);
  // Frame 0 and one per output_every steps: the extra frame of an interrupted run is not counted.
  c.frames = f.integer("frames", 1, 1 + c.step / c.output_every);
  if (c.frames != 1 + c.step / c.output_every)
    f.fail("frames", std::to_string(c.frames) + " for " + std::to_string(c.step) + " steps of a frame every " +
                         std::to_string(c.output_every));
  c.state.t = f.finite("t", 0);
  // Substeps add up to dt only to rounding.
  if (std::fabs(c.state.t - static_cast<double>(c.step) * c.dt) > 1e-6 * std::max(c.dt, c.state.t))
    f.fail("t", "not the time of step " + std::to_string(c.step) + " at dt " + std::to_string(c.dt));
  c.state.R = points(f, "R", -1);
  c.state.V = points(f, "V", c.state.R.rows());
  c.max_drift = f.finite("max_drift", 0);
  c.max_gap = f.finite("max_gap", 0);
  c.frame_distance = f.finite_or_null("frame_distance");
  c.wall_seconds = f.finite("wall_seconds", 0);
  const JsonFields s = f.sub("simulation");
  Simulation::Snapshot& n = c.simulation;
  n.steps = s.integer("steps", c.step, c.step);
  n.extra_substeps = s.integer("extra_substeps", 0, std::numeric_limits<long>::max());
  n.most_substeps = s.integer("most_substeps", 1, std::numeric_limits<long>::max());
  n.projections = s.integer("projections", 0, std::numeric_limits<long>::max());
  n.collision_seconds = s.finite("collision_seconds", 0);
  n.min_distance = s.finite_or_null("min_distance");
  if (s.has("self_contact")) {  // absent from checkpoints written before self-contact existed
    const JsonFields sc = s.sub("self_contact");
    const long most = std::numeric_limits<long>::max();
    n.self_contact = {sc.integer("impulses", 0, most), sc.integer("zone_rounds", 0, most),
                      sc.integer("most_close_pairs", 0, most), sc.integer("most_zone_nodes", 0, most),
                      sc.integer("broad_phases", 0, most), sc.finite("seconds", 0), sc.finite_or_null("min_separation")};
  }
  const JsonFields r = s.sub("statistics");
  n.statistics.assembly = r.finite("assembly", 0);
  n.statistics.factorization = r.finite("factorization", 0);
  n.statistics.solve = r.finite("solve", 0);
  n.statistics.steps = r.integer("steps", 0, std::numeric_limits<long>::max());
  n.statistics.linear_solves = r.integer("linear_solves", 0, std::numeric_limits<long>::max());
  n.statistics.factorizations = r.integer("factorizations", 0, std::numeric_limits<long>::max());
  n.statistics.iterations = r.integer("iterations", 0, std::numeric_limits<long>::max());
  n.statistics.unconverged_steps = r.integer("unconverged_steps", 0, c.step);
  if (r.has("solver_error_sum"))  // absent from checkpoints written before it existed
    n.statistics.solver_error_sum = r.finite("solver_error_sum", 0);
  n.statistics.symbolic_analyses = static_cast<int>(r.integer("symbolic_analyses", 0, std::numeric_limits<int>::max()));
  n.statistics.fallback_step = r.integer("fallback_step", -1, c.step);
  const auto solver = from_name<LinearSolverKind>(r.string("active_solver"));
  if (!solver) r.fail("active_solver", "not a linear solver malha has");
  n.statistics.active_solver = *solver;
  const JsonFields h = s.sub("history");
  // The integrator's history holds states of the surface (BDF2's previous step): each is the
  // state's size, or the integrator would read past it, or empty: not taken yet (before the
  // first step) or not kept (the paper scheme's factor state without a reused factor). Each
  // integrator's restore_history says which may be empty.
  const json& history = h.at("points");
  if (!history.is_array() || history.size() > 16) h.fail("points", "expected at most 16 states");
  for (std::size_t k = 0; k < history.size(); ++k) {
    const json wrapped = {{std::to_string(k), history[k]}};
    n.history.points.push_back(
        points(JsonFields(wrapped, "simulation.history.points.", path), std::to_string(k), c.state.R.rows(), true));
  }
  const json& numbers = h.at("numbers");
  if (!numbers.is_array() || numbers.size() > 64) h.fail("numbers", "expected at most 64 numbers");
  for (const json& x : numbers) {
    if (!x.is_number() || !std::isfinite(x.get<double>())) h.fail("numbers", "expected finite numbers");
    n.history.numbers.push_back(x.get<double>());
  }
  const JsonFields e = s.sub("energy");
  n.energy.throughput = e.finite("throughput", 0);
  n.energy.least_residual = e.finite("least_residual");
  n.energy.mechanical_at_least = e.finite("mechanical_at_least");
  for (int k = 0; k < 10; ++k) *ledger_field(n.energy.ledger, k) = e.finite(kLedger[k]);
  return c;
}

}  // namespace malha::io
