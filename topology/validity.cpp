#include "malha/topology/validity.hpp"

namespace malha {

std::optional<std::string> halfedge_invariant_violation(const HalfedgeMesh& m) {
  auto he = [](Halfedge h) { return "half-edge " + std::to_string(h.idx()); };
  if (m.num_halfedges() % 2) return std::string("odd number of half-edges");
  for (Halfedge h : m.halfedges()) {
    if (m.twin(m.twin(h)) != h || m.twin(h) == h) return he(h) + ": twin is not an involution";
    if (!m.next(h).valid() || !m.prev(h).valid()) return he(h) + ": no next or prev";
    if (m.next(h).idx() >= m.num_halfedges() || m.prev(h).idx() >= m.num_halfedges())
      return he(h) + ": next or prev out of range";
    if (m.prev(m.next(h)) != h || m.next(m.prev(h)) != h) return he(h) + ": next and prev are not inverse";
    if (m.tail(m.next(h)) != m.tip(h)) return he(h) + ": next does not leave where h arrives";
    if (m.face(m.next(h)) != m.face(h)) return he(h) + ": a face loop leaves its face";
    if (m.is_boundary(h) && m.is_boundary(m.twin(h))) return he(h) + ": edge without a face";
    if (m.tip(h) == m.tail(h)) return he(h) + ": loop edge";
  }
  for (Face f : m.faces()) {
    std::size_t n = 0;
    Halfedge h = m.halfedge(f);
    do {
      if (m.face(h) != f) return "face " + std::to_string(f.idx()) + ": loop leaves the face";
      h = m.next(h);
      if (++n > m.num_halfedges()) return "face " + std::to_string(f.idx()) + ": loop does not close";
    } while (h != m.halfedge(f));
    if (n < 3) return "face " + std::to_string(f.idx()) + ": fewer than three sides";
  }
  std::vector<std::size_t> outgoing_count(m.num_vertices(), 0);
  for (Halfedge h : m.halfedges()) ++outgoing_count[m.tail(h).idx()];
  for (Vertex v : m.vertices()) {
    const Halfedge out = m.outgoing_halfedge(v);
    const std::string name = "vertex " + std::to_string(v.idx());
    if (!out.valid()) {
      if (outgoing_count[v.idx()]) return name + ": isolated but has edges";
      continue;
    }
    if (m.tail(out) != v) return name + ": its outgoing half-edge starts elsewhere";
    // One fan per vertex: rotation from the outgoing half-edge reaches every one of them.
    std::size_t fan = 0, boundary = 0;
    Halfedge h = out;
    do {
      if (m.tail(h) != v) return name + ": rotation leaves the vertex";
      boundary += m.is_boundary(h);
      if (++fan > outgoing_count[v.idx()]) return name + ": rotation does not close";
      h = m.rotate(h);
    } while (h != out);
    if (fan != outgoing_count[v.idx()]) return name + ": has several fans";
    if (boundary && !m.is_boundary(out)) return name + ": fan does not start at its boundary half-edge";
  }
  return std::nullopt;
}

}  // namespace malha
