#pragma once
// Surface geometry the model needs each step: vertex normals (curvature, pressure) and the
// rest areas that lump mass. Faces are general polygons, fan-triangulated from their first corner.
#include <cstdint>
#include <vector>

#include "malha/solver/types.hpp"
#include "malha/topology/halfedge_mesh.hpp"

namespace malha {

/// Sum over each vertex's faces of (face area vector) / (face corners): p times this is the
/// force a uniform pressure p puts on the vertex; its norm is the vertex's area share.
Points vertex_area_vectors(const FaceList& faces, const Points& R);

/// Unit area-weighted vertex normals (zero where a vertex has no area).
Points vertex_normals(const FaceList& faces, const Points& R);

/// Each vertex's faces in ascending order (a face once per corner it has there), so that
/// per-vertex sums can gather in the order a scatter over the faces would add them.
struct VertexFaces {
  std::vector<std::uint32_t> start;  // per vertex, then the total
  std::vector<std::uint32_t> face;
};
VertexFaces vertex_faces(const FaceList& faces, std::size_t num_vertices);

/// vertex_normals(faces, R), bit for bit, by a gather over `incident` = vertex_faces(faces,
/// R.rows()): the scatter's additions into one vertex wait on each other, a gather's do not.
Points vertex_normals(const FaceList& faces, const VertexFaces& incident, const Points& R);

/// Each vertex's share of the surface area: |face area| / corners summed over its faces.
Eigen::VectorXd vertex_areas(const FaceList& faces, const Points& R);

/// Volume enclosed by a closed, outward-oriented surface (divergence theorem).
double enclosed_volume(const FaceList& faces, const Points& R);

/// Reverses the faces of every closed component of `mesh` that encloses a negative volume at
/// R, so that normals and pressure point outward whatever the file said. `faces` is
/// face_list(mesh). Returns how many components were turned.
std::size_t orient_outward(const HalfedgeMesh& mesh, const Points& R, FaceList& faces);

}  // namespace malha
