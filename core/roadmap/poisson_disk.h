#pragma once

/// @file
/// Poisson-disk samples of the collision-free joint space: well spread, no two closer than
/// a radius. Mitchell's best-candidate algorithm, checked lazily: each new sample is, of a
/// few uniform candidates, the free one farthest from the samples so far. Candidates are
/// checked farthest first and the first free one is taken, so a sample costs the checks of
/// the candidates farther than it (not of them all). It works in any dimension, gives
/// exactly the requested count, and is deterministic for a seed.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include "absl/status/statusor.h"

#include "core/collision/checkers.h"
#include "core/common/termination.h"
#include "core/kinematics/joint_space.h"

namespace taskseq::roadmap {

/// Options of SamplePoissonDisk.
struct PoissonDiskOptions {
  int target_count = 3000;  ///< Samples wanted (at most, when min_spacing is set).
  /// When > 0 [rad]: no two samples closer than this (dart throwing); sampling ends when
  /// the space is saturated (20 best candidates in a row too close) or at target_count.
  double min_spacing = 0.0;
  int candidates = 8;  ///< Uniform candidates per sample (more: more even spacing).
  uint64_t seed = 1;
  /// Give up after this many collision checks per wanted sample (a nearly blocked space).
  int max_checks_per_sample = 200;
  /// Rounds whose candidates are checked side by side before they are taken in turn; 1 checks
  /// one round at a time. Samples do not depend on it, nor on num_threads.
  int rounds_ahead = 64;
  int num_threads = 0;  ///< 0: all cores.
};

/// Collision-free, well-spread samples, and what it took.
struct PoissonDiskSamples {
  std::vector<Eigen::VectorXd> qs;
  double min_spacing = 0.0;  ///< Smallest distance between two samples [rad].
  long collision_checks = 0;
};

/// Samples the joint-limit box of `space` (continuous joints over [-pi, pi)). Fewer than
/// target_count samples come back only if the free space is too small to find them, or
/// `stop` trips. InvalidArgument for a non-positive count.
absl::StatusOr<PoissonDiskSamples> SamplePoissonDisk(const kinematics::JointSpace& space,
                                                     const collision::ConfigurationChecker& checker,
                                                     const PoissonDiskOptions& options,
                                                     const common::Termination& stop = {});

}  // namespace taskseq::roadmap
