#pragma once
// The half-edge invariants every built mesh satisfies, as a public check: tests, importers and
// anyone who edits connectivity can ask whether a mesh is sound and, if not, where it is not.
#include <optional>
#include <string>

#include "malha/topology/halfedge_mesh.hpp"

namespace malha {

/// The first violated invariant, in words naming the element, or nullopt for a sound mesh:
/// twin(twin(h)) = h; next/prev are inverse and stay in one face; next leaves where h arrives;
/// every edge has a face on at least one side; no loop edges; every face loop closes with at
/// least three half-edges; every vertex has one fan, started at its boundary half-edge.
std::optional<std::string> halfedge_invariant_violation(const HalfedgeMesh& mesh);

}  // namespace malha
