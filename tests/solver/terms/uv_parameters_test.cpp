// An imported mesh's texture coordinates as the model's parameters ("parameters": "uv"): the
// frame of each triangle runs along dx/du, so anisotropic materials mean on a UV-mapped file
// what they mean on the grid it was exported from.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>

#include "malha/solver/simulation.hpp"
#include "tests/solver/problems.hpp"

namespace malha {
namespace {

constexpr int kRings = 16, kColumns = 24;

// An exporter-style UV sphere of radius 0.5 (seam and pole vertices duplicated), written to
// the temporary directory: vt = (ring / R, column / C), so u runs pole to pole as a grid
// sphere's rows do. `corner_vt` may change a face's vt indices.
std::string uv_sphere(const std::string& name, const std::function<void(int face, int* vt, int n)>& corner_vt = nullptr,
                      bool pole_quads = false) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream out(path);
  auto id = [](int i, int j) { return i * (kColumns + 1) + j + 1; };
  char line[160];
  for (int i = 0; i <= kRings; ++i)
    for (int j = 0; j <= kColumns; ++j) {
      const double th = M_PI * i / kRings, ph = 2 * M_PI * j / kColumns;
      std::snprintf(line, sizeof line, "v %.12f %.12f %.12f\n", 0.5 * std::sin(th) * std::cos(ph), 0.5 * std::cos(th),
                    0.5 * std::sin(th) * std::sin(ph));
      out << line;
    }
  for (int i = 0; i <= kRings; ++i)
    for (int j = 0; j <= kColumns; ++j) out << "vt " << static_cast<double>(i) / kRings << " " << static_cast<double>(j) / kColumns << "\n";
  int face = 0;
  for (int i = 0; i < kRings; ++i)
    for (int j = 0; j < kColumns; ++j, ++face) {
      int v[4] = {id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)};  // counter-clockwise from outside
      int n = 4;
      // The poles' triangles, or (as some exporters write them) quads with two corners on the
      // pole's copies, which welding collapses.
      if (i == 0 && !pole_quads) v[1] = v[2], v[2] = v[3], n = 3;
      if (i == kRings - 1 && !pole_quads) n = 3, v[2] = v[3];
      int vt[4] = {v[0], v[1], v[2], v[3]};
      if (corner_vt) corner_vt(face, vt, n);
      out << "f";
      for (int c = 0; c < n; ++c) out << " " << v[c] << "/" << vt[c];
      out << "\n";
    }
  return path.string();
}

// The sphere inflated to rest: its largest polar and equatorial distances from the centre.
struct Shape {
  double polar = 0, equatorial = 0;
  Points R;
};
Shape inflate(const std::string& surface, const std::string& eta) {
  const auto p = testing::problem_from_json(R"({"surface": )" + surface + R"(, "material": {"eta": )" + eta +
                                            R"(, "density": 0.05, "damping": 1.0}, "gravity": [0, 0, 0], "pressure": 0.8,
      "integrator": "quasi_newton", "dt": 0.01})");
  Simulation sim(p);
  State s = p->initial_state();
  for (int k = 0; k < 400; ++k) sim.advance(s);
  Shape out;
  const Eigen::RowVector3d c = s.R.colwise().mean();
  for (Eigen::Index v = 0; v < s.R.rows(); ++v) {
    const Eigen::RowVector3d d = s.R.row(v) - c;
    out.polar = std::max(out.polar, std::abs(d.y()));
    out.equatorial = std::max(out.equatorial, std::hypot(d.x(), d.z()));
  }
  out.R = s.R;
  return out;
}

std::string mesh(const std::string& file, const char* parameters) {
  return R"({"mesh": ")" + file + R"(", "parameters": ")" + parameters + R"("})";
}
const std::string kGrid = R"({"kind": "sphere", "rows": 17, "cols": 24, "radius": 0.5})";

TEST(UvParameters, IsotropicMaterialIsTheSameInEitherFrame) {
  // Only the frame's first axis differs (an edge or dx/du): an isotropic stretch energy does
  // not see it. Measured: 2e-15 m apart after 4 s.
  const std::string file = uv_sphere("malha_uv_sphere.obj");
  const Shape a = inflate(mesh(file, "intrinsic"), "1.0"), b = inflate(mesh(file, "uv"), "1.0");
  EXPECT_LT((a.R - b.R).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(UvParameters, AnisotropicSphereStretchesAsTheGridSphereDoes) {
  // eta_11 = 10 (stiff along u, pole to pole): the inflated sphere is oblate, polar radius
  // 0.4580 on the mesh and on the grid sphere of the same nodes; eta_22 = 10 (stiff around):
  // prolate, 0.5939 on both. Intrinsic frames cannot say which way is which, and refuse.
  const std::string file = uv_sphere("malha_uv_sphere.obj");
  const Shape m_oblate = inflate(mesh(file, "uv"), "[10, 1, 1]"), g_oblate = inflate(kGrid, "[10, 1, 1]");
  const Shape m_prolate = inflate(mesh(file, "uv"), "[1, 1, 10]"), g_prolate = inflate(kGrid, "[1, 1, 10]");
  EXPECT_NEAR(m_oblate.polar, 0.4580, 5e-4);
  EXPECT_NEAR(g_oblate.polar, m_oblate.polar, 5e-4);
  EXPECT_NEAR(m_prolate.polar, 0.5939, 5e-4);
  EXPECT_NEAR(g_prolate.polar, m_prolate.polar, 5e-4);
  EXPECT_LT(m_oblate.polar, m_oblate.equatorial);
  EXPECT_GT(m_prolate.polar, m_prolate.equatorial);
  EXPECT_THROW(inflate(mesh(file, "intrinsic"), "[10, 1, 1]"), InputError);
}

std::string error_of(const std::string& surface) {
  try {
    inflate(surface, "[10, 1, 1]");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(UvParameters, PoleQuadsCollapsedByWeldingTakeTheirCornersMeanTextureCoordinate) {
  // A pole quad's two pole corners weld into one vertex; its triangle takes the mean of their
  // vt. The inflated shape is the pole-triangle file's to 1e-3 (polar radius measured 0.45794
  // against 0.45797).
  const Shape tri = inflate(mesh(uv_sphere("malha_uv_sphere.obj"), "uv"), "[10, 1, 1]");
  const Shape quads = inflate(mesh(uv_sphere("malha_uv_pole_quads.obj", nullptr, true), "uv"), "[10, 1, 1]");
  std::printf("polar radius: pole triangles %.5f, pole quads %.5f\n", tri.polar, quads.polar);
  EXPECT_NEAR(quads.polar, tri.polar, 1e-3);
  EXPECT_NEAR(quads.equatorial, tri.equatorial, 1e-3);
}

TEST(UvParameters, BadTextureCoordinatesAreRefusedNamingTheFace) {
  // Face 30 (numbered from 1, as the message does) with every corner on one vt: no directions.
  const std::string degenerate = uv_sphere("malha_uv_degenerate.obj", [](int face, int* vt, int n) {
    if (face == 29)
      for (int c = 1; c < n; ++c) vt[c] = vt[0];
  });
  EXPECT_NE(error_of(mesh(degenerate, "uv")).find("face 30: its texture coordinates (vt) have no area"), std::string::npos)
      << error_of(mesh(degenerate, "uv"));
  // Face 40 with its vt mirrored (two corners' vt swapped).
  const std::string flipped = uv_sphere("malha_uv_flipped.obj", [](int face, int* vt, int) {
    if (face == 39) std::swap(vt[1], vt[3]);
  });
  EXPECT_NE(error_of(mesh(flipped, "uv")).find("face 40: its texture coordinates (vt) are flipped"), std::string::npos)
      << error_of(mesh(flipped, "uv"));
  // A file without vt.
  EXPECT_NE(error_of(mesh(std::string(MALHA_DATA_DIR) + "/uv_sphere_seams.obj", "uv")).find("has none"), std::string::npos);
}

}  // namespace
}  // namespace malha
