#pragma once
// An index-based half-edge mesh: connectivity only. Positions and every other per-element
// datum live outside, in flat arrays indexed by handle (see attributes below), so geometry and
// I/O stay free functions. Half-edges come in pairs: twin(h) = h ^ 1 and edge(h) = h >> 1.
#include <cstdint>
#include <iterator>
#include <vector>

#include "malha/topology/handles.hpp"
#include "malha/topology/polygon_soup.hpp"
#include "malha/topology/soup_analysis.hpp"

namespace malha {

/// A dense per-element array indexed by one handle kind (after geometry-central's VertexData).
template <class H, class T>
class ElementData {
 public:
  ElementData() = default;
  ElementData(std::size_t n, const T& value = T()) : data_(n, value) {}
  T& operator[](H h) { return data_[h.idx()]; }
  const T& operator[](H h) const { return data_[h.idx()]; }
  std::size_t size() const { return data_.size(); }
  std::vector<T>& raw() { return data_; }
  const std::vector<T>& raw() const { return data_; }

 private:
  std::vector<T> data_;
};
template <class T> using VertexData = ElementData<Vertex, T>;
template <class T> using HalfedgeData = ElementData<Halfedge, T>;
template <class T> using EdgeData = ElementData<Edge, T>;
template <class T> using FaceData = ElementData<Face, T>;

/// A range over all handles 0..n-1 of one kind.
template <class H>
class HandleRange {
 public:
  class iterator {
   public:
    using iterator_category = std::forward_iterator_tag;
    using value_type = H;
    using difference_type = std::ptrdiff_t;
    using pointer = const H*;
    using reference = H;
    explicit iterator(std::uint32_t i) : i_(i) {}
    H operator*() const { return H(i_); }
    iterator& operator++() { ++i_; return *this; }
    bool operator!=(const iterator& o) const { return i_ != o.i_; }
    bool operator==(const iterator& o) const { return i_ == o.i_; }
   private:
    std::uint32_t i_;
  };
  explicit HandleRange(std::size_t n) : n_(static_cast<std::uint32_t>(n)) {}
  iterator begin() const { return iterator(0); }
  iterator end() const { return iterator(n_); }
  std::size_t size() const { return n_; }
 private:
  std::uint32_t n_;
};

/// What the half-edge build had to repair to represent the soup as a manifold.
struct BuildLog {
  std::size_t nonmanifold_edges = 0;     ///< edges with more than two faces (extra faces cut off)
  std::size_t nonmanifold_vertices = 0;  ///< vertices whose faces form several fans (split)
  /// For every vertex added by splitting, the soup vertex it copies (positions[source]).
  std::vector<std::uint32_t> split_vertex_source;
};

class HalfedgeMesh {
 public:
  HalfedgeMesh() = default;

  /// Builds the mesh from a soup that is consistently oriented (orient_faces) and free of
  /// degenerate faces (clean_soup). An edge with more than two faces keeps one pair of
  /// opposite faces and the others are cut apart along it; a vertex with several face fans is
  /// split into one vertex per fan, appended after the soup's vertices (see BuildLog).
  /// Vertices no face uses stay as isolated vertices.
  /// Throws TopologyError if two faces traverse a shared edge in the same direction.
  static HalfedgeMesh from_soup(const PolygonSoup& soup, const EdgeTable& edges,
                                BuildLog* log = nullptr);
  /// Convenience: builds the edge table itself.
  static HalfedgeMesh from_soup(const PolygonSoup& soup, BuildLog* log = nullptr);

  std::size_t num_vertices() const { return vertex_out_.size(); }
  std::size_t num_halfedges() const { return tip_.size(); }
  std::size_t num_edges() const { return tip_.size() / 2; }
  std::size_t num_faces() const { return face_halfedge_.size(); }

  HandleRange<Vertex> vertices() const { return HandleRange<Vertex>(num_vertices()); }
  HandleRange<Halfedge> halfedges() const { return HandleRange<Halfedge>(num_halfedges()); }
  HandleRange<Edge> edges() const { return HandleRange<Edge>(num_edges()); }
  HandleRange<Face> faces() const { return HandleRange<Face>(num_faces()); }

  // Navigation.
  Halfedge twin(Halfedge h) const { return Halfedge(h.idx() ^ 1u); }
  Halfedge next(Halfedge h) const { return next_[h.idx()]; }
  Halfedge prev(Halfedge h) const { return prev_[h.idx()]; }
  Vertex tip(Halfedge h) const { return tip_[h.idx()]; }
  Vertex tail(Halfedge h) const { return tip_[h.idx() ^ 1u]; }
  Face face(Halfedge h) const { return face_[h.idx()]; }
  Edge edge(Halfedge h) const { return Edge(h.idx() >> 1); }
  Halfedge halfedge(Edge e, int i = 0) const { return Halfedge((e.idx() << 1) | (i & 1)); }
  Halfedge halfedge(Face f) const { return face_halfedge_[f.idx()]; }
  /// An outgoing half-edge of v; the boundary one if v is on the boundary; invalid if isolated.
  Halfedge outgoing_halfedge(Vertex v) const { return vertex_out_[v.idx()]; }

  bool is_boundary(Halfedge h) const { return !face_[h.idx()].valid(); }
  bool is_boundary(Edge e) const { return is_boundary(halfedge(e, 0)) || is_boundary(halfedge(e, 1)); }
  bool is_boundary(Vertex v) const {
    Halfedge h = outgoing_halfedge(v);
    return h.valid() && is_boundary(h);
  }
  bool is_isolated(Vertex v) const { return !outgoing_halfedge(v).valid(); }

  /// The next outgoing half-edge of tail(h) in rotation order.
  Halfedge rotate(Halfedge h) const { return twin(prev(h)); }

  /// Outgoing half-edges of a vertex, in rotation order, starting at outgoing_halfedge(v).
  std::vector<Halfedge> outgoing(Vertex v) const;
  /// Number of edges at v.
  std::size_t valence(Vertex v) const;
  /// Half-edges of a face in order (face(h) == f for each).
  std::vector<Halfedge> halfedges(Face f) const;
  /// Vertices of a face in order.
  std::vector<Vertex> vertices(Face f) const;
  /// The half-edge from a to b, or invalid.
  Halfedge find_halfedge(Vertex a, Vertex b) const;

  /// Each boundary loop as its first boundary half-edge.
  std::vector<Halfedge> boundary_loops() const;
  /// Connected component of every vertex (through edges); returns the number of components.
  std::size_t connected_components(VertexData<std::uint32_t>& component) const;

 private:
  std::vector<Halfedge> next_, prev_;
  std::vector<Vertex> tip_;
  std::vector<Face> face_;
  std::vector<Halfedge> vertex_out_;
  std::vector<Halfedge> face_halfedge_;
};

/// The mesh's faces as vertex-index lists, in face order (for geometry that runs every step).
FaceList face_list(const HalfedgeMesh& mesh);

}  // namespace malha
