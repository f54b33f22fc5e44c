#pragma once
// Grid-line walks: from a node along a parameter direction to the next and previous node,
// crossing seams through the half-edge mesh. The solver builds its difference operators from
// these stencils, so it never needs to know where a seam is.
#include <vector>

#include "malha/topology/grid.hpp"

namespace malha {

/// The straight continuation of a grid line arriving at tip(incoming): the outgoing half-edge
/// opposite `incoming`. At an interior vertex of even valence k it is k/2 steps around (the
/// opposite edge at a regular quad vertex; the opposite meridian at a pole). At a boundary
/// vertex with two faces, a line along the boundary continues along the boundary. Anywhere
/// else (corners, odd valence, arriving across a boundary) there is none: invalid.
Halfedge straight_continuation(const HalfedgeMesh& mesh, Halfedge incoming);

/// The second-difference stencil of one node: its vertex and the vertices one step forward and
/// back along each parameter direction. An invalid vertex means the step leaves the surface
/// (a real boundary).
struct NodeStencil {
  std::uint32_t node = 0;
  Vertex center;
  Vertex next[2], prev[2];
};

/// The stencil of node (m, n), closing nodes included (they get their welded twin's steps).
/// Steps inside the node layout follow it (closing rows and columns map to the welded vertex);
/// steps that leave the layout walk the mesh with straight_continuation, which crosses welded
/// seams and poles and stops at real boundaries, so unwelded surfaces get Terzopoulos's zeroed
/// operators there.
NodeStencil node_stencil(const GridSurface& grid, int m, int n);

/// One stencil per distinct node (node_is_quadrature), in node order.
std::vector<NodeStencil> grid_stencils(const GridSurface& grid);

}  // namespace malha
