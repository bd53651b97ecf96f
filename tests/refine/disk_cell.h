#pragma once

/// @file
/// A 2-D joint space with a disk of radius 0.5 at the origin, checked at a fine resolution:
/// the cell the refinement tests shorten and smooth legs in.

#include <Eigen/Core>

#include "core/collision/motion_checker.h"
#include "core/kinematics/joint_space.h"
#include "tests/roadmap/fake_worlds.h"

namespace taskseq::refine::testing {

/// The disk cell: joints in [-2, 2], motions checked every 2 mrad.
struct DiskCell {
  kinematics::JointSpace space = kinematics::JointSpace::Symmetric(2, 2.0);
  roadmap::testing::DiskWorld world{{{Eigen::Vector2d(0, 0), 0.5}}};
  collision::MotionChecker fine{space, world, 0.002};
};

}  // namespace taskseq::refine::testing
