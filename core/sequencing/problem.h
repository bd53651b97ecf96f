#pragma once

/// @file
/// A sequencing problem: a robot in its cell, the tasks to visit, an optional home, and
/// how to solve it. Frames: W world, B robot base, T tool, K a task's target frame.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/collision/checkers.h"
#include "core/geometry/pose.h"
#include "core/gtsp/solver.h"
#include "core/kinematics/ik_solutions.h"
#include "core/kinematics/joint_space.h"
#include "core/refine/shortcut.h"
#include "core/refine/stomp.h"
#include "core/roadmap/edge_costs.h"
#include "core/roadmap/roadmap.h"
#include "core/sequencing/correlation.h"
#include "core/sequencing/leg_cache.h"

namespace taskseq::sequencing {

/// One task: reach X_WK with the tool (its position only, if position_only).
struct Task {
  std::string id;
  geometry::Pose X_WK;
  bool position_only = false;
  /// > 0: the tool may turn freely about its z axis (drilling, welding); IK solutions are
  /// taken every free_axis_step [rad] of the turn.
  double free_axis_step = 0.0;
};

/// The robot in its cell, as the pipeline needs it: joint space, IK, FK and collisions.
/// Implementations are immutable and thread-safe.
class RobotCell {
 public:
  virtual ~RobotCell() = default;

  /// The joint space (types and the limits in force for this problem).
  virtual const kinematics::JointSpace& joint_space() const = 0;

  /// Every IK solution of `task`, angles wrapped to [-pi, pi) (torus copies come later).
  virtual kinematics::IkSolutions SolveIk(const Task& task) const = 0;

  /// X_WT, the tool in the world at q.
  virtual geometry::Pose CalcToolPose(const Eigen::VectorXd& q) const = 0;

  /// The collision checker of the robot among its obstacles.
  virtual const collision::ConfigurationChecker& checker() const = 0;
};

/// Which method solves the problem.
enum class Method {
  kTaskseq,  ///< GTSP over all IK solutions and their torus copies (this project).
  kRoboTsp,  ///< Task-space TSP, then one configuration per task (Suarez-Ruiz et al. 2018).
};

/// When edge costs are estimated.
enum class EdgeCostMode {
  kAuto,   ///< Eager for arms with up to 3 joints, lazy beyond.
  kEager,  ///< Every correlated configuration pair before the GTSP (the seed paper).
  kLazy,   ///< Pairs start at their joint distance (a lower bound); only the legs a tour
           ///< uses are collision-checked, and the GTSP re-solves until its tour's legs are
           ///< all checked. For 6-7 joints, where correlated pairs number in the 100,000s.
};

/// How to solve.
struct SequencingOptions {
  Method method = Method::kTaskseq;
  CorrelationOptions correlation;
  roadmap::RoadmapOptions roadmap;
  roadmap::EdgeCostOptions edge_costs;
  /// Motion resolution [rad] of edge-cost estimation and refinement.
  double resolution = collision::MotionChecker::kDefaultResolution;
  /// Resolution [rad] at which every returned leg is validated: 1 mrad, the bar a cell's
  /// legs are held to (at 2 mrad a refined cage leg grazed a bar between two samples).
  double validation_resolution = 0.001;
  /// Unset: kDefault with eager edge costs, kFast with lazy ones (whose GTSP solves run on
  /// provisional costs and repeat).
  std::optional<gtsp::GtspMode> gtsp_mode;
  /// Outer safety stop [s] of each GTSP solve (which ends on its iteration budget); when it
  /// binds, the result's stop_reason says so.
  double gtsp_time_limit_s = 30.0;
  /// Lazy confirmation: GTSP re-solves with refined costs, until the tour is stable.
  int confirmation_rounds = 6;
  EdgeCostMode edge_cost_mode = EdgeCostMode::kAuto;
  /// Lazy edge costs: most GTSP re-solves before the best checked tour is taken.
  int lazy_rounds = 40;
  /// Lazy edge costs: re-solves in a row that may find no passable tour 0.1 % cheaper than
  /// the cheapest one checked before that one is taken (in clutter every tour can have a few
  /// legs whose checks raise them, so the rounds would otherwise run to lazy_rounds). On the
  /// UR5 examples the cheapest passable tour came at the first or second re-solve: three
  /// keep those tours and spare two re-solves.
  int lazy_patience = 3;
  refine::ShortcutOptions shortcut;
  refine::StompOptions stomp;
  bool smooth = true;  ///< Run STOMP after shortcutting.
  /// RRTConnect iterations of a fresh plan per leg, kept when shorter; 0 disables it. An
  /// iteration bound, not a time budget, so a seed gives one tour on any machine load.
  long fresh_plan_iterations = 200;
  /// Waypoint spacing [rad] of the dense leg paths in the result.
  double output_step = 0.05;
  uint64_t seed = 1;
  int num_threads = 0;  ///< 0: all cores. Results do not depend on it.
  /// Estimated memory [bytes] the solve may use (its own roadmap, configurations, pairs,
  /// GTSP matrices); past it the solve fails with ResourceExhausted. 0: no limit.
  double memory_limit_bytes = 0.0;
};

/// A problem: not owning the cell, which must outlive the solve.
struct Problem {
  const RobotCell* cell = nullptr;
  std::vector<Task> tasks;
  std::optional<Eigen::VectorXd> q_home;  ///< When set, the tour starts and ends here.
  /// A roadmap built before for this cell (same joint space and checker), shared between
  /// solves; null: the solve builds its own. Its edge verdicts fill in as solves use them.
  const roadmap::Roadmap* roadmap = nullptr;
  /// Legs learned by earlier solves in this cell (with this roadmap), read and filled in;
  /// null: none. It changes no result, only how fast it comes.
  LegCache* leg_cache = nullptr;
  /// Task ids ("home" for home) in the order of an earlier tour: they seed the GTSP in place
  /// of the task-space tour (the torus pass is seeded so with the window's tour). Unknown ids
  /// are skipped; tasks missing from it are inserted where they lengthen it least. A tour
  /// seeded so stays near the earlier one, and may cost more than the fresh solve's.
  std::vector<std::string> warm_start_order;
};

}  // namespace taskseq::sequencing
