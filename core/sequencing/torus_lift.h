#pragma once

/// @file
/// Torus C-space without the explosion of copies. A revolute joint whose range exceeds 2pi
/// gives every IK solution copies 2pi apart (up to 64 per solution on a 6-joint arm at
/// +-2pi), and materialising the configuration pairs of every copy costs tens of GiB. Instead
/// the solve runs on the torus itself, with such joints continuous (one configuration per IK
/// solution, distances the short way round), and its tour is then lifted into the limits:
/// every leg unwrapped from the copy of the first stop that keeps the whole tour inside
/// them. For a tour that does not wind round a joint and sweeps less than its range this is
/// exact: the lifted tour has the torus tour's cost and collisions, as copies share them.
/// A tour that winds (a cell round the robot, visited in a circle) cannot close inside the
/// limits: one leg must go back the long way round, and is planned anew.

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "absl/status/statusor.h"

#include "core/collision/checkers.h"
#include "core/common/termination.h"
#include "core/kinematics/joint_space.h"
#include "core/sequencing/problem.h"
#include "core/sequencing/result.h"

namespace taskseq::sequencing {

/// `limits` with every revolute joint whose range exceeds 2pi made continuous; nullopt when
/// no joint's does.
std::optional<kinematics::JointSpace> TorusSpace(const kinematics::JointSpace& limits);

/// TorusSpace(limits), but for the joints `walled` marks, which keep their interval in
/// `window` (a WindowSpace of `limits`); nullopt when no joint is left continuous.
std::optional<kinematics::JointSpace> TorusSpace(const kinematics::JointSpace& limits,
                                                 const kinematics::JointSpace& window,
                                                 const std::vector<bool>& walled);

/// `limits` with every revolute joint whose range exceeds 2pi cut to a 2pi window inside it:
/// about the range's middle, or about `q_centre` when that window would not hold it (its
/// value always lies in the window).
/// Every angle has a copy in such a window, so no task becomes unreachable.
kinematics::JointSpace WindowSpace(const kinematics::JointSpace& limits,
                                   const std::optional<Eigen::VectorXd>& q_centre);

/// Per joint, whether `window`'s seam on it is a wall of the cell: for a joint whose range in
/// `limits` exceeds 2pi, none of `samples` configurations drawn in `window` with that joint at
/// its window's lower bound is free. Every motion across a walled seam collides (a UR arm's
/// elbow at +-pi folds the forearm onto the upper arm), so the torus gains nothing by
/// wrapping that joint. A seam free too rarely for the samples to see is taken for a wall:
/// that costs the torus its motions across it, never a collision. Deterministic for `seed`.
/// `stop` is polled before every draw (a mesh check takes tens of microseconds, and six
/// walled joints take about 1,200): Cancelled or DeadlineExceeded once it trips.
absl::StatusOr<std::vector<bool>> WalledSeams(const kinematics::JointSpace& limits,
                                              const kinematics::JointSpace& window,
                                              const collision::ConfigurationChecker& checker,
                                              uint64_t seed, const common::Termination& stop,
                                              int samples = 200);

/// A cell as `cell` is, in another joint space with the same joints. Does not own `cell`.
class CellInSpace final : public RobotCell {
 public:
  CellInSpace(const RobotCell& cell, kinematics::JointSpace space)
      : cell_(cell), space_(std::move(space)) {}
  const kinematics::JointSpace& joint_space() const override { return space_; }
  kinematics::IkSolutions SolveIk(const Task& task) const override { return cell_.SolveIk(task); }
  geometry::Pose CalcToolPose(const Eigen::VectorXd& q) const override {
    return cell_.CalcToolPose(q);
  }
  const collision::ConfigurationChecker& checker() const override { return cell_.checker(); }

 private:
  const RobotCell& cell_;
  kinematics::JointSpace space_;
};

/// Plans leg `leg` of a tour inside the limits from q_from to q_to: a collision-free path
/// from one to the other, NotFound when there is none, any other error to stop.
using LegPlanner = std::function<absl::StatusOr<std::vector<Eigen::VectorXd>>(
    int leg, const Eigen::VectorXd& q_from, const Eigen::VectorXd& q_to)>;

/// Lifts `result`, a tour solved in `torus` (a TorusSpace of `limits`), into `limits`: stops
/// and legs unwrapped, on the joints `torus` wraps, from the copy of the first stop (home's own
/// value, with a home) that keeps the tour inside the limits. A tour that winds round joints closes
/// with one leg sent the long way round them, planned by `plan`: legs are tried cheapest first by
/// the joint distance of that way (a lower bound), until the cheapest planned beats every untried
/// bound, `max_plans` were planned, or the bound leaves the tour no cheaper than `cost_to_beat`.
/// False, with `result` untouched, when no copy keeps the tour inside or no leg could be
/// planned; an error from `plan` other than NotFound is returned.
absl::StatusOr<bool> LiftIntoLimits(const kinematics::JointSpace& limits,
                                    const kinematics::JointSpace& torus,
                                    const std::optional<Eigen::VectorXd>& q_home,
                                    const LegPlanner& plan, int max_plans, SequencingResult& result,
                                    double cost_to_beat = std::numeric_limits<double>::infinity());

/// A lower bound on the cost of the closed tour through `stops` (configurations of `torus`,
/// a TorusSpace, in tour order) once LiftIntoLimits has lifted it: each leg straight the short
/// way round, and when the legs wind round joints, the least extra of sending one of them
/// back the long way.
double LiftedTourBound(const kinematics::JointSpace& torus,
                       const std::vector<Eigen::VectorXd>& stops);

}  // namespace taskseq::sequencing
