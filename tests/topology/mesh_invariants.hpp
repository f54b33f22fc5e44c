#pragma once
// Half-edge invariants every built mesh must satisfy, checked by the topology tests through the
// topology layer's public validity check.
#include <gtest/gtest.h>

#include "malha/topology/validity.hpp"

namespace malha::testing {

inline void expect_halfedge_invariants(const HalfedgeMesh& m) {
  const std::optional<std::string> violation = halfedge_invariant_violation(m);
  EXPECT_FALSE(violation.has_value()) << *violation;
}

}  // namespace malha::testing
