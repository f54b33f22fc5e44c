#include "malha/io/checkpoint.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "malha/io/mesh_io.hpp"

namespace malha::io {

namespace {
using json = nlohmann::json;

// Infinity (an obstacle never reached) has no JSON number: null stands for it.
json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
double number(const json& j) { return j.is_null() ? std::numeric_limits<double>::infinity() : j.get<double>(); }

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
  const json j = {
      {"malha_checkpoint", 2},
      {"scene_file", c.scene_file},
      {"scene_text", c.scene_text},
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
        {"statistics",
         {{"assembly", r.assembly},
          {"factorization", r.factorization},
          {"solve", r.solve},
          {"steps", r.steps},
          {"linear_solves", r.linear_solves},
          {"factorizations", r.factorizations},
          {"iterations", r.iterations},
          {"unconverged_steps", r.unconverged_steps},
          {"symbolic_analyses", r.symbolic_analyses},
          {"fallback_step", r.fallback_step},
          {"active_solver", to_string(r.active_solver)}}},
        {"history", history},
        {"energy", energy}}}};
  io::write_file_atomically(path, j.dump() + "\n");
}

Checkpoint read_checkpoint(const std::string& path) {
  const std::string text = io::read_file(path);
  try {
    const json j = json::parse(text);
    if (j.at("malha_checkpoint").get<int>() != 2) throw InputError(path, 0, "not a checkpoint this version of malha wrote");
    Checkpoint c;
    c.scene_file = j.at("scene_file").get<std::string>();
    c.scene_text = j.at("scene_text").get<std::string>();
    c.dt = j.at("dt").get<double>();
    c.steps_requested = j.at("steps_requested").get<long>();
    c.output_every = j.at("output_every").get<long>();
    c.checkpoint_every = j.at("checkpoint_every").get<long>();
    c.step = j.at("step").get<long>();
    c.frames = j.at("frames").get<long>();
    c.state.t = j.at("t").get<double>();
    c.state.R = points(j.at("R"));
    c.state.V = points(j.at("V"));
    c.max_drift = j.at("max_drift").get<double>();
    c.max_gap = j.at("max_gap").get<double>();
    c.frame_distance = number(j.at("frame_distance"));
    c.wall_seconds = j.at("wall_seconds").get<double>();
    const json& s = j.at("simulation");
    Simulation::Snapshot& n = c.simulation;
    n.steps = s.at("steps").get<long>();
    n.extra_substeps = s.at("extra_substeps").get<long>();
    n.most_substeps = s.at("most_substeps").get<long>();
    n.projections = s.at("projections").get<long>();
    n.collision_seconds = s.at("collision_seconds").get<double>();
    n.min_distance = number(s.at("min_distance"));
    const json& r = s.at("statistics");
    n.statistics.assembly = r.at("assembly").get<double>();
    n.statistics.factorization = r.at("factorization").get<double>();
    n.statistics.solve = r.at("solve").get<double>();
    n.statistics.steps = r.at("steps").get<long>();
    n.statistics.linear_solves = r.at("linear_solves").get<long>();
    n.statistics.factorizations = r.at("factorizations").get<long>();
    n.statistics.iterations = r.at("iterations").get<long>();
    n.statistics.unconverged_steps = r.at("unconverged_steps").get<long>();
    n.statistics.symbolic_analyses = r.at("symbolic_analyses").get<int>();
    n.statistics.fallback_step = r.at("fallback_step").get<long>();
    const auto solver = from_name<LinearSolverKind>(r.at("active_solver").get<std::string>());
    if (!solver) throw InputError(path, 0, "unknown solver in the checkpoint");
    n.statistics.active_solver = *solver;
    const json& h = s.at("history");
    for (const json& P : h.at("points")) {
      if (!P.is_array() || P.size() % 3 != 0) throw InputError(path, 0, "the checkpoint is damaged");
      n.history.points.push_back(points(P));
    }
    n.history.numbers = h.at("numbers").get<std::vector<double>>();
    const json& e = s.at("energy");
    n.energy.throughput = e.at("throughput").get<double>();
    n.energy.least_residual = e.at("least_residual").get<double>();
    n.energy.mechanical_at_least = e.at("mechanical_at_least").get<double>();
    for (int k = 0; k < 10; ++k) *ledger_field(n.energy.ledger, k) = e.at(kLedger[k]).get<double>();
    if (c.state.R.rows() != c.state.V.rows() || c.step < 0 || c.frames < 1 || !(c.dt > 0))
      throw InputError(path, 0, "the checkpoint is damaged");
    return c;
  } catch (const json::exception& e) {
    throw InputError(path, 0, std::string("not a readable checkpoint: ") + e.what());
  }
}

}  // namespace malha::io
