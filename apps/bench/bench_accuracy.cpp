// Speed at equal accuracy: wall time per simulated run against the error at its end, for
// every integrator on one scene (data/scenes/stiff_sheet_64.json by default).
//
// The reference is BDF2 (second order, measured 2.00) minimized to a tight tolerance at dt_ref
// and dt_ref / 2, Richardson-extrapolated: R = (4 R(dt/2) - R(dt)) / 3. Both runs and their
// difference are printed, so the reference's own uncertainty is on the page, and so is its
// distance from the explicit scheme's own extrapolation at 1e-4 and 5e-5 (no solver shared). Every method then
// runs the same scene; the error is the RMS (and largest) node distance at the final time.
// Ratios within one run only: the machine is shared.
//
// --growth instead: wall time per simulated second of each method's configuration on the same
// sheet at 16^2 .. 128^2 (0.2 s simulated each), with the exponent p of wall ~ N^p fitted by
// least squares over the sizes.
//
// --tolerances instead of the method table: quasi-Newton BDF2 at two steps and several
// step_tolerance values against the same reference, so that what a tolerance costs and what
// error it leaves are read off one table (the solver's error beside the time discretization's).
//
//   bench_accuracy [SCENE] [--reference-dt DT] [--growth | --tolerances]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <variant>
#include <string>
#include <vector>

#include "malha/io/scene.hpp"
#include "malha/solver/simulation.hpp"

namespace {

using namespace malha;

struct Method {
  const char* name;
  IntegratorKind kind;
  TimeScheme scheme;
  double dt;
  double linear_tolerance = 1e-11, step_tolerance = 1e-6;
};

struct Outcome {
  Points R;
  double wall = 0;
  RunStatistics stats;
  bool finite = true;
  std::string error;
};

Outcome run(const io::Scene& scene, const Method& m, double duration) {
  ProblemOptions o = scene.problem;
  o.integrator = m.kind;
  o.time_scheme = m.scheme;
  o.dt = m.dt;
  o.linear_tolerance = m.linear_tolerance;
  o.step_tolerance = m.step_tolerance;
  o.solver.reset();  // the automatic choice
  Outcome out;
  const auto t0 = std::chrono::steady_clock::now();
  const std::shared_ptr<const Problem> p = build_problem(o);
  Simulation sim(p);
  State x = p->initial_state();
  const long steps = std::lround(duration / m.dt);
  try {
    for (long k = 0; k < steps; ++k) sim.advance(x);
  } catch (const SolverError& e) {
    out.finite = false;
    out.error = e.what();
  }
  out.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.R = x.R;
  out.stats = sim.statistics();
  return out;
}

// The scene's grid at n x n, held at the two corners of its last row.
io::Scene resized(const io::Scene& scene, int n) {
  io::Scene s = scene;
  GridSpec* g = std::get_if<GridSpec>(&s.problem.surface);
  if (!g) throw Error("--growth needs a grid scene");
  g->rows = g->cols = n;
  s.problem.fixed.clear();
  for (long c : {0L, static_cast<long>(n - 1)}) {
    FixedOptions f;
    f.at.m = n - 1;
    f.at.n = c;
    s.problem.fixed.push_back(f);
  }
  return s;
}

int cost_growth(const io::Scene& scene) {
  const std::vector<Method> methods = {
      {"paper, reused factor", IntegratorKind::paper, TimeScheme::backward_euler, 0.0005},
      {"implicit (Newton), BDF2", IntegratorKind::implicit, TimeScheme::bdf2, 0.005},
      {"quasi-Newton, BDF2", IntegratorKind::quasi_newton, TimeScheme::bdf2, 0.004},
  };
  const std::vector<int> sizes = {16, 32, 64, 128};
  const double duration = 0.2;
  std::printf("| method | dt |");
  for (int n : sizes) std::printf(" %d^2 s/s |", n);
  std::printf(" exponent p (wall ~ N^p) |\n|---|---|");
  for (std::size_t k = 0; k <= sizes.size(); ++k) std::printf("---|");
  std::printf("\n");
  for (const Method& m : methods) {
    std::printf("| %s | %g |", m.name, m.dt);
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int n : sizes) {
      const Outcome r = run(resized(scene, n), m, duration);
      const double per_second = r.wall / duration;
      std::printf(" %.3g%s |", per_second, r.finite ? "" : " (failed)");
      std::fflush(stdout);
      const double x = std::log(static_cast<double>(n) * n), y = std::log(per_second);
      sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    const double k = static_cast<double>(sizes.size());
    std::printf(" %.2f |\n", (k * sxy - sx * sy) / (k * sxx - sx * sx));
  }
  return 0;
}

double rms(const Points& a, const Points& b) { return std::sqrt((a - b).rowwise().squaredNorm().mean()); }
double largest(const Points& a, const Points& b) { return (a - b).rowwise().norm().maxCoeff(); }

}  // namespace

int main(int argc, char** argv) {
  std::string path = "data/scenes/stiff_sheet_64.json";
  double dt_ref = 0.000625;
  bool growth = false, tolerances = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--reference-dt") && i + 1 < argc) dt_ref = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--growth")) growth = true;
    else if (!std::strcmp(argv[i], "--tolerances")) tolerances = true;
    else path = argv[i];
  }
  try {
    const io::Scene scene = io::read_scene(path);
    const double duration = scene.duration ? *scene.duration : static_cast<double>(scene.steps) * scene.problem.dt;
    if (growth) return cost_growth(scene);
    const Method coarse{"reference", IntegratorKind::quasi_newton, TimeScheme::bdf2, dt_ref, 0, 1e-9};
    Method fine = coarse;
    fine.dt = dt_ref / 2;
    const Outcome a = run(scene, coarse, duration), b = run(scene, fine, duration);
    if (!a.finite || !b.finite) throw Error("a reference run failed: " + a.error + b.error);
    const Points reference = (4.0 * b.R - a.R) / 3.0;
    std::printf("scene %s, %.3g s simulated\n", path.c_str(), duration);
    std::printf("reference: BDF2 at dt %g and %g (%.1f s and %.1f s wall), RMS difference %.3g m, largest %.3g m; "
                "extrapolated\n",
                coarse.dt, fine.dt, a.wall, b.wall, rms(a.R, b.R), largest(a.R, b.R));
    // The cross-check by a scheme that shares no solver with it: explicit at 1e-4 and 5e-5,
    // extrapolated for its first order, R = 2 R(dt/2) - R(dt) (where the scheme is stable there).
    Points cross;  // empty: no cross-check
    if (!tolerances) {
      const Method e1{"explicit", IntegratorKind::explicit_euler, TimeScheme::backward_euler, 1e-4};
      Method e2 = e1;
      e2.dt = e1.dt / 2;
      const Outcome c = run(scene, e1, duration), d = run(scene, e2, duration);
      if (c.finite && d.finite) {
        cross = 2.0 * d.R - c.R;
        std::printf("cross-check: explicit at dt %g and %g (%.1f s and %.1f s wall), RMS difference %.3g m; extrapolated, "
                    "it is %.3g m RMS (%.3g m largest) from the reference\n",
                    e1.dt, e2.dt, c.wall, d.wall, rms(c.R, d.R), rms(cross, reference), largest(cross, reference));
      } else {
        std::printf("cross-check: explicit at dt %g or %g is unstable on this scene: %s%s\n", e1.dt, e2.dt, c.error.c_str(),
                    d.error.c_str());
      }
    }
    std::printf("\n");
    std::vector<Method> methods;
    if (tolerances) {
      for (double dt : {0.005, 0.0025})
        for (double tol : {1e-6, 1e-5, 3e-5, 1e-4, 3e-4})
          methods.push_back({"quasi-Newton, BDF2", IntegratorKind::quasi_newton, TimeScheme::bdf2, dt, 1e-11, tol});
    } else methods = {
        {"explicit", IntegratorKind::explicit_euler, TimeScheme::backward_euler, 0.0005},
        {"explicit", IntegratorKind::explicit_euler, TimeScheme::backward_euler, 0.00025},
        {"paper, exact solve every step", IntegratorKind::paper, TimeScheme::backward_euler, 0.0005, 0},
        {"paper, reused factor", IntegratorKind::paper, TimeScheme::backward_euler, 0.0005},
        {"paper, reused factor", IntegratorKind::paper, TimeScheme::backward_euler, 0.00025},
        {"implicit (Newton), backward Euler", IntegratorKind::implicit, TimeScheme::backward_euler, 0.03},
        {"implicit (Newton), BDF2", IntegratorKind::implicit, TimeScheme::bdf2, 0.005},
        {"quasi-Newton, backward Euler", IntegratorKind::quasi_newton, TimeScheme::backward_euler, 0.03},
        {"quasi-Newton, BDF2", IntegratorKind::quasi_newton, TimeScheme::bdf2, 0.01},
        {"quasi-Newton, BDF2", IntegratorKind::quasi_newton, TimeScheme::bdf2, 0.005},
        {"quasi-Newton, BDF2", IntegratorKind::quasi_newton, TimeScheme::bdf2, 0.004},
        {"quasi-Newton, BDF2", IntegratorKind::quasi_newton, TimeScheme::bdf2, 0.0025},
    };
    // With the cross-check, each run's RMS distance from it too: where the two references differ
    // by more than a run's error, neither column alone says that error.
    const bool two = cross.size() > 0;
    std::printf("| method | dt | step_tolerance | steps | wall s | linear solves | factorizations | iterations | RMS error m | "
                "largest m |%s\n", two ? " RMS from the explicit cross-check m |" : "");
    std::printf("|---|---|---|---|---|---|---|---|---|---|%s\n", two ? "---|" : "");
    for (const Method& m : methods) {
      const Outcome r = run(scene, m, duration);
      if (!r.finite) {
        std::printf("| %s | %g | %g | | %.2f | | | | failed: %s | |%s\n", m.name, m.dt, m.step_tolerance, r.wall, r.error.c_str(),
                    two ? " |" : "");
        continue;
      }
      std::printf("| %s | %g | %g | %ld | %.2f | %ld | %ld | %ld | %.3g | %.3g |", m.name, m.dt, m.step_tolerance, r.stats.steps,
                  r.wall, r.stats.linear_solves, r.stats.factorizations, r.stats.iterations, rms(r.R, reference),
                  largest(r.R, reference));
      if (two) std::printf(" %.3g |", rms(r.R, cross));
      std::printf("\n");
      std::fflush(stdout);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "bench_accuracy: %s\n", e.what());
    return 2;
  }
  return 0;
}
