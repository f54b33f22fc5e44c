// A 1 m square sheet hung from two corners and stepped for one second: the smallest program
// against Malha's library. Prints the lowest point after each 0.25 s and the corners' drift.
#include <iostream>

#include "malha/solver/simulation.hpp"

int main() {
  malha::ProblemOptions options;  // a plane grid of 16 x 16 nodes; eta 0.3, no bending
  options.integrator = malha::IntegratorKind::implicit;
  options.dt = 0.01;
  for (const long column : {0L, 15L}) {  // the first row's two corners stay where they are
    malha::FixedOptions corner;
    corner.at.m = 0;
    corner.at.n = column;
    options.fixed.push_back(corner);
  }
  const auto problem = malha::build_problem(options);  // throws malha::OptionError when bad
  malha::Simulation simulation(problem);
  malha::State state = problem->initial_state();
  simulation.run(state, 100, [&](const malha::State& s, const malha::Simulation::StepReport&) {
    if (simulation.steps() % 25 == 0) std::cout << "t " << s.t << " s: lowest y " << s.R.col(1).minCoeff() << " m\n";
    return true;  // false stops the run after this step
  });
  std::cout << "fixed corners moved by " << problem->fixed.max_drift(state.R, state.t) << " m\n";
}
