// Self-contact's cost: two n x n sheets stacked in resting contact (every node of the upper one
// within h of the lower one, the worst case for the pass), a step with self-collision on
// against the same scene with it off, at 32^2 .. 160^2 nodes a sheet (4k .. 101k triangles;
// 51^2 is the 10^4-triangle point).
// Counters: the pass's share of the step, its broad phases per step, and one broad phase's
// cost (timed on the state the run reached).
// BM_MeshObstacleFaces: a 64^2 sheet resting on a floor read from an OBJ file as a mesh
// obstacle of 10^4 or 10^5 triangles, held by its samples alone (self-collision off) or by
// its faces in the pass (on).
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>

#include "malha/io/mesh_io.hpp"
#include "malha/solver/contact/obstacle_faces.hpp"
#include "malha/solver/parallel.hpp"
#include "malha/solver/simulation.hpp"

namespace {

using namespace malha;

// Two sheets of side 1, the upper 1.05 h above the lower and shifted half a spacing.
PolygonSoup two_sheets(int n, double h) {
  PolygonSoup s;
  s.positions.resize(2 * n * n, 3);
  const double step = 1.0 / (n - 1);
  for (int sheet = 0; sheet < 2; ++sheet)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        s.positions.row(sheet * n * n + i * n + j) << j * step + sheet * step / 2, sheet * 1.05 * h, i * step + sheet * step / 2;
  for (int sheet = 0; sheet < 2; ++sheet)
    for (int i = 0; i + 1 < n; ++i)
      for (int j = 0; j + 1 < n; ++j) {
        const auto a = static_cast<std::uint32_t>(sheet * n * n + i * n + j), m = static_cast<std::uint32_t>(n);
        s.add_face({a, a + m, a + m + 1, a + 1});
      }
  return s;
}

void BM_SelfContactStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const bool on = state.range(1) != 0;
  set_threads(static_cast<int>(state.range(2)));
  const double h = 0.3 / (n - 1);  // below the sheet's in-plane distances (0.7 spacing)
  ProblemOptions o;
  MeshSurfaceOptions mesh;
  mesh.soup = two_sheets(n, h);
  mesh.file = "two sheets";
  o.surface = mesh;
  o.material.metric = Metric::physical;
  o.material.density = 0.1;
  o.material.damping = 0.05;
  o.integrator = IntegratorKind::quasi_newton;
  o.dt = 0.002;
  for (long v = 0; v < static_cast<long>(n) * n; ++v) {  // the lower sheet is the floor
    FixedOptions f;
    f.at.by = NodeRef::By::vertex;
    f.at.vertex = v;
    o.fixed.push_back(f);
  }
  if (on) o.self_contact = SelfContactParameters{h, 0.3};
  Simulation sim(build_problem(o));
  State x = sim.problem().initial_state();
  for (int k = 0; k < 20; ++k) sim.advance(x);  // into contact
  const double c0 = sim.self_contact().seconds;
  const long b0 = sim.self_contact().broad_phases;
  long steps = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    sim.advance(x);
    ++steps;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  state.counters["triangles"] = 4.0 * (n - 1) * (n - 1);
  state.counters["close_pairs"] = static_cast<double>(sim.last_step().close_pairs);
  if (!on) {
    set_threads(1);
    return;
  }
  const double self = sim.self_contact().seconds - c0;
  state.counters["self_contact_share"] = self / wall;
  state.counters["broad_phases_per_step"] = static_cast<double>(sim.self_contact().broad_phases - b0) / static_cast<double>(steps);
  const SurfaceElements elements(sim.problem().faces, sim.problem().num_dofs(), sim.problem().seam_pairs);
  const auto b = std::chrono::steady_clock::now();
  for (int k = 0; k < 5; ++k) benchmark::DoNotOptimize(elements.candidates(x.R, x.R, 2 * h));
  state.counters["broad_phase_ms"] = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - b).count() / 5;
  set_threads(1);
}

// A k x k floor of side 1.2 centred under the sheet at y = top, as 2 (k - 1)^2 triangles, written to and read back
// from an OBJ file (the path a user's mesh takes).
PolygonSoup floor_from_file(int k, double top) {
  PolygonSoup s;
  s.positions.resize(k * k, 3);
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) s.positions.row(i * k + j) << -0.6 + 1.2 * j / (k - 1), top, -0.6 + 1.2 * i / (k - 1);
  for (int i = 0; i + 1 < k; ++i)
    for (int j = 0; j + 1 < k; ++j) {
      const auto a = static_cast<std::uint32_t>(i * k + j), m = static_cast<std::uint32_t>(k);
      s.add_face({a, a + m, a + m + 1});
      s.add_face({a, a + m + 1, a + 1});
    }
  const std::string path = (std::filesystem::temp_directory_path() / "malha_bench_floor.obj").string();
  io::write_mesh(path, s);
  PolygonSoup read = io::read_mesh(path);
  std::filesystem::remove(path);
  return read;
}

void BM_MeshObstacleFaces(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0)), n = 64;
  const bool on = state.range(1) != 0;
  set_threads(static_cast<int>(state.range(2)));
  const double h = 0.01;
  ProblemOptions o;
  o.surface = GridSpec{};
  GridSpec& g = std::get<GridSpec>(o.surface);
  g.rows = g.cols = n;
  o.material.metric = Metric::physical;
  o.material.density = 0.1;
  o.material.damping = 0.05;
  o.integrator = IntegratorKind::quasi_newton;
  o.dt = 0.002;
  ObstacleOptions floor;
  floor.key_path = "obstacles[0]";
  floor.shape = ObstacleShape::mesh;
  floor.mesh = floor_from_file(k, -1.05 * h);
  floor.mesh_file = "floor";
  floor.contact.epsilon = 0.004;  // the samples reach 7.2 mm: with faces on, the faces hold the sheet
  floor.contact.friction = 0.3;
  o.obstacles.push_back(floor);
  if (on) o.self_contact = SelfContactParameters{h, 0.3};
  Simulation sim(build_problem(o));
  State x = sim.problem().initial_state();
  for (int s = 0; s < 20; ++s) sim.advance(x);  // onto the floor
  const double c0 = sim.self_contact().seconds;
  const long b0 = sim.self_contact().broad_phases;
  long steps = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) {
    sim.advance(x);
    ++steps;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  state.counters["floor_triangles"] = 2.0 * (k - 1) * (k - 1);
  state.counters["gap_mm"] = 1e3 * (x.R.col(1).mean() + 1.05 * h);
  if (!on) {
    set_threads(1);
    return;
  }
  state.counters["close_pairs"] = static_cast<double>(sim.last_step().close_pairs);
  state.counters["self_contact_share"] = (sim.self_contact().seconds - c0) / wall;
  state.counters["broad_phases_per_step"] = static_cast<double>(sim.self_contact().broad_phases - b0) / static_cast<double>(steps);
  const Problem& p = sim.problem();
  const SurfaceElements elements = contact_elements(p.faces, p.num_dofs(), p.seam_pairs, p.obstacles);
  const Points X = with_contact_faces(x.R, p.obstacles, x.t);
  const auto b = std::chrono::steady_clock::now();
  for (int r = 0; r < 5; ++r) benchmark::DoNotOptimize(elements.candidates(X, X, 2 * h));
  state.counters["broad_phase_ms"] = 1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - b).count() / 5;
  set_threads(1);
}

}  // namespace

// The last argument is the kernels' and the pass's thread count (results are the same bits).
BENCHMARK(BM_MeshObstacleFaces)
    ->ArgsProduct({{72, 225}, {0, 1}, {1}})
    ->Args({72, 1, 2})
    ->ArgNames({"floor_k", "self_contact", "threads"})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SelfContactStep)
    ->ArgsProduct({{32, 51, 64, 128, 160}, {0, 1}, {1}})
    ->Args({64, 0, 2})
    ->Args({64, 1, 2})
    ->Args({128, 0, 2})
    ->Args({128, 1, 2})
    ->ArgNames({"n", "self_contact", "threads"})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
