#pragma once
// Half-edge invariants every built mesh must satisfy, checked by the topology tests.
#include <gtest/gtest.h>

#include "topology/halfedge_mesh.hpp"

namespace malha::testing {

inline void expect_halfedge_invariants(const HalfedgeMesh& m) {
  ASSERT_EQ(m.num_halfedges() % 2, 0u);
  for (Halfedge h : m.halfedges()) {
    ASSERT_EQ(m.twin(m.twin(h)), h);
    ASSERT_NE(m.twin(h), h);
    ASSERT_TRUE(m.next(h).valid()) << "half-edge " << h.idx() << " has no next";
    ASSERT_TRUE(m.prev(h).valid()) << "half-edge " << h.idx() << " has no prev";
    ASSERT_EQ(m.prev(m.next(h)), h);
    ASSERT_EQ(m.next(m.prev(h)), h);
    ASSERT_EQ(m.tail(m.next(h)), m.tip(h)) << "next must leave where h arrives";
    ASSERT_EQ(m.face(m.next(h)), m.face(h)) << "a face loop leaves its face";
    ASSERT_FALSE(m.is_boundary(h) && m.is_boundary(m.twin(h))) << "edge without a face";
    ASSERT_EQ(m.edge(h), m.edge(m.twin(h)));
    ASSERT_NE(m.tip(h), m.tail(h)) << "loop edge";
  }
  for (Edge e : m.edges()) {
    ASSERT_EQ(m.edge(m.halfedge(e, 0)), e);
    ASSERT_EQ(m.edge(m.halfedge(e, 1)), e);
  }
  for (Face f : m.faces()) {
    // Every face loop closes after a finite number of steps, all in the face.
    std::size_t n = 0;
    Halfedge h = m.halfedge(f);
    do {
      ASSERT_EQ(m.face(h), f);
      h = m.next(h);
      ASSERT_LE(++n, m.num_halfedges());
    } while (h != m.halfedge(f));
    ASSERT_GE(n, 3u);
  }
  for (Vertex v : m.vertices()) {
    const Halfedge out = m.outgoing_halfedge(v);
    if (!out.valid()) continue;
    ASSERT_EQ(m.tail(out), v);
    // One fan per vertex: rotation reaches every outgoing half-edge of v.
    std::size_t fan = 0;
    for (Halfedge h : m.outgoing(v)) {
      ASSERT_EQ(m.tail(h), v);
      ++fan;
    }
    std::size_t all = 0;
    for (Halfedge h : m.halfedges()) all += m.tail(h) == v;
    ASSERT_EQ(fan, all) << "vertex " << v.idx() << " has several fans";
    // A boundary vertex starts its fan at its boundary half-edge.
    std::size_t boundary_out = 0;
    for (Halfedge h : m.outgoing(v)) boundary_out += m.is_boundary(h);
    if (boundary_out) {
      ASSERT_TRUE(m.is_boundary(out));
    }
  }
}

}  // namespace malha::testing
