#pragma once
// Problems for the solver tests, written as scene JSON (the format users write) and built
// through the library's public API.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include "malha/io/scene.hpp"
#include "malha/solver/problem.hpp"
#include "malha/solver/simulation.hpp"

namespace malha::testing {

/// The problem a scene text describes; relative mesh paths resolve beside `file`.
inline std::shared_ptr<const Problem> problem_from_json(const std::string& json, const std::string& file = "test.json") {
  return io::build_problem(io::parse_scene(json, file));
}

/// The options a scene text describes, to change before building.
inline ProblemOptions options_from_json(const std::string& json, const std::string& file = "test.json") {
  return io::parse_scene(json, file).problem;
}

/// `data/NAME` with every face reversed, written to the temporary directory; returns its path.
inline std::string flipped_copy(const std::string& name) {
  PolygonSoup s = io::read_mesh(std::string(MALHA_DATA_DIR) + "/" + name);
  for (std::size_t f = 0; f < s.num_faces(); ++f)
    std::reverse(s.face_vertices.begin() + s.face_start[f], s.face_vertices.begin() + s.face_start[f + 1]);
  const auto path = std::filesystem::temp_directory_path() / ("malha_flipped_" + name);
  io::write_mesh(path.string(), s);
  return path.string();
}

/// A scene run for a simulated time T (rounded to whole steps of its dt), and its problem.
struct Result {
  State state;
  std::shared_ptr<const Problem> setup;
};
inline Result run(const std::string& json, double T) {
  Result r{State{}, problem_from_json(json, "t.json")};
  Simulation sim(r.setup);
  r.state = r.setup->initial_state();
  const long steps = std::lround(T / r.setup->integrator.dt);
  for (long k = 0; k < steps; ++k) sim.advance(r.state);
  return r;
}

/// Kinetic energy 1/2 sum m |v|^2.
inline double kinetic_energy(const Problem& p, const Points& V) {
  return 0.5 * (p.mass.array() * V.rowwise().squaredNorm().array()).sum();
}

}  // namespace malha::testing
