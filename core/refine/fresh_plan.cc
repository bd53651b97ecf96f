#include "core/refine/fresh_plan.h"

#include <algorithm>
#include <chrono>
#include <memory>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include "core/common/random.h"
#include "core/refine/path_validation.h"

namespace taskseq::refine {

namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

// OMPL's RNGs take their seeds from one process-wide generator; ours take a local seed each.
std::uint_fast32_t LocalSeed(uint64_t seed) {
  return static_cast<std::uint_fast32_t>(seed % 4294967291ULL) + 1;
}

// Uniform sampling within the joint limits, from its own seed.
class SeededSampler final : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, uint64_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(LocalSeed(seed));
  }
};

// R^n with our joint space's metric: continuous joints wrap the short way round (their
// bounds are [-pi, pi)), limited ones are Euclidean. Each sampler it hands out is seeded
// from the plan's seed and its allocation count, so a plan is repeatable.
class JointStateSpace final : public ob::RealVectorStateSpace {
 public:
  JointStateSpace(const kinematics::JointSpace& joints, uint64_t seed)
      : ob::RealVectorStateSpace(joints.dof()), joints_(joints), seed_(seed) {
    ob::RealVectorBounds bounds(joints.dof());
    const Eigen::VectorXd lo = joints.lower();
    const Eigen::VectorXd hi = joints.upper();
    for (int i = 0; i < joints.dof(); ++i) {
      bounds.setLow(i, lo[i]);
      bounds.setHigh(i, hi[i]);
    }
    setBounds(bounds);
  }

  Eigen::VectorXd ToEigen(const ob::State* s) const {
    const auto* v = s->as<StateType>();
    return Eigen::Map<const Eigen::VectorXd>(v->values, joints_.dof());
  }
  void FromEigen(const Eigen::VectorXd& q, ob::State* s) const {
    Eigen::Map<Eigen::VectorXd>(s->as<StateType>()->values, joints_.dof()) = q;
  }

  double distance(const ob::State* a, const ob::State* b) const override {
    return joints_.Distance(ToEigen(a), ToEigen(b));
  }
  void interpolate(const ob::State* from, const ob::State* to, double t,
                   ob::State* state) const override {
    FromEigen(joints_.Interpolate(ToEigen(from), ToEigen(to), t), state);
  }
  void enforceBounds(ob::State* state) const override {
    ob::RealVectorStateSpace::enforceBounds(state);
    FromEigen(joints_.Normalize(ToEigen(state)), state);
  }
  ob::StateSamplerPtr allocDefaultStateSampler() const override {
    return std::make_shared<SeededSampler>(this, common::DeriveSeed(seed_, ++samplers_));
  }

 private:
  const kinematics::JointSpace& joints_;
  const uint64_t seed_;
  mutable uint64_t samplers_ = 0;
};

class SeededRrtConnect final : public og::RRTConnect {
 public:
  SeededRrtConnect(const ob::SpaceInformationPtr& si, uint64_t seed) : og::RRTConnect(si) {
    rng_.setLocalSeed(LocalSeed(seed));
    // GNAT, OMPL's default here, picks pivots with an RNG seeded process-wide.
    setNearestNeighbors<ompl::NearestNeighborsLinear>();
  }
};

class SeededSimplifier final : public og::PathSimplifier {
 public:
  SeededSimplifier(const ob::SpaceInformationPtr& si, uint64_t seed) : og::PathSimplifier(si) {
    rng_.setLocalSeed(LocalSeed(seed));
  }
};

// Bridges OMPL's motion validation to ours, so both share one resolution and checker.
class Validator final : public ob::MotionValidator {
 public:
  Validator(const ob::SpaceInformationPtr& si, const JointStateSpace& space,
            const collision::MotionChecker& motion)
      : ob::MotionValidator(si), space_(space), motion_(motion) {}
  bool checkMotion(const ob::State* a, const ob::State* b) const override {
    return motion_.IsFree(space_.ToEigen(a), space_.ToEigen(b));
  }
  bool checkMotion(const ob::State* a, const ob::State* b,
                   std::pair<ob::State*, double>& last) const override {
    const bool ok = checkMotion(a, b);
    if (!ok) last.second = 0.0;
    return ok;
  }

 private:
  const JointStateSpace& space_;
  const collision::MotionChecker& motion_;
};

void SilenceOmpl() {
  static const bool silenced = [] {
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    return true;
  }();
  (void)silenced;
}

}  // namespace

FreshPlan PlanFresh(const Eigen::VectorXd& q_a, const Eigen::VectorXd& q_b,
                    const collision::MotionChecker& motion, const FreshPlanOptions& options,
                    const common::Termination& stop) {
  SilenceOmpl();
  auto state_space = std::make_shared<JointStateSpace>(motion.space(), options.seed);
  auto si = std::make_shared<ob::SpaceInformation>(state_space);
  const collision::ConfigurationChecker& checker = motion.checker();
  si->setStateValidityChecker(
      [&](const ob::State* s) { return checker.IsFree(state_space->ToEigen(s)); });
  si->setMotionValidator(std::make_shared<Validator>(si, *state_space, motion));
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(state_space);
  ob::ScopedState<> goal(state_space);
  state_space->FromEigen(q_a, start.get());
  state_space->FromEigen(q_b, goal.get());
  pdef->setStartAndGoalStates(start, goal);
  SeededRrtConnect planner(si, common::DeriveSeed(options.seed, 0));
  planner.setProblemDefinition(pdef);
  planner.setup();
  // The planner asks once per iteration; the clock is only the outer safety stop.
  FreshPlan out;
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration<double>(std::min(options.time_limit_s, 1e6));
  long iterations = 0;
  const ob::PlannerTerminationCondition ptc([&] {
    if (++iterations > options.max_iterations || stop.ShouldStop()) return true;
    if ((iterations & 15) == 0 && std::chrono::steady_clock::now() > deadline) {
      out.time_limit_hit = true;
      return true;
    }
    return false;
  });
  if (planner.solve(ptc) != ob::PlannerStatus::EXACT_SOLUTION) return out;
  auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
  SeededSimplifier simplifier(si, common::DeriveSeed(options.seed, 1));
  simplifier.simplifyMax(*path);
  std::vector<Eigen::VectorXd> waypoints;
  for (const ob::State* s : path->getStates()) waypoints.push_back(state_space->ToEigen(s));
  waypoints.front() = q_a;
  waypoints.back() = q_b;
  if (IsPathValid(waypoints, motion)) out.path = std::move(waypoints);
  return out;
}

}  // namespace taskseq::refine
