// The paper's scheme solved by conjugate gradients preconditioned by an earlier step's
// factorization, against the same scheme factoring and solving every step exactly.
#include <gtest/gtest.h>

#include <cstdio>
#include <set>

#include "malha/io/scene.hpp"
#include "malha/solver/integrators/paper_scheme.hpp"
#include "malha/solver/simulation.hpp"
#include "tests/solver/problems.hpp"

namespace malha {
namespace {

using ProblemPtr = std::shared_ptr<const Problem>;

ProblemPtr figure(const std::string& name) {
  return io::build_problem(io::read_scene(std::string(MALHA_DATA_DIR) + "/scenes/" + name));
}

double size_of(const Problem& p) { return (p.rest.colwise().maxCoeff() - p.rest.colwise().minCoeff()).norm(); }

IntegratorOptions exact(const Problem& p) {
  IntegratorOptions o = p.integrator;
  o.linear_tolerance = 0;
  return o;
}

// A figure's scene and the largest one-step difference allowed, as a fraction of its size.
struct Figure {
  const char* scene;
  double bound;
};
class FigureScenes : public ::testing::TestWithParam<Figure> {};
// Figure 6's plate (constant beta = 12000) is so stiff that the exact solve's own rounding is
// 3.8e-10 of its size: the difference was the same at tolerances 1e-10 and 1e-11.
INSTANTIATE_TEST_SUITE_P(All, FigureScenes,
                         ::testing::Values(Figure{"figure1_two_fixed_points.json", 2e-11}, Figure{"figure2_cylinder_opens.json", 2e-11},
                                           Figure{"figure4_sphere_stays_closed.json", 2e-11},
                                           Figure{"figure6_constant_beta.json", 1e-9}),
                         [](const auto& p) { return std::string(p.param.scene).substr(0, 7); });

TEST_P(FigureScenes, ReusedFactorMatchesTheExactSolveStepByStep) {
  // From the exact run's state at every step, one step of each: they differ by what the
  // tolerance (an error estimate of 1e-11 of the size at every node, the default) leaves.
  const ProblemPtr p = figure(GetParam().scene);
  ASSERT_EQ(p->integrator.linear_tolerance, 1e-11);
  PaperScheme reused(p, p->integrator), direct(p, exact(*p));
  State a = p->initial_state();
  const int steps = 200;
  double worst = 0;
  for (int k = 0; k < steps; ++k) {
    const Points F = p->loads.force(a.R);
    State b = a;
    reused.step(b, F);
    direct.step(a, F);
    worst = std::max(worst, (b.R - a.R).cwiseAbs().maxCoeff());
  }
  const double relative = worst / size_of(*p);
  std::printf("%s: largest one-step difference %.3g of the size, %ld factorizations in %d steps, %.2f iterations per step\n",
              GetParam().scene, relative, reused.statistics().factorizations, steps,
              static_cast<double>(reused.statistics().iterations) / steps);
  EXPECT_LT(relative, GetParam().bound);
  EXPECT_EQ(direct.statistics().factorizations, steps);
  EXPECT_LT(reused.statistics().factorizations, steps / 10) << "the factor was hardly reused";
}

// Runs `p` for `steps` with the given options, recording R every `every` steps.
std::vector<Points> frames(const ProblemPtr& p, const IntegratorOptions& o, int steps, int every, const Points* start = nullptr) {
  PaperScheme st(p, o);
  State x = p->initial_state();
  if (start) x.R = *start;
  std::vector<Points> out;
  for (int k = 1; k <= steps; ++k) {
    st.step(x, p->loads.force(x.R));
    if (k % every == 0) out.push_back(x.R);
  }
  return out;
}

double largest_difference(const std::vector<Points>& a, const std::vector<Points>& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).cwiseAbs().maxCoeff());
  return d;
}

TEST(FactorReuse, WellPosedFramesStayWithinTheToleranceOfExactSolves) {
  // The stiff sheet of data/scenes at 24 x 24 (bending keeps it from wrinkling), 1 s.
  const ProblemPtr p = testing::problem_from_json(R"({
    "surface": {"kind": "plane", "rows": 24, "cols": 24},
    "material": {"eta": 100, "xi": 0.001, "density": 1, "damping": 1}, "dt": 0.001,
    "fixed": [{"node": [23, 0]}, {"node": [23, 23]}]})");
  const std::vector<Points> a = frames(p, exact(*p), 1000, 50), b = frames(p, p->integrator, 1000, 50);
  const double relative = largest_difference(a, b) / size_of(*p);
  std::printf("stiff sheet 24^2: frames differ by at most %.3g of the size\n", relative);
  EXPECT_LT(relative, 1e-8);
}

TEST(FactorReuse, AWrinklingMembranesDifferenceShrinksWithTheTolerance) {
  // Figure 1 has no bending: compressed, the membrane wrinkles and amplifies any difference.
  // Beside the reused factor's frames at three tolerances, the exact solve's own divergence
  // when every rest coordinate moves by 1e-15 of the size (a measure of that amplification).
  const ProblemPtr p = figure("figure1_two_fixed_points.json");
  const int steps = 1200, every = 6;
  const double size = size_of(*p);
  const std::vector<Points> a = frames(p, exact(*p), steps, every);
  Points nudged = p->rest;
  for (Eigen::Index i = 0; i < nudged.rows(); ++i) nudged(i, 2) += 1e-15 * size * ((i % 2) ? 1 : -1);
  const double rounding = largest_difference(a, frames(p, exact(*p), steps, every, &nudged)) / size;
  // Measured: 8.8e-7, 3.5e-7 and 6.2e-9 of the size (wrinkles settle on one side or the
  // other, so the decrease is not one factor per decade).
  std::vector<double> d;
  for (double tolerance : {1e-10, 1e-11, 1e-12}) {
    IntegratorOptions o = p->integrator;
    o.linear_tolerance = tolerance;
    d.push_back(largest_difference(a, frames(p, o, steps, every)) / size);
    std::printf("figure 1, tolerance %g: frames differ by %.3g of the size (exact solve nudged by 1e-15: %.3g)\n", tolerance,
                d.back(), rounding);
  }
  EXPECT_LT(d[1], d[0]);
  EXPECT_LT(d[2], d[0] / 30);
  EXPECT_LT(d[2], 1e-8);
}

TEST(FactorReuse, ContactSubstepsKeepOneFactorPerStepLength) {
  // Figure 5's drop: near the sphere a scene step is cut into k substeps, and the lengths
  // dt / k alternate with dt. Each length keeps its own factor; before, every change of length
  // threw the factor away (1190 factorizations in 1200 steps).
  const ProblemPtr p = figure("figure5_plane_onto_sphere.json");
  Simulation sim(p);
  State s = p->initial_state();
  std::set<long> lengths;
  const int steps = 600;
  for (int k = 0; k < steps; ++k) {
    sim.advance(s);
    lengths.insert(sim.last_step().substeps);
  }
  const RunStatistics& t = sim.statistics();
  std::printf("figure 5, %d steps: %zu step lengths, %ld factorizations, %.2f iterations per solve\n", steps, lengths.size(),
              t.factorizations, static_cast<double>(t.iterations) / static_cast<double>(t.linear_solves));
  ASSERT_GE(lengths.size(), 2u) << "the scene took no substeps: nothing tested";
  // Measured: 13 lengths, 28 factorizations (the same run factored 590 times before).
  EXPECT_LE(t.factorizations, 34);
  EXPECT_GE(t.factorizations, static_cast<long>(lengths.size()));
}

}  // namespace
}  // namespace malha
