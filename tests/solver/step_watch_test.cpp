// A long step is watched and bounded: a watch can abandon it mid-substep, and the run redone
// from the step's start is the run that was never stopped; a step past its work bound fails
// naming the bound; a surface cannot start inside a closed obstacle.
#include <gtest/gtest.h>

#include <string>

#include "tests/solver/problems.hpp"

namespace malha {
namespace {

using testing::problem_from_json;

// Figure 5 with quasi-Newton: contact from about step 20 on, in several substeps per step, each
// with L-BFGS iterations.
std::string draped_sheet(const std::string& extra = "") {
  return R"({"surface": {"kind": "plane", "rows": 17, "cols": 17, "width": 1.0, "length": 1.0},
  "material": {"metric": "physical", "eta": 0.3, "density": 0.02, "damping": 0.04},
  "dt": 0.005, "fixed": [{"node": [0, 0]}], "integrator": "quasi_newton", )" +
         extra + R"(
  "obstacles": [{"kind": "sphere", "center": [0.0, -0.35, 0.0], "radius": 0.3, "epsilon": 0.02, "friction": 0.5}]})";
}

TEST(StepWatch, AStepAbandonedMidwayAndRedoneFromItsStartContinuesTheSameRun) {
  const auto problem = problem_from_json(draped_sheet());
  const long steps = 60, stop_in = 41;
  State whole = problem->initial_state();
  Simulation uninterrupted(problem);
  for (long k = 0; k < steps; ++k) uninterrupted.advance(whole);

  State s = problem->initial_state();
  auto sim = std::make_unique<Simulation>(problem);
  long calls = 0, last_work = 0, substeps_seen = 0;
  sim->set_watch([&](const StepPosition& at) {
    EXPECT_GE(at.substep, 1);
    EXPECT_LE(at.substep, at.substeps);
    EXPECT_GE(at.work, last_work) << "work only grows within a step";
    last_work = at.step == stop_in ? at.work : 0;
    substeps_seen = std::max(substeps_seen, at.substeps);
    // Inside the step's second substep, once the first one has moved the state.
    return !(at.step == stop_in && ++calls > 1 && at.substep == 2);
  });
  for (long k = 1; k < stop_in; ++k) sim->advance(s);
  const State before = s;
  const Simulation::Snapshot snapshot = sim->snapshot();
  EXPECT_THROW(sim->advance(s), StepAbandoned);
  EXPECT_GT(calls, 2) << "some iterations of the first substep watched";
  EXPECT_GT(substeps_seen, 1) << "the scene was meant to watch contact substeps";
  EXPECT_NE(s.R, before.R) << "abandoned midway, after some of the step was done";

  sim = std::make_unique<Simulation>(problem);
  sim->restore(snapshot);
  s = before;
  for (long k = stop_in; k <= steps; ++k) sim->advance(s);
  EXPECT_EQ(sim->steps(), steps);
  EXPECT_TRUE(s.R == whole.R && s.V == whole.V) << "max difference " << (s.R - whole.R).cwiseAbs().maxCoeff();
  EXPECT_EQ(sim->energy().ledger().residual, uninterrupted.energy().ledger().residual);
}

TEST(StepWatch, AStepPastItsWorkBoundFailsNamingTheBound) {
  // Quasi-Newton's contact steps take up to about 10 iterations; the explicit scheme's up to 5
  // substeps, which count one each.
  for (const auto& [integrator, bound] : {std::pair<std::string, long>{"quasi_newton", 6}, {"explicit", 4}}) {
    SCOPED_TRACE(integrator);
    std::string json = draped_sheet("\"max_step_iterations\": " + std::to_string(bound) + ", ");
    json.replace(json.find("quasi_newton"), 12, integrator);
    if (integrator == "explicit") json.replace(json.find("0.005"), 5, "0.002");
    const auto problem = problem_from_json(json);
    Simulation sim(problem);
    State s = problem->initial_state();
    try {
      for (long k = 0; k < 200; ++k) {
        sim.advance(s);
        const Simulation::StepReport& r = sim.last_step();
        EXPECT_LE(std::max(r.substeps, r.iterations), bound) << "a step past the bound went on";
      }
      FAIL() << "no step passed the bound";
    } catch (const SolverError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(std::to_string(bound + 1) + " inner iterations"), std::string::npos) << what;
      EXPECT_NE(what.find("more than max_step_iterations = " + std::to_string(bound)), std::string::npos) << what;
    }
  }
}

TEST(StepWatch, ASurfaceCannotStartInsideAClosedObstacle) {
  const std::string sheet = R"({"surface": {"kind": "plane", "rows": 5, "cols": 5, "width": 0.1, "length": 0.1},
    "gravity": [0, 0, 0], "obstacles": [)";
  try {
    problem_from_json(sheet + R"({"kind": "plane", "point": [0, 1, 0]}, {"kind": "sphere", "radius": 0.5, "epsilon": 0.02}]})");
    FAIL() << "a sheet through the sphere's centre was accepted";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("obstacles[1]"), std::string::npos) << what;
    EXPECT_NE(what.find("starts inside this closed obstacle"), std::string::npos) << what;
    // The deepest node is the centre one: 0.5 deep, less the sampled sphere's chord error.
    EXPECT_NE(what.find("DOF 12 at (0, 0, 0)"), std::string::npos) << what;
  }
  // Less than epsilon inside (the sheet's corners 4.9 mm in): the contact force pushes it out.
  EXPECT_NO_THROW(problem_from_json(sheet + R"({"kind": "sphere", "center": [0, -0.49, 0], "radius": 0.5, "epsilon": 0.02}]})"));
  // A plane plate has two sides: a sheet behind it is not inside anything.
  EXPECT_NO_THROW(problem_from_json(sheet + R"({"kind": "plane", "point": [0, 0.5, 0], "normal": [0, 1, 0]}]})"));
  // A box and a moving sphere, where they are at the start.
  EXPECT_THROW(problem_from_json(sheet + R"({"kind": "box", "size": [1, 1, 1], "epsilon": 0.02}]})"), Error);
  EXPECT_THROW(problem_from_json(sheet + R"({"kind": "sphere", "center": [0, 3, 0], "radius": 0.5,
    "path": [[0, 0, -3, 0], [1, 0, 0, 0]]}]})"),
               Error);
}

}  // namespace
}  // namespace malha
