#pragma once
// Closed and open meshes as files from modelling tools have them, made reproducibly (the data/
// meshes and the tests' convergence families): a grid surface exported with its texture
// coordinates, an irregular triangulated sphere, a genus-2 surface and a quad-dominant sphere.
// Every generator is deterministic for its arguments (its own seeded random numbers), and
// faces are counter-clockwise seen from outside.
#include <vector>

#include "malha/topology/grid.hpp"
#include "malha/topology/polygon_soup.hpp"

namespace malha {

/// A grid surface as an exporter writes it, with which file vertex each grid node became.
struct ExportedGrid {
  PolygonSoup soup;
  /// Grid node (m * node_cols + n, closing rows and columns included) -> file vertex; -1 for a
  /// node no face uses (the last copy of a sphere's pole node).
  std::vector<long> node_vertex;
  int node_rows = 0, node_cols = 0;
};

/// One file vertex per grid node, seam and pole nodes duplicated as UV-mapped exports write
/// them (welding closes the surface again); vt = (m / (rows - 1), n / (cols - 1)) over the node
/// layout, so u runs along a1 as the grid's rows do; the grid's cells as quads, a sphere's pole
/// cells as triangles on the pole node. Without texture coordinates when `with_uv` is false.
ExportedGrid exported_grid(const GridSpec& spec, bool with_uv = true);

/// A triangulated sphere with no structure: `rings` latitude rings (4 to 1000), each with its own
/// vertex count, phase and jittered vertices, joined by triangle strips; the north pole has
/// valence 3 and the south pole at least 11. All vertices on the sphere of `radius`. Refining
/// (more rings) keeps the shape and the irregularity.
PolygonSoup irregular_sphere(int rings, double radius = 0.5, unsigned seed = 1);

/// A closed genus-2 surface (Euler characteristic -2): a slab 3 x 5 x 1 (times `size` / 5)
/// with two square holes, `level` (1 to 60) cells per unit, its corners rounded by Taubin
/// smoothing, triangulated.
PolygonSoup genus2(int level, double size = 1.0);

/// A cube's surface of n x n quads per side (1 to 300) projected onto the sphere of `radius`
/// (valence 3 at the cube's corners, 4 elsewhere), with the fraction `triangles` of its quads
/// split into two triangles along a random diagonal: a quad-dominant mesh.
PolygonSoup quad_sphere(int n, double radius = 0.5, double triangles = 0.15, unsigned seed = 1);

}  // namespace malha
