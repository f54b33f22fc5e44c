#pragma once
// Problems for the solver tests, written as scene JSON (the format users write) and built
// through the library's public API.
#include <memory>
#include <string>

#include "io/scene.hpp"
#include "solver/problem.hpp"

namespace malha::testing {

/// The problem a scene text describes; relative mesh paths resolve beside `file`.
inline std::shared_ptr<const Problem> problem_from_json(const std::string& json, const std::string& file = "test.json") {
  return io::build_problem(io::parse_scene(json, file));
}

/// The options a scene text describes, to change before building.
inline ProblemOptions options_from_json(const std::string& json, const std::string& file = "test.json") {
  return io::parse_scene(json, file).problem;
}

/// Kinetic energy 1/2 sum m |v|^2.
inline double kinetic_energy(const Problem& p, const Points& V) {
  return 0.5 * (p.mass.array() * V.rowwise().squaredNorm().array()).sum();
}

}  // namespace malha::testing
