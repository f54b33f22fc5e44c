#include "malha/topology/soup_analysis.hpp"

#include <algorithm>
#include <vector>
#include <numeric>

#include "malha/topology/error.hpp"

namespace malha {

void check_soup_indices(const PolygonSoup& soup) {
  const std::size_t nv = soup.num_vertices();
  for (std::size_t f = 0; f < soup.num_faces(); ++f) {
    if (soup.face_size(f) < 3)
      throw TopologyError("face " + std::to_string(f) + " has " +
                          std::to_string(soup.face_size(f)) + " vertices (at least 3 needed)");
    for (auto it = soup.face_begin(f); it != soup.face_end(f); ++it)
      if (*it >= nv)
        throw TopologyError("face " + std::to_string(f) + " uses vertex " + std::to_string(*it) +
                            " but there are only " + std::to_string(nv) + " vertices");
  }
}

EdgeTable build_edge_table(const PolygonSoup& soup) {
  EdgeTable t;
  const std::size_t nv = soup.num_vertices();
  const std::size_t nc = soup.face_vertices.size();
  t.corner_face.resize(nc);
  for (std::size_t f = 0; f < soup.num_faces(); ++f)
    for (std::uint32_t c = soup.face_start[f]; c < soup.face_start[f + 1]; ++c)
      t.corner_face[c] = static_cast<std::uint32_t>(f);

  auto corner_ends = [&](std::uint32_t c, std::uint32_t& lo, std::uint32_t& hi) {
    const std::size_t f = t.corner_face[c];
    const std::uint32_t next = (c + 1 == soup.face_start[f + 1]) ? soup.face_start[f] : c + 1;
    lo = soup.face_vertices[c];
    hi = soup.face_vertices[next];
    if (lo > hi) std::swap(lo, hi);
  };

  // Counting sort of corners by their smaller endpoint, then group by the larger one.
  std::vector<std::uint32_t> bucket_start(nv + 1, 0);
  for (std::uint32_t c = 0; c < nc; ++c) {
    std::uint32_t lo, hi;
    corner_ends(c, lo, hi);
    ++bucket_start[lo + 1];
  }
  std::partial_sum(bucket_start.begin(), bucket_start.end(), bucket_start.begin());
  std::vector<std::uint32_t> by_lo(nc), fill(bucket_start.begin(), bucket_start.end() - 1);
  std::vector<std::uint32_t> corner_hi(nc);
  for (std::uint32_t c = 0; c < nc; ++c) {
    std::uint32_t lo, hi;
    corner_ends(c, lo, hi);
    corner_hi[c] = hi;
    by_lo[fill[lo]++] = c;
  }
  t.corner_edge.assign(nc, 0);
  t.corners.reserve(nc);
  t.a.reserve(nc / 2 + 1);
  t.b.reserve(nc / 2 + 1);
  t.corner_start.reserve(nc / 2 + 2);
  for (std::uint32_t v = 0; v < nv; ++v) {
    auto first = by_lo.begin() + bucket_start[v], last = by_lo.begin() + bucket_start[v + 1];
    // Buckets are small (a vertex's valence), so a stable insertion-like sort is cheap.
    std::stable_sort(first, last, [&](std::uint32_t x, std::uint32_t y) {
      return corner_hi[x] < corner_hi[y];
    });
    for (auto it = first; it != last;) {
      const std::uint32_t hi = corner_hi[*it];
      const auto e = static_cast<std::uint32_t>(t.a.size());
      t.a.push_back(v);
      t.b.push_back(hi);
      for (; it != last && corner_hi[*it] == hi; ++it) {
        t.corners.push_back(*it);
        t.corner_edge[*it] = e;
      }
      t.corner_start.push_back(static_cast<std::uint32_t>(t.corners.size()));
    }
  }
  return t;
}

PolygonSoup clean_soup(const PolygonSoup& soup, SoupRepair& repair, EdgeTable* edges) {
  PolygonSoup out;
  out.positions = soup.positions;
  out.face_vertices.reserve(soup.face_vertices.size());
  out.face_start.reserve(soup.face_start.size());
  repair.kept_faces.clear();
  repair.kept_faces.reserve(soup.num_faces());
  std::vector<std::uint32_t> face, key;
  for (std::size_t f = 0; f < soup.num_faces(); ++f) {
    face.clear();
    for (auto it = soup.face_begin(f); it != soup.face_end(f); ++it)
      if (face.empty() || face.back() != *it) face.push_back(*it);
    while (face.size() > 1 && face.front() == face.back()) face.pop_back();
    key = face;
    std::sort(key.begin(), key.end());
    if (face.size() < 3 || std::adjacent_find(key.begin(), key.end()) != key.end()) {
      if (repair.first_degenerate_face < 0) repair.first_degenerate_face = static_cast<long>(f);
      ++repair.degenerate_faces;
      continue;
    }
    repair.collapsed_corners += soup.face_size(f) - face.size();
    out.add_face(face);
    repair.kept_faces.push_back(static_cast<std::uint32_t>(f));
  }
  // Repeated faces (same vertex set, either orientation) share every edge, in particular the
  // edge from the face's smallest vertex to the smaller of that vertex's two face neighbours;
  // comparing only faces that meet at that key edge finds them all in one pass.
  EdgeTable t = build_edge_table(out);
  auto key_edge = [&](std::size_t f) {
    const std::uint32_t* v = out.face_begin(f);
    const std::size_t n = out.face_size(f);
    std::size_t i = static_cast<std::size_t>(std::min_element(v, v + n) - v);
    const std::uint32_t before = v[(i + n - 1) % n], after = v[(i + 1) % n];
    // The corner leaving v[i] is edge (v[i], after); the one arriving is (before, v[i]).
    const std::uint32_t c = after < before ? out.face_start[f] + static_cast<std::uint32_t>(i)
                                           : out.face_start[f] + static_cast<std::uint32_t>((i + n - 1) % n);
    return t.corner_edge[c];
  };
  auto same_vertex_set = [&](std::size_t f, std::size_t g) {
    if (out.face_size(f) != out.face_size(g)) return false;
    std::vector<std::uint32_t> a(out.face_begin(f), out.face_end(f)), b(out.face_begin(g), out.face_end(g));
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    return a == b;
  };
  std::vector<char> repeated(out.num_faces(), 0);
  std::size_t n_repeated = 0;
  for (std::size_t e = 0; e < t.num_edges(); ++e) {
    const std::size_t k = t.valence(e);
    if (k < 2) continue;
    const std::uint32_t* cs = t.corners.data() + t.corner_start[e];
    for (std::size_t i = 0; i < k; ++i) {
      const std::uint32_t f = t.corner_face[cs[i]];
      if (repeated[f] || key_edge(f) != e) continue;
      for (std::size_t j = i + 1; j < k; ++j) {
        const std::uint32_t g = t.corner_face[cs[j]];
        if (!repeated[g] && g != f && same_vertex_set(f, g)) {
          const std::uint32_t dropped = std::max(f, g);  // keep the face listed first
          repeated[dropped] = 1;
          ++n_repeated;
          const long input = static_cast<long>(repair.kept_faces[dropped]);
          if (repair.first_repeated_face < 0 || input < repair.first_repeated_face) repair.first_repeated_face = input;
        }
      }
    }
  }
  repair.repeated_faces = n_repeated;
  if (n_repeated == 0) {
    if (edges) *edges = std::move(t);
    return out;
  }
  PolygonSoup kept;
  kept.positions = std::move(out.positions);
  std::vector<std::uint32_t> kept_faces;
  for (std::size_t f = 0; f < out.num_faces(); ++f) {
    if (repeated[f]) continue;
    kept.face_vertices.insert(kept.face_vertices.end(), out.face_begin(f), out.face_end(f));
    kept.face_start.push_back(static_cast<std::uint32_t>(kept.face_vertices.size()));
    kept_faces.push_back(repair.kept_faces[f]);
  }
  repair.kept_faces = std::move(kept_faces);
  if (edges) *edges = build_edge_table(kept);
  return kept;
}

namespace {
// Direction in which face f traverses edge (lo, hi): +1 for lo->hi, -1 for hi->lo.
int corner_direction(const PolygonSoup& soup, const EdgeTable& t, std::uint32_t c) {
  return soup.face_vertices[c] == t.a[t.corner_edge[c]] ? +1 : -1;
}

void flip_face(PolygonSoup& soup, EdgeTable& t, std::size_t f) {
  // Reversing (v0 v1 ... vk) into (v0 vk ... v1) keeps v0 first; corner c then means a
  // different edge, so the table's corner records of this face are rewritten too.
  const std::uint32_t s = soup.face_start[f], e = soup.face_start[f + 1];
  std::reverse(soup.face_vertices.begin() + s + 1, soup.face_vertices.begin() + e);
  const std::uint32_t n = e - s;
  std::vector<std::uint32_t> old_edges(t.corner_edge.begin() + s, t.corner_edge.begin() + e);
  // Old corner i (v_i -> v_{i+1}) is new corner n-1-i.
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t oldc = s + i, newc = s + (n - 1 - i);
    const std::uint32_t edge = old_edges[i];
    t.corner_edge[newc] = edge;
    for (std::uint32_t k = t.corner_start[edge]; k < t.corner_start[edge + 1]; ++k)
      if (t.corners[k] == oldc) {
        t.corners[k] = newc | 0x80000000u;  // mark: rewritten in this pass
        break;
      }
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t edge = t.corner_edge[s + i];
    for (std::uint32_t k = t.corner_start[edge]; k < t.corner_start[edge + 1]; ++k)
      t.corners[k] &= 0x7fffffffu;
  }
}
}  // namespace

Orientation orient_faces(PolygonSoup& soup, EdgeTable& t) {
  Orientation result;
  const std::size_t nf = soup.num_faces();
  std::vector<signed char> state(nf, 0);  // 0 unvisited, 1 visited
  std::vector<std::uint32_t> queue;  // used as a stack: any visiting order works
  for (std::size_t seed = 0; seed < nf; ++seed) {
    if (state[seed]) continue;
    state[seed] = 1;
    queue.push_back(static_cast<std::uint32_t>(seed));
    while (!queue.empty()) {
      const std::uint32_t f = queue.back();
      queue.pop_back();
      for (std::uint32_t c = soup.face_start[f]; c < soup.face_start[f + 1]; ++c) {
        const std::uint32_t e = t.corner_edge[c];
        if (t.valence(e) != 2) continue;
        const std::uint32_t c0 = t.corners[t.corner_start[e]], c1 = t.corners[t.corner_start[e] + 1];
        const std::uint32_t other = (c0 == c) ? c1 : c0;
        const std::uint32_t g = t.corner_face[other];
        const bool same_direction = corner_direction(soup, t, c) == corner_direction(soup, t, other);
        if (!state[g]) {
          if (same_direction) {
            flip_face(soup, t, g);
            if (result.flipped_faces++ == 0) result.first_flipped_face = static_cast<long>(g);
          }
          state[g] = 1;
          queue.push_back(g);
        } else if (same_direction && result.orientable) {
          result.orientable = false;
          result.conflict_face = static_cast<long>(g);
          result.conflict_edge_a = t.a[e];
          result.conflict_edge_b = t.b[e];
        }
      }
    }
  }
  return result;
}

}  // namespace malha
