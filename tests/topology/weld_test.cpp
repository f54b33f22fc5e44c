// Welding coincident vertices: UV seams close, the file-to-vertex map is kept.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "malha/io/mesh_io.hpp"
#include "tests/topology/mesh_invariants.hpp"
#include "malha/topology/error.hpp"
#include "malha/topology/surface.hpp"
#include "malha/topology/weld.hpp"

namespace malha {
namespace {

std::string data(const std::string& name) { return std::string(MALHA_DATA_DIR) + "/" + name; }

TEST(Weld, UvSphereWithDuplicatedSeamsBecomesClosedGenusZero) {
  const PolygonSoup soup = io::read_mesh(data("uv_sphere_seams.obj"));
  // Unwelded it is a disc: the seam column and the pole rows are separate vertices.
  const TopologyReport open = diagnose_surface(soup);
  EXPECT_FALSE(open.closed);
  EXPECT_EQ(open.euler_characteristic, 1);

  BuildOptions o;
  o.weld_tolerance = -1.0;  // default relative tolerance
  const Surface s = build_surface(soup, o);
  testing::expect_halfedge_invariants(s.mesh);
  EXPECT_TRUE(s.report.closed);
  EXPECT_TRUE(s.report.manifold);
  ASSERT_TRUE(s.report.genus.has_value());
  EXPECT_EQ(*s.report.genus, 0);
  EXPECT_EQ(s.report.euler_characteristic, 2);
  // 9 rows x 13 columns in the file; welded: 7 rings of 12 plus two poles.
  EXPECT_EQ(s.report.vertices, 7u * 12u + 2u);
  EXPECT_EQ(s.report.welded_vertices, 9u * 13u - (7u * 12u + 2u));
  // The seam meridian is one curve from pole to pole (8 edges).
  EXPECT_EQ(s.report.seam_curves, 1u);
  EXPECT_EQ(s.report.seam_edges, 8u);
  // Every file vertex maps onto a welded vertex at the same place.
  ASSERT_EQ(s.file_to_vertex.size(), soup.num_vertices());
  for (std::size_t i = 0; i < soup.num_vertices(); ++i)
    EXPECT_LT((s.positions.row(s.file_to_vertex[i]) - soup.positions.row(static_cast<Eigen::Index>(i))).norm(), 1e-12);
}

TEST(Weld, ToleranceSeparatesNearFromFar) {
  PolygonSoup soup;
  soup.positions.resize(4, 3);
  soup.positions << 0, 0, 0, 1e-4, 0, 0, 1, 0, 0, 0, 1, 0;
  soup.add_face({0, 2, 3});
  EXPECT_EQ(weld_vertices(soup, 1e-5).merged, 0u);
  const WeldResult w = weld_vertices(soup, 1e-3);
  EXPECT_EQ(w.merged, 1u);
  EXPECT_EQ(w.file_to_vertex[0], w.file_to_vertex[1]);
  EXPECT_NE(w.file_to_vertex[0], w.file_to_vertex[2]);
  EXPECT_EQ(weld_vertices(soup, 0.0).merged, 0u);
  EXPECT_THROW(weld_vertices(soup, -1.0), Error);
}

TEST(Weld, ExactDuplicatesMergeAtZeroTolerance) {
  PolygonSoup soup;
  soup.positions.resize(4, 3);
  soup.positions << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0;
  soup.add_face({0, 1, 2});
  const WeldResult w = weld_vertices(soup, 0.0);
  EXPECT_EQ(w.merged, 1u);
  EXPECT_EQ(w.file_to_vertex[3], w.file_to_vertex[1]);
}

TEST(Weld, ManyVerticesOnOnePointWeldInOnePass) {
  // A cube's corners plus 300,000 vertices all on one of them (and -0 written for 0): they
  // become that corner's vertex. Compared pair by pair this took minutes; CTest's timeout for
  // this test is 60 s.
  PolygonSoup soup;
  const int extra = 300000;
  soup.positions.resize(8 + extra, 3);
  for (int i = 0; i < 8; ++i) soup.positions.row(i) << (i & 1), (i >> 1) & 1, (i >> 2) & 1;
  for (int i = 0; i < extra; ++i) soup.positions.row(8 + i) << (i % 2 ? -0.0 : 0.0), 0, 0;
  const WeldResult w = weld_vertices(soup, default_weld_tolerance(soup.positions));
  EXPECT_EQ(w.merged, static_cast<std::size_t>(extra));
  EXPECT_EQ(w.soup.num_vertices(), 8u);
  for (int i = 0; i < extra; i += 9973) ASSERT_EQ(w.file_to_vertex[static_cast<std::size_t>(8 + i)], w.file_to_vertex[0]);
}

TEST(Weld, AJitteredCloudWeldsToOneVertexAndMatchesPairwiseClusters) {
  // 300,000 vertices jittered by up to 1e-9 around one point, with a 1e-6 tolerance: one
  // vertex, in one pass over the grid (CTest's timeout for this test is 60 s).
  PolygonSoup cloud;
  const int n = 300000;
  cloud.positions.resize(n, 3);
  std::uint64_t state = 1;
  auto jitter = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5) * 2e-9;
  };
  for (int i = 0; i < n; ++i) cloud.positions.row(i) << 0.3 + jitter(), -0.7 + jitter(), 0.1 + jitter();
  EXPECT_EQ(weld_vertices(cloud, 1e-6).soup.num_vertices(), 1u);
  // Small random sets against the definition (components of the "closer than tolerance" graph).
  for (int trial = 0; trial < 20; ++trial) {
    PolygonSoup s;
    const int m = 60;
    s.positions.resize(m, 3);
    for (int i = 0; i < m; ++i) s.positions.row(i) << 5e8 * jitter(), 5e8 * jitter(), 5e8 * jitter();  // within 0.5
    const double tol = 0.05 + 0.01 * trial;
    std::vector<int> label(m);
    for (int i = 0; i < m; ++i) label[i] = i;
    for (bool changed = true; changed;) {  // the transitive closure, pair by pair
      changed = false;
      for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j)
          if ((s.positions.row(i) - s.positions.row(j)).norm() <= tol && label[j] < label[i]) {
            label[i] = label[j];
            changed = true;
          }
    }
    const WeldResult w = weld_vertices(s, tol);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j)
        ASSERT_EQ(label[i] == label[j], w.file_to_vertex[static_cast<std::size_t>(i)] == w.file_to_vertex[static_cast<std::size_t>(j)])
            << "trial " << trial << ", vertices " << i << " and " << j;
  }
}

TEST(Weld, TwoDenseCellsJustOutOfReachCostNLogN) {
  // The contrived worst case: 100,000 points in a small ball (radius 0.01) in one grid cell and
  // 100,000 on a sphere of radius 1.03 around it, in a cell two over: their boxes are within
  // the tolerance (1) while every pair is more than 1.02 apart. Pair by pair that is 1e10
  // distances; split until the boxes are out of reach it is none at all (measured: 0, in 0.3 s).
  const int n = 100000;
  PolygonSoup soup;
  soup.positions.resize(2 * n, 3);
  std::uint64_t state = 7;
  auto uniform = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  const double c = 0.5 / std::sqrt(3.0);  // the centre of cell (0, 0, 0), side 1 / sqrt(3)
  for (int i = 0; i < n; ++i) {
    Eigen::RowVector3d d(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5);
    soup.positions.row(i) = Eigen::RowVector3d(c, c, c) + 0.01 * uniform() * d.normalized();
    const double dy = (uniform() - 0.5) * 2 * c * 0.999, dz = (uniform() - 0.5) * 2 * c * 0.999;
    soup.positions.row(n + i) << c + std::sqrt(1.03 * 1.03 - dy * dy - dz * dz), c + dy, c + dz;
  }
  const WeldResult w = weld_vertices(soup, 1.0);
  RecordProperty("comparisons", std::to_string(w.comparisons));
  EXPECT_EQ(w.merged, static_cast<std::size_t>(2 * n - 2)) << "each cell is one cluster, the two stay apart";
  EXPECT_NE(w.file_to_vertex[0], w.file_to_vertex[static_cast<std::size_t>(n)]);
  EXPECT_LT(w.comparisons, static_cast<std::size_t>(20 * n)) << w.comparisons << " distances for " << 2 * n << " points";
}

TEST(Weld, LargeRandomSetsMatchPairwiseClusters) {
  // Thousands of points over a few cells (so cell pairs split before comparing): the clusters
  // are exactly the components of the "within tolerance" graph.
  std::uint64_t state = 11;
  auto uniform = [&] {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  for (int trial = 0; trial < 4; ++trial) {
    const int m = 3000;
    const double tol = 0.2 + 0.05 * trial;
    PolygonSoup s;
    s.positions.resize(m, 3);
    for (int i = 0; i < m; ++i) s.positions.row(i) << 2 * uniform(), 2 * uniform(), 0.05 * uniform();
    // Thin it so that clusters stay apart: keep points only in a checkerboard of slabs.
    for (int i = 0; i < m; ++i)
      if (static_cast<int>(std::floor(s.positions(i, 0) / (1.5 * tol))) % 2) s.positions(i, 0) += 3 * tol;
    std::vector<std::uint32_t> parent(m);
    for (int i = 0; i < m; ++i) parent[i] = static_cast<std::uint32_t>(i);
    std::function<std::uint32_t(std::uint32_t)> find = [&](std::uint32_t x) { return parent[x] == x ? x : parent[x] = find(parent[x]); };
    for (int i = 0; i < m; ++i)
      for (int j = i + 1; j < m; ++j)
        if ((s.positions.row(i) - s.positions.row(j)).squaredNorm() <= tol * tol) parent[find(static_cast<std::uint32_t>(i))] = find(static_cast<std::uint32_t>(j));
    const WeldResult w = weld_vertices(s, tol);
    std::size_t clusters = 0;
    for (int i = 0; i < m; ++i) clusters += find(static_cast<std::uint32_t>(i)) == static_cast<std::uint32_t>(i);
    EXPECT_EQ(w.soup.num_vertices(), clusters) << "trial " << trial;
    for (int i = 0; i < m; i += 7)
      for (int j = 0; j < m; j += 5)
        ASSERT_EQ(find(static_cast<std::uint32_t>(i)) == find(static_cast<std::uint32_t>(j)),
                  w.file_to_vertex[static_cast<std::size_t>(i)] == w.file_to_vertex[static_cast<std::size_t>(j)])
            << "trial " << trial << ", vertices " << i << " and " << j;
  }
}

TEST(Weld, DefaultToleranceIsRelativeToTheBoundingBox) {
  Eigen::MatrixX3d p(2, 3);
  p << 0, 0, 0, 3, 4, 0;
  EXPECT_DOUBLE_EQ(default_weld_tolerance(p), 5e-6);
}

}  // namespace
}  // namespace malha
