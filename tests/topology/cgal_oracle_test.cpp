// Oracle: for the meshes in data/, Malha's counts agree with CGAL's Surface_mesh built from
// the same polygon soup.
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>
#include <gtest/gtest.h>

#include "malha/io/mesh_io.hpp"
#include "malha/topology/surface.hpp"

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;

Mesh to_cgal(const malha::PolygonSoup& soup) {
  Mesh m;
  std::vector<Mesh::Vertex_index> vs;
  for (Eigen::Index i = 0; i < soup.positions.rows(); ++i)
    vs.push_back(m.add_vertex({soup.positions(i, 0), soup.positions(i, 1), soup.positions(i, 2)}));
  for (std::size_t f = 0; f < soup.num_faces(); ++f) {
    std::vector<Mesh::Vertex_index> face;
    for (auto it = soup.face_begin(f); it != soup.face_end(f); ++it) face.push_back(vs[*it]);
    if (m.add_face(face) == Mesh::null_face()) ADD_FAILURE() << "CGAL refused face " << f;
  }
  return m;
}

std::size_t cgal_boundary_loops(const Mesh& m) {
  std::set<Mesh::Halfedge_index> seen;
  std::size_t loops = 0;
  for (auto h : m.halfedges()) {
    if (!m.is_border(h) || seen.count(h)) continue;
    ++loops;
    for (auto g : CGAL::halfedges_around_face(h, m)) seen.insert(g);
  }
  return loops;
}

class Oracle : public ::testing::TestWithParam<const char*> {};

TEST_P(Oracle, CountsAgreeWithCgalSurfaceMesh) {
  const std::string path = std::string(MALHA_DATA_DIR) + "/" + GetParam();
  const malha::PolygonSoup soup = malha::io::read_mesh(path);
  const malha::Surface s = malha::build_surface(soup);
  const Mesh m = to_cgal(soup);
  EXPECT_EQ(s.report.vertices, m.number_of_vertices());
  EXPECT_EQ(s.report.edges, m.number_of_edges());
  EXPECT_EQ(s.report.faces, m.number_of_faces());
  EXPECT_EQ(s.mesh.num_edges(), m.number_of_edges());
  EXPECT_EQ(s.report.boundary_loops, cgal_boundary_loops(m));
  EXPECT_EQ(s.report.closed, CGAL::is_closed(m));
  Mesh copy = m;
  auto cc = copy.add_property_map<Mesh::Face_index, std::size_t>("f:cc").first;
  EXPECT_EQ(s.report.components, CGAL::Polygon_mesh_processing::connected_components(copy, cc));
}

INSTANTIATE_TEST_SUITE_P(DataMeshes, Oracle,
                         ::testing::Values("cube.off", "tetrahedron.obj", "torus.off", "sheet.obj",
                                           "uv_sphere_seams.obj"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

}  // namespace
