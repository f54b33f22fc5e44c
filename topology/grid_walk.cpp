#include "malha/topology/grid_walk.hpp"

namespace malha {

Halfedge straight_continuation(const HalfedgeMesh& mesh, Halfedge incoming) {
  const Halfedge back = mesh.twin(incoming);  // outgoing from the vertex, back where we came from
  const std::vector<Halfedge> fan = mesh.outgoing(mesh.tip(incoming));
  const std::size_t k = fan.size();
  std::size_t pos = 0;
  while (pos < k && fan[pos] != back) ++pos;
  if (pos == k) return Halfedge();
  if (!mesh.is_boundary(fan[0])) {  // interior vertex
    if (k % 2) return Halfedge();
    return fan[(pos + k / 2) % k];
  }
  // Boundary vertex: fan[0] leaves along one boundary edge, fan[1] along the other, faces lie
  // between fan[1], fan[2], ..., fan[k-1], fan[0]. Straight only with two faces (k == 3).
  if (k != 3) return Halfedge();
  if (pos == 0) return fan[1];
  if (pos == 1) return fan[0];
  return Halfedge();
}

NodeStencil node_stencil(const GridSurface& g, int m, int n) {
  const HalfedgeMesh& mesh = g.mesh;
  auto vertex_at = [&](int i, int j) { return g.in_grid(i, j) ? g.vertex(i, j) : Vertex(); };
  // Continue the line a -> b one more step past b.
  auto walk_on = [&](Vertex a, Vertex b) {
    if (!a.valid() || !b.valid() || a == b) return Vertex();
    const Halfedge h = mesh.find_halfedge(a, b);
    if (!h.valid()) return Vertex();
    const Halfedge c = straight_continuation(mesh, h);
    return c.valid() ? mesh.tip(c) : Vertex();
  };
  NodeStencil s;
  s.node = static_cast<std::uint32_t>(g.node(m, n));
  s.center = g.vertex(m, n);
  const int dm[2] = {1, 0}, dn[2] = {0, 1};
  for (int d = 0; d < 2; ++d) {
    s.next[d] = vertex_at(m + dm[d], n + dn[d]);
    s.prev[d] = vertex_at(m - dm[d], n - dn[d]);
    if (!s.prev[d].valid()) s.prev[d] = walk_on(s.next[d], s.center);
    if (!s.next[d].valid()) s.next[d] = walk_on(s.prev[d], s.center);
  }
  return s;
}

std::vector<NodeStencil> grid_stencils(const GridSurface& g) {
  std::vector<NodeStencil> out;
  out.reserve(g.num_nodes());
  for (int m = 0; m < g.node_rows; ++m)
    for (int n = 0; n < g.node_cols; ++n)
      if (g.node_is_quadrature[g.node(m, n)]) out.push_back(node_stencil(g, m, n));
  return out;
}

}  // namespace malha
