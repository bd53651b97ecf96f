#include "core/refine/fresh_plan.h"

#include <mutex>

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "core/refine/path_validation.h"

namespace taskseq::refine {

namespace {

// Bridges OMPL's motion validation to ours, so both share one resolution and checker.
class Validator final : public ompl::base::MotionValidator {
 public:
  Validator(const ompl::base::SpaceInformationPtr& si, const collision::MotionChecker& motion)
      : ompl::base::MotionValidator(si), motion_(motion) {}
  bool checkMotion(const ompl::base::State* a, const ompl::base::State* b) const override {
    return motion_.IsFree(ToEigen(a), ToEigen(b));
  }
  bool checkMotion(const ompl::base::State* a, const ompl::base::State* b,
                   std::pair<ompl::base::State*, double>& last) const override {
    const bool ok = checkMotion(a, b);
    if (!ok) last.second = 0.0;
    return ok;
  }
  Eigen::VectorXd ToEigen(const ompl::base::State* s) const {
    const auto* v = s->as<ompl::base::RealVectorStateSpace::StateType>();
    Eigen::VectorXd q(motion_.space().dof());
    for (int i = 0; i < q.size(); ++i) q[i] = v->values[i];
    return q;
  }

 private:
  const collision::MotionChecker& motion_;
};

}  // namespace

std::optional<std::vector<Eigen::VectorXd>> PlanFresh(const Eigen::VectorXd& q_a,
                                                      const Eigen::VectorXd& q_b,
                                                      const collision::MotionChecker& motion,
                                                      double time_limit_s, uint64_t seed,
                                                      const common::Termination& stop) {
  // OMPL seeds every planner and sampler from one process-wide generator: plans run one at
  // a time, each from its own seed, so concurrent solves give the tours they give alone.
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed % 4294967291ULL) + 1);
  const kinematics::JointSpace& space = motion.space();
  const int dof = space.dof();
  // Continuous joints are treated as one turn around their value at q_a (no wrap here).
  auto state_space = std::make_shared<ompl::base::RealVectorStateSpace>(dof);
  ompl::base::RealVectorBounds bounds(dof);
  const Eigen::VectorXd lo = space.lower();
  const Eigen::VectorXd hi = space.upper();
  for (int i = 0; i < dof; ++i) {
    bounds.setLow(i, lo[i]);
    bounds.setHigh(i, hi[i]);
  }
  state_space->setBounds(bounds);
  auto si = std::make_shared<ompl::base::SpaceInformation>(state_space);
  const collision::ConfigurationChecker& checker = motion.checker();
  si->setStateValidityChecker([&](const ompl::base::State* s) {
    const auto* v = s->as<ompl::base::RealVectorStateSpace::StateType>();
    Eigen::VectorXd q(dof);
    for (int i = 0; i < dof; ++i) q[i] = v->values[i];
    return checker.IsFree(q);
  });
  si->setMotionValidator(std::make_shared<Validator>(si, motion));
  si->setup();
  auto pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
  ompl::base::ScopedState<> start(state_space);
  ompl::base::ScopedState<> goal(state_space);
  for (int i = 0; i < dof; ++i) {
    start[i] = q_a[i];
    goal[i] = q_b[i];
  }
  pdef->setStartAndGoalStates(start, goal);
  ompl::geometric::RRTConnect planner(si);
  planner.setProblemDefinition(pdef);
  planner.setup();
  const auto ptc = ompl::base::plannerOrTerminationCondition(
      ompl::base::timedPlannerTerminationCondition(time_limit_s),
      ompl::base::PlannerTerminationCondition([&stop] { return stop.ShouldStop(); }));
  if (planner.solve(ptc) != ompl::base::PlannerStatus::EXACT_SOLUTION) return std::nullopt;
  auto* path = pdef->getSolutionPath()->as<ompl::geometric::PathGeometric>();
  ompl::geometric::PathSimplifier simplifier(si);
  simplifier.simplifyMax(*path);
  std::vector<Eigen::VectorXd> out;
  for (const ompl::base::State* s : path->getStates()) {
    const auto* v = s->as<ompl::base::RealVectorStateSpace::StateType>();
    Eigen::VectorXd q(dof);
    for (int i = 0; i < dof; ++i) q[i] = v->values[i];
    out.push_back(q);
  }
  out.front() = q_a;
  out.back() = q_b;
  if (!IsPathValid(out, motion)) return std::nullopt;
  return out;
}

}  // namespace taskseq::refine
