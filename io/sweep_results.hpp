#pragma once
// What a sweep's results.csv says, as far as choosing a method from it needs: the methods by
// name, the rows, and the cheapest run within an error tolerance ("integrator": "auto").
#include <optional>
#include <string>
#include <vector>

#include "malha/solver/integrators/integrator_options.hpp"

namespace malha::io {

/// An integrator with its time scheme, named as on the command line: explicit, paper,
/// implicit, implicit:bdf2, quasi_newton, quasi_newton:bdf2.
struct SweepMethod {
  IntegratorKind kind = IntegratorKind::paper;
  TimeScheme scheme = TimeScheme::backward_euler;
  std::string name() const;
};
/// Throws Error naming the token when it is none of the names above.
SweepMethod parse_sweep_method(const std::string& token);

/// One row of a results.csv, as far as choosing from it needs.
struct SweepRow {
  int index = 0;
  std::string role, method;
  double dt = 0, eta = 0, wall_seconds = 0, error_rms = 0;
  int grid = 0;
  bool measured = false;  ///< finite, bounded and with an error against the reference
};
/// Reads a results.csv. Throws InputError naming the file and line.
std::vector<SweepRow> read_sweep_results(const std::string& csv_file);
/// The cheapest run (least wall time) whose RMS error is at most `tolerance`, which is on the
/// Pareto front by construction; nullopt when none meets it.
std::optional<SweepRow> cheapest_within(const std::vector<SweepRow>& rows, double tolerance);

}  // namespace malha::io
