#pragma once
// Difference operators as sparse matrices over degrees of freedom (solver/DESIGN.md): one row per
// quadrature point, one column per DOF (a mesh vertex). Built once from the topology's grid
// layout and stencils, so a welded seam's row names the DOF across the seam and an unwelded
// seam's row is zeroed like any boundary (Terzopoulos's treatment). Nothing here knows about
// seams.
//
// Quadrature points are the corners of the grid's cells, four per cell, each weighing a
// quarter of the cell's parameter area h1 h2. At a corner, D1 and D2 are the cell's own edges
// there (forward differences of MODEL.md, taken from whichever end of the cell the corner is),
// D11 and D22 the central second differences at the corner's node (walking across seams), and
// D12 the cell's cross difference. Sampling every corner instead of only the (+,+) one of
// each node keeps the scheme mirror-symmetric (a symmetric scene stays symmetric) and weighs
// boundary edges by the half cell they border, which the paper's node-only sampling does not.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "malha/solver/types.hpp"
#include "malha/topology/grid_walk.hpp"

namespace malha {

/// A grid's rows in the grid's own terms, for the kernels that share among rows what they have
/// in common (solver/terms/grid_kernels.hpp). Row 4 c + 2 i + j is corner (i, j) of cell c: its
/// D1 is the cell's a1 edge on side j, its D2 the a2 edge on side i, its H11 and H22 the central
/// second differences at its node, its H12 the cell's cross difference; the operators' rows
/// are these raw differences taken into the row's frame by L^-1 = [m11 0; m21 m22]
/// (to_rest_frame), D' = L^-1 [D1; D2] and H' = L^-1 [H11 H12; H12 H22] L^-T.
struct GridLayout {
  double h1 = 0, h2 = 0;
  /// Each cell's corners v00, v10, v01, v11 (DOFs; a pole's may repeat).
  std::vector<std::array<std::uint32_t, 4>> cell;
  /// A node of the layout: the rows that sit on it (-1 for a cell beyond the boundary), ordered
  /// by the corner the node is of its cell (cell (m, n), (m, n - 1), (m - 1, n), (m - 1, n - 1)),
  /// and its second-difference stencils along a1 and a2 (prev, center, next) where both
  /// neighbours exist (the natural boundary condition zeroes them otherwise).
  struct Node {
    std::array<std::int32_t, 4> rows{-1, -1, -1, -1};
    std::array<std::uint32_t, 3> along[2]{};
    bool has[2]{false, false};
  };
  std::vector<Node> nodes;
  /// Per row: m11, m21, m22 (1, 0, 1 in the paper's parametric metric; 0, 0, 0 where the rest
  /// cell has no area at the corner).
  std::vector<std::array<double, 3>> frame;
};

struct DifferenceOperators {
  /// First (forward) differences D1+, D2+ (MODEL.md section 2): rows x DOFs.
  RowSparseMatrix D[2];
  /// Second differences D11 = D1-D1+, D22 = D2-D2+, D12(+) = D1+D2+; empty when not built.
  RowSparseMatrix H11, H22, H12;
  bool has_bending = false;
  /// Quadrature weight of each row (a quarter of the cell's parameter area h1 h2 for grids).
  Eigen::VectorXd weight;
  /// The DOF each row is centred on (where its normal is taken for curvature).
  std::vector<std::uint32_t> row_dof;
  /// A mesh row's triangle (meshes with second differences only; empty otherwise): its
  /// curvature takes the mean of the three corners' normals, centred where its second
  /// differences are (a corner's normal is h off, a first-order error on a curved surface).
  std::vector<std::array<std::uint32_t, 3>> row_triangle;
  std::size_t num_dofs = 0;
  /// The rows' grid layout (grid_operators only; empty for meshes).
  std::shared_ptr<const GridLayout> grid;

  std::size_t num_rows() const { return row_dof.size(); }
};

/// Builds D1+, D2+ and, with `with_bending`, D11, D22, D12 at the corners of the grid's cells
/// with spacings h1, h2. Natural boundary condition: a second difference whose stencil leaves
/// the surface is zero.
DifferenceOperators grid_operators(const GridSurface& grid, bool with_bending);

/// The physical metric (MODEL.md section 6): re-expresses every row's differences in an
/// orthonormal frame of the rest surface and weights the row by its rest area. With G0 = L L^T
/// at a row (Cholesky, L lower triangular), D' = L^-1 [D1; D2], H' = L^-1 [H11 H12; H12 H22] L^-T
/// and w' = w sqrt(det G0), so the rest metric becomes the identity, eta and xi become
/// stiffness per unit rest area along the rest surface's a1 direction and across it, and
/// a curved grid is one material everywhere. Rows whose rest cell has no area there (the
/// corners of a cell at a pole, where the a2 edge has shrunk to a point) get weight 0 and no
/// entries: the cell's other corners carry it.
void to_rest_frame(DifferenceOperators& ops, const Points& rest);

/// First-difference operators of a general mesh: one row per triangle, differentiating the
/// linear interpolant in an orthonormal frame of the rest triangle, weighted by its rest area.
/// A polygon of k > 3 corners is the mean of its k fan triangulations (a quad: both diagonals
/// at half weight), so a symmetric mesh under a symmetric load stays symmetric; the rows do not
/// depend on a face's first corner or direction. Triangles of no rest area get no row (an
/// unwelded pole's). The rest metric is the identity, so the stretch energy is isotropic when
/// eta11 = eta12 = eta22. Throws Error for a face of zero rest area.
/// With `face_uv` (one texture coordinate per corner of each face, in mesh.vertices(f) order),
/// each triangle's frame has its first axis along the rest dx/du, the direction in which the
/// first parameter a1 = u grows at constant v, as a grid's a1 row runs: eta_11 and eta_22 then
/// mean what they mean on a grid, in the physical metric. Throws Error naming the face for
/// texture coordinates of zero area, or turned the other way than the rest of the mesh's.
/// With `with_bending`, also second differences H11, H12, H22 on every row in its frame (the
/// vt frame with texture coordinates, the edge frame without), from the jumps of the first
/// differences across the triangle's edges (operators.cpp says how): a mesh then bends by the
/// grid's energy, anisotropic xi included where the frame is the vt one. A sliver whose three
/// edges measure curvature ill-conditioned (a UV sphere's pole triangles) gets empty
/// second-difference rows: no bending there, as a grid's pole rows have none.
DifferenceOperators mesh_operators(const HalfedgeMesh& mesh, const Points& rest,
                                   const std::vector<std::vector<Eigen::Vector2d>>* face_uv = nullptr, bool with_bending = false);

}  // namespace malha
