// Reading and building the half-edge mesh of a large mesh, beside CGAL reading the same file
// into a Surface_mesh in the same run. Writes its test mesh to a temporary OFF file first.
// BM_Malha_Import is what a simulation's import does: read and check every token, validate,
// weld (the default tolerance), orient outward and build the difference operators.
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/OFF.h>
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "malha/io/mesh_io.hpp"
#include "malha/solver/discretization/geometry.hpp"
#include "malha/solver/discretization/operators.hpp"
#include "malha/topology/grid.hpp"
#include "malha/topology/surface.hpp"

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using CgalMesh = CGAL::Surface_mesh<Kernel::Point_3>;

// A closed torus of about `faces` quads, triangulated: a million triangles by default.
const std::string& test_file(long faces) {
  static std::map<long, std::string> files;
  auto it = files.find(faces);
  if (it != files.end()) return it->second;
  const int side = static_cast<int>(std::sqrt(static_cast<double>(faces) / 2.0));
  malha::GridSpec spec;
  spec.kind = malha::GridKind::torus;
  spec.rows = side;
  spec.cols = side;
  spec.radius = 1.0;
  spec.tube = 0.3;
  const malha::GridSurface g = malha::make_grid(spec);
  malha::PolygonSoup tri;
  tri.positions = g.positions;
  for (std::size_t f = 0; f < g.soup.num_faces(); ++f) {
    const std::uint32_t* v = g.soup.face_begin(f);
    tri.add_face({v[0], v[1], v[2]});
    tri.add_face({v[0], v[2], v[3]});
  }
  const std::string path =
      (std::filesystem::temp_directory_path() / ("malha_bench_" + std::to_string(faces) + ".off")).string();
  malha::io::write_mesh(path, tri);
  return files[faces] = path;
}

void BM_Malha_ReadAndBuild(benchmark::State& state) {
  const std::string& path = test_file(state.range(0));
  std::size_t f = 0;
  for (auto _ : state) {
    const malha::PolygonSoup soup = malha::io::read_mesh(path);
    const malha::Surface s = malha::build_surface(soup);
    f = s.mesh.num_faces();
    benchmark::DoNotOptimize(f);
  }
  state.counters["faces"] = static_cast<double>(f);
}

void BM_Malha_Import(benchmark::State& state) {
  const std::string& path = test_file(state.range(0));
  std::size_t rows = 0;
  for (auto _ : state) {
    const malha::PolygonSoup soup = malha::io::read_mesh(path);
    malha::BuildOptions b;
    b.weld_tolerance = -1.0;
    const malha::Surface s = malha::build_surface(soup, b);
    malha::FaceList faces = malha::face_list(s.mesh);
    malha::orient_outward(s.mesh, s.positions, faces);
    const malha::DifferenceOperators ops = malha::mesh_operators(s.mesh, s.positions);
    rows = ops.num_rows();
    benchmark::DoNotOptimize(rows);
  }
  state.counters["quadrature_rows"] = static_cast<double>(rows);
}

void BM_Malha_BuildOnly(benchmark::State& state) {
  const malha::PolygonSoup soup = malha::io::read_mesh(test_file(state.range(0)));
  for (auto _ : state) {
    const malha::Surface s = malha::build_surface(soup);
    benchmark::DoNotOptimize(s.mesh.num_halfedges());
  }
}

void BM_CGAL_ReadSurfaceMesh(benchmark::State& state) {
  const std::string& path = test_file(state.range(0));
  std::size_t f = 0;
  for (auto _ : state) {
    CgalMesh m;
    std::ifstream in(path);
    if (!CGAL::IO::read_OFF(in, m)) {
      state.SkipWithError("CGAL could not read the file");
      return;
    }
    f = m.number_of_faces();
    benchmark::DoNotOptimize(f);
  }
  state.counters["faces"] = static_cast<double>(f);
}

}  // namespace

BENCHMARK(BM_Malha_ReadAndBuild)->Arg(1000000)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_CGAL_ReadSurfaceMesh)->Arg(1000000)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Malha_Import)->Arg(1000000)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_Malha_BuildOnly)->Arg(1000000)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_MAIN();
