#include "malha/topology/halfedge_mesh.hpp"

#include <algorithm>

#include "malha/topology/error.hpp"

namespace malha {

HalfedgeMesh HalfedgeMesh::from_soup(const PolygonSoup& soup, BuildLog* log) {
  return from_soup(soup, build_edge_table(soup), log);
}

HalfedgeMesh HalfedgeMesh::from_soup(const PolygonSoup& soup, const EdgeTable& t, BuildLog* log) {
  BuildLog local;
  BuildLog& L = log ? *log : local;
  L = BuildLog{};
  HalfedgeMesh m;
  const std::size_t nc = soup.face_vertices.size();
  const std::size_t nf = soup.num_faces();
  auto next_corner = [&](std::uint32_t c) {
    const std::uint32_t f = t.corner_face[c];
    return c + 1 == soup.face_start[f + 1] ? soup.face_start[f] : c + 1;
  };
  auto tail_of = [&](std::uint32_t c) { return soup.face_vertices[c]; };
  auto tip_of = [&](std::uint32_t c) { return soup.face_vertices[next_corner(c)]; };

  // 1. Pair corners into edges. Boundary half-edges get no face and are linked in step 3.
  std::vector<std::uint32_t> corner_he(nc);
  m.tip_.reserve(2 * t.num_edges() + 8);
  m.face_.reserve(2 * t.num_edges() + 8);
  auto add_pair = [&](std::uint32_t c, long c_twin) {
    const auto h = static_cast<std::uint32_t>(m.tip_.size());
    corner_he[c] = h;
    m.tip_.emplace_back(tip_of(c));
    m.face_.emplace_back(t.corner_face[c]);
    if (c_twin >= 0) {
      const auto ct = static_cast<std::uint32_t>(c_twin);
      corner_he[ct] = h + 1;
      m.tip_.emplace_back(tip_of(ct));
      m.face_.emplace_back(t.corner_face[ct]);
    } else {
      m.tip_.emplace_back(tail_of(c));
      m.face_.emplace_back();
    }
  };
  for (std::size_t e = 0; e < t.num_edges(); ++e) {
    const std::uint32_t* cs = t.corners.data() + t.corner_start[e];
    const std::size_t k = t.valence(e);
    if (k == 1) {
      add_pair(cs[0], -1);
      continue;
    }
    // Find one pair of faces that traverse the edge in opposite directions.
    long pi = -1, pj = -1;
    for (std::size_t i = 0; i < k && pi < 0; ++i)
      for (std::size_t j = i + 1; j < k; ++j)
        if (tail_of(cs[i]) != tail_of(cs[j])) {
          pi = static_cast<long>(i);
          pj = static_cast<long>(j);
          break;
        }
    if (k == 2 && pi < 0)
      throw TopologyError("faces " + std::to_string(t.corner_face[cs[0]]) + " and " +
                          std::to_string(t.corner_face[cs[1]]) + " traverse edge (" +
                          std::to_string(t.a[e]) + ", " + std::to_string(t.b[e]) +
                          ") in the same direction: orientation is inconsistent");
    if (k > 2) ++L.nonmanifold_edges;
    if (pi >= 0) add_pair(cs[pi], static_cast<long>(cs[pj]));
    for (std::size_t i = 0; i < k; ++i)
      if (static_cast<long>(i) != pi && static_cast<long>(i) != pj) add_pair(cs[i], -1);
  }

  // 2. Face cycles.
  const std::size_t nh = m.tip_.size();
  m.next_.assign(nh, Halfedge());
  m.prev_.assign(nh, Halfedge());
  m.face_halfedge_.resize(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    m.face_halfedge_[f] = Halfedge(corner_he[soup.face_start[f]]);
    for (std::uint32_t c = soup.face_start[f]; c < soup.face_start[f + 1]; ++c) {
      const Halfedge h(corner_he[c]), n(corner_he[next_corner(c)]);
      m.next_[h.idx()] = n;
      m.prev_[n.idx()] = h;
    }
  }

  // 3. Boundary cycles: the boundary half-edge after b (u -> w) leaves w, found by rotating
  //    around w through faces from twin(b) until the next boundary half-edge.
  for (std::uint32_t b = 0; b < nh; ++b) {
    if (m.face_[b].valid()) continue;
    Halfedge o = m.twin(Halfedge(b));
    std::size_t guard = 0;
    while (!m.is_boundary(o)) {
      o = m.twin(m.prev(o));
      if (++guard > nh) throw TopologyError("corrupt vertex fan while linking boundary");
    }
    m.next_[b] = o;
    m.prev_[o.idx()] = Halfedge(b);
  }

  // 4. Vertex fans. Every outgoing half-edge of a manifold vertex is reached by rotation from
  //    one of them; a vertex with several fans is split, one new vertex per extra fan.
  const std::size_t nv = soup.num_vertices();
  std::vector<std::uint32_t> out_start(nv + 1, 0), out_list(nh);
  for (std::uint32_t h = 0; h < nh; ++h) ++out_start[m.tip_[h ^ 1u].idx() + 1];
  for (std::size_t v = 0; v < nv; ++v) out_start[v + 1] += out_start[v];
  {
    std::vector<std::uint32_t> fill(out_start.begin(), out_start.end() - 1);
    for (std::uint32_t h = 0; h < nh; ++h) out_list[fill[m.tip_[h ^ 1u].idx()]++] = h;
  }
  m.vertex_out_.assign(nv, Halfedge());
  std::vector<char> visited(nh, 0);
  for (std::uint32_t v = 0; v < nv; ++v) {
    bool first_fan = true;
    for (std::uint32_t k = out_start[v]; k < out_start[v + 1]; ++k) {
      const Halfedge seed(out_list[k]);
      if (visited[seed.idx()]) continue;
      // Walk the fan once to mark it and to find its boundary half-edge, if any.
      Halfedge start = seed, h = seed;
      do {
        visited[h.idx()] = 1;
        if (m.is_boundary(h)) start = h;
        h = m.rotate(h);
      } while (h != seed);
      Vertex owner(v);
      if (!first_fan) {
        owner = Vertex(static_cast<std::uint32_t>(m.vertex_out_.size()));
        m.vertex_out_.emplace_back();
        L.split_vertex_source.push_back(v);
        h = seed;
        do {
          m.tip_[h.idx() ^ 1u] = owner;
          h = m.rotate(h);
        } while (h != seed);
      } else if (out_start[v + 1] - out_start[v] > 0) {
        first_fan = false;
      }
      m.vertex_out_[owner.idx()] = start;
    }
  }
  std::vector<std::uint32_t> split_originals(L.split_vertex_source);
  std::sort(split_originals.begin(), split_originals.end());
  L.nonmanifold_vertices = static_cast<std::size_t>(
      std::unique(split_originals.begin(), split_originals.end()) - split_originals.begin());
  return m;
}

std::vector<Halfedge> HalfedgeMesh::outgoing(Vertex v) const {
  std::vector<Halfedge> out;
  const Halfedge start = outgoing_halfedge(v);
  if (!start.valid()) return out;
  Halfedge h = start;
  do {
    out.push_back(h);
    h = rotate(h);
  } while (h != start);
  return out;
}

std::size_t HalfedgeMesh::valence(Vertex v) const {
  std::size_t n = 0;
  const Halfedge start = outgoing_halfedge(v);
  if (!start.valid()) return 0;
  Halfedge h = start;
  do {
    ++n;
    h = rotate(h);
  } while (h != start);
  return n;
}

std::vector<Halfedge> HalfedgeMesh::halfedges(Face f) const {
  std::vector<Halfedge> hs;
  const Halfedge start = halfedge(f);
  Halfedge h = start;
  do {
    hs.push_back(h);
    h = next(h);
  } while (h != start);
  return hs;
}

std::vector<Vertex> HalfedgeMesh::vertices(Face f) const {
  std::vector<Vertex> vs;
  for (Halfedge h : halfedges(f)) vs.push_back(tail(h));
  return vs;
}

Halfedge HalfedgeMesh::find_halfedge(Vertex a, Vertex b) const {
  const Halfedge start = outgoing_halfedge(a);
  if (!start.valid()) return Halfedge();
  Halfedge h = start;
  do {
    if (tip(h) == b) return h;
    h = rotate(h);
  } while (h != start);
  return Halfedge();
}

std::vector<Halfedge> HalfedgeMesh::boundary_loops() const {
  std::vector<Halfedge> loops;
  std::vector<char> seen(num_halfedges(), 0);
  for (Halfedge h : halfedges()) {
    if (!is_boundary(h) || seen[h.idx()]) continue;
    loops.push_back(h);
    Halfedge g = h;
    do {
      seen[g.idx()] = 1;
      g = next(g);
    } while (g != h);
  }
  return loops;
}

std::size_t HalfedgeMesh::connected_components(VertexData<std::uint32_t>& component) const {
  const std::uint32_t unset = Vertex::invalid_index;
  component = VertexData<std::uint32_t>(num_vertices(), unset);
  std::uint32_t count = 0;
  std::vector<Vertex> stack;
  for (Vertex s : vertices()) {
    if (component[s] != unset) continue;
    component[s] = count;
    stack.push_back(s);
    while (!stack.empty()) {
      const Vertex v = stack.back();
      stack.pop_back();
      const Halfedge start = outgoing_halfedge(v);
      if (!start.valid()) continue;
      Halfedge h = start;
      do {
        const Vertex w = tip(h);
        if (component[w] == unset) {
          component[w] = count;
          stack.push_back(w);
        }
        h = rotate(h);
      } while (h != start);
    }
    ++count;
  }
  return count;
}

FaceList face_list(const HalfedgeMesh& mesh) {
  FaceList f;
  for (Face face : mesh.faces()) {
    for (Vertex v : mesh.vertices(face)) f.face_vertices.push_back(v.idx());
    f.face_start.push_back(static_cast<std::uint32_t>(f.face_vertices.size()));
  }
  return f;
}

}  // namespace malha
