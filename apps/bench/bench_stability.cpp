// Where the paper's lagged scheme stops being stable (solver/MODEL.md section 3: a limit measured,
// not assumed). For a sheet held at two corners under gravity, bisects the largest dt that runs
// 3 simulated seconds without diverging, per grid size, density and method (the paper's
// scheme, the same with tension-field compression, and the implicit integrator).
// Prints CSV: n,density,method,largest_stable_dt,dt_over_h_sqrt_density_over_eta.
#include <cmath>
#include <iostream>

#include "malha/solver/simulation.hpp"

namespace {

using namespace malha;

bool stable(int n, double density, const std::string& method, double dt) {
  ProblemOptions o;
  GridSpec g;
  g.rows = g.cols = n;
  o.surface = g;
  o.dt = dt;
  o.material.density = density;
  o.material.damping = 2 * density;
  o.material.compression = method == "tension_field" ? Compression::tension_field : Compression::paper;
  o.integrator = method == "implicit" ? IntegratorKind::implicit : IntegratorKind::paper;
  for (long c : {0L, static_cast<long>(n - 1)}) {
    FixedOptions f;
    f.at.m = n - 1;
    f.at.n = c;
    o.fixed.push_back(f);
  }
  const std::shared_ptr<const Problem> p = build_problem(o);
  const Problem& s = *p;
  Simulation sim(p);
  State x = s.initial_state();
  const long steps = std::lround(3.0 / dt);
  try {
    for (long k = 0; k < steps; ++k) sim.advance(x);
  } catch (const SolverError&) {
    return false;
  }
  // A run that did not blow up but rings with more kinetic energy than the whole fall could
  // release (m g times 10 sheet sizes) has diverged too.
  const double ke = 0.5 * (s.mass.array() * x.V.rowwise().squaredNorm().array()).sum();
  return std::isfinite(ke) && ke < s.mass.sum() * 9.8 * 10.0;
}

}  // namespace

int main() {
  std::cout << "n,density,method,largest_stable_dt,dt_over_h_sqrt_density_over_eta\n";
  for (const std::string compression : {"paper", "tension_field", "implicit"})
    for (int n : {9, 17, 33})
      for (double density : {0.02, 0.2, 1.0}) {
        double lo = 0, hi = 0.064;
        if (stable(n, density, compression, hi)) {
          lo = hi;
        } else {
          for (int it = 0; it < 8; ++it) {
            const double mid = 0.5 * (lo + hi);
            (stable(n, density, compression, mid) ? lo : hi) = mid;
          }
        }
        const double h = 1.0 / (n - 1);
        std::cout << n << "," << density << "," << compression << "," << lo << ","
                  << lo / (h * std::sqrt(density / 0.3)) << "\n";
      }
}
