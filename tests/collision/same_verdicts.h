#pragma once

// Bounds must never change a verdict: the world with the prefilter against the exact world.

#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "core/collision/fcl_world.h"
#include "core/common/random.h"

namespace taskseq::collision::testing {

/// Checks `n` uniform configurations of a three-joint arm in [-pi, pi)^3 with both worlds
/// and expects the same verdict for each; returns how many collide (-1 at the first that
/// differs).
inline int CollidingWithTheSameVerdicts(const FclWorld& exact, const FclWorld& bounded,
                                        common::Rng& rng, int n) {
  constexpr double kPi = std::numbers::pi;
  int colliding = 0;
  for (int k = 0; k < n; ++k) {
    const Eigen::VectorXd q =
        Eigen::Vector3d(rng.Uniform(-kPi, kPi), rng.Uniform(-kPi, kPi), rng.Uniform(-kPi, kPi));
    const bool free = exact.IsFree(q);
    const bool bounded_free = bounded.IsFree(q);
    EXPECT_EQ(bounded_free, free) << q.transpose();
    if (bounded_free != free) return -1;
    colliding += !free;
  }
  return colliding;
}

}  // namespace taskseq::collision::testing
