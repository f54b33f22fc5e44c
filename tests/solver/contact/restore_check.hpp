#pragma once
// A simulation restored mid-contact must continue with the same bits: the self-contact pass's
// caches (its near list, the last pass's pairs) are not in a snapshot.
#include <gtest/gtest.h>

#include <memory>

#include "malha/solver/simulation.hpp"

namespace malha::testing {

// Runs `before` steps of `p` (by then more than `least_close_pairs` close pairs), restores a
// second simulation from the first's snapshot, and checks both give the same positions and
// velocities over `after` more steps; returns the state they end in.
inline State expect_restored_run_matches(const std::shared_ptr<const Problem>& p, int before, int after,
                                         long least_close_pairs) {
  Simulation a(p);
  State s = p->initial_state();
  for (int k = 0; k < before; ++k) a.advance(s);
  EXPECT_GT(a.self_contact().most_close_pairs, least_close_pairs) << "in contact by then";
  Simulation b(p);
  b.restore(a.snapshot());
  State t = s;
  for (int k = 0; k < after; ++k) {
    a.advance(s);
    b.advance(t);
    if (!(s.R == t.R && s.V == t.V)) {
      ADD_FAILURE() << "step " << k << " after the restore differs";
      break;
    }
  }
  return s;
}

}  // namespace malha::testing
