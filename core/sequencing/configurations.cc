// Stage: IK of every task, torus copies, collision filter.
#include "absl/strings/str_cat.h"
#include "core/common/status_macros.h"
#include "core/common/stop_status.h"
#include "core/kinematics/torus_copies.h"
#include "core/sequencing/stages.h"

namespace taskseq::sequencing {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Estimated bytes of a configuration: its heap vector, task index and cluster entry.
double ConfigurationBytes(int dof) {
  return sizeof(Eigen::VectorXd) + 16.0 + dof * sizeof(double) + 2 * sizeof(int);
}

// Why a task with IK solutions has no configuration: limits, or collisions.
std::string WhyNoConfiguration(size_t solutions, int inside) {
  return inside == 0
             ? absl::StrCat("all ", solutions, " IK solutions are outside the joint limits")
             : absl::StrCat("all ", inside,
                            " configurations (IK solutions and their 2pi copies) are in collision");
}

// Adds task t's collision-free configurations (its IK solutions' copies) to `c`; false and
// the reason in `why` when it has none.
absl::StatusOr<bool> AddTask(SolveState& state, size_t t, bool torus_copies, std::string& why) {
  const RobotCell& cell = *state.problem.cell;
  Configurations& c = state.configs;
  const double bytes_each = ConfigurationBytes(state.space.dof());
  const kinematics::IkSolutions ik = cell.SolveIk(state.problem.tasks[t]);
  if (!ik.reachable()) {
    why = absl::StrCat("no IK solution: ", ik.reason);
    return false;
  }
  int inside = 0;
  int free = 0;
  for (const Eigen::VectorXd& q : ik.solutions) {
    TASKSEQ_RETURN_IF_ERROR(common::StopStatus(state.stop, "ik"));
    // Charged before they are made: wide limits give many copies.
    const double count = torus_copies ? kinematics::TorusCopyCount(state.space, q)
                                      : std::min(1.0, kinematics::TorusCopyCount(state.space, q));
    TASKSEQ_RETURN_IF_ERROR(state.memory.Charge(
        count * bytes_each,
        absl::StrCat("configurations (IK solutions and their 2pi copies; ",
                     static_cast<double>(c.qs.size()) + count, " by task ", t, ")")));
    std::vector<Eigen::VectorXd> copies = kinematics::TorusCopies(state.space, q);
    if (!torus_copies && copies.size() > 1) copies.resize(1);
    inside += static_cast<int>(copies.size());
    for (Eigen::VectorXd& copy : copies) {
      if (!cell.checker().IsFree(copy)) {
        state.memory.Release(bytes_each);
        continue;
      }
      ++free;
      c.of_task[t].push_back(static_cast<int>(c.qs.size()));
      c.task_of.push_back(static_cast<int>(t));
      c.qs.push_back(std::move(copy));
    }
  }
  if (free == 0) why = WhyNoConfiguration(ik.solutions.size(), inside);
  return free > 0;
}

}  // namespace

absl::Status ComputeConfigurations(SolveState& state, bool torus_copies) {
  const std::vector<Task>& tasks = state.problem.tasks;
  Configurations& c = state.configs;
  SequencingResult& result = state.result;
  state.clock.Next("ik");
  state.Report("ik", 0, 1, kInf, absl::StrCat(tasks.size(), " tasks"));
  c.of_task.resize(tasks.size());
  for (size_t t = 0; t < tasks.size(); ++t) {
    TASKSEQ_RETURN_IF_ERROR(common::StopStatus(state.stop, "ik"));
    std::string why;
    TASKSEQ_ASSIGN_OR_RETURN(const bool reachable, AddTask(state, t, torus_copies, why));
    if (reachable) {
      c.reachable.push_back(static_cast<int>(t));
    } else {
      result.unreachable.push_back({tasks[t].id, std::move(why)});
    }
  }
  if (state.problem.q_home) {
    c.home = static_cast<int>(c.qs.size());
    c.qs.push_back(*state.problem.q_home);
    c.task_of.push_back(-1);
  }
  result.stats.tasks = static_cast<int>(tasks.size());
  result.stats.reachable_tasks = static_cast<int>(c.reachable.size());
  result.stats.configurations = static_cast<int>(c.qs.size()) - (c.home >= 0);
  state.Report("ik", 1, 1, kInf,
               absl::StrCat(c.reachable.size(), " reachable, ", result.unreachable.size(),
                            " unreachable, ", result.stats.configurations, " configurations"));
  // One cluster per reachable task; home is the last cluster.
  for (int t : c.reachable) state.clusters.push_back(c.of_task[t]);
  if (c.home >= 0) {
    state.home_cluster = static_cast<int>(state.clusters.size());
    state.clusters.push_back({c.home});
  }
  return common::StopStatus(state.stop, "ik");
}

}  // namespace taskseq::sequencing
