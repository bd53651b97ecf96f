#include "core/sequencing/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>

#include "absl/strings/str_cat.h"
#include "core/collision/motion_checker.h"
#include "core/common/memory_budget.h"
#include "core/common/random.h"
#include "core/common/status_macros.h"
#include "core/gtsp/instance.h"
#include "core/kinematics/torus_copies.h"
#include "core/refine/fresh_plan.h"
#include "core/refine/path_validation.h"
#include "core/roadmap/edge_costs.h"
#include "core/roadmap/rgg.h"

namespace taskseq::sequencing {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();

// The stop check between and inside stages: cancellation and deadline become errors.
absl::Status CheckStop(const common::Termination& stop, const char* stage) {
  switch (stop.Check()) {
    case common::StopReason::kCancelled:
      return absl::CancelledError(absl::StrCat("solve cancelled during ", stage));
    case common::StopReason::kBudget:
      return absl::DeadlineExceededError(absl::StrCat("time budget ran out during ", stage));
    case common::StopReason::kNone:
      break;
  }
  return absl::OkStatus();
}

// Wall time per stage; a stage entered again adds to its first entry.
class StageClock {
 public:
  explicit StageClock(std::vector<StageTiming>& timings) : timings_(timings) {}
  void Next(const std::string& stage) {
    const auto now = Clock::now();
    if (!current_.empty()) {
      const double seconds = std::chrono::duration<double>(now - start_).count();
      const auto it = std::find_if(timings_.begin(), timings_.end(),
                                   [&](const StageTiming& t) { return t.stage == current_; });
      if (it != timings_.end()) {
        it->seconds += seconds;
      } else {
        timings_.push_back({current_, seconds});
      }
    }
    current_ = stage;
    start_ = now;
  }

 private:
  std::vector<StageTiming>& timings_;
  std::string current_;
  Clock::time_point start_;
};

// Configurations of the problem: per task (cluster) and, optionally, home.
struct Configurations {
  std::vector<Eigen::VectorXd> qs;
  std::vector<int> task_of;               // -1 for home
  std::vector<std::vector<int>> of_task;  // per task index
  std::vector<int> reachable;             // task indices with configurations
  int home = -1;                          // index into qs
};

// Estimated bytes per element of the solve's large structures, for its MemoryBudget: a
// configuration (heap vector, its task index, its cluster entry); a configuration pair (a
// std::map node with its estimate, its key in the pair list and the GTSP's edge list, and
// for lazy costs its node in the unchecked set; eager ones also keep a path of about
// kPathWaypoints waypoints).
double ConfigurationBytes(int dof) {
  return sizeof(Eigen::VectorXd) + 16.0 + dof * sizeof(double) + 2 * sizeof(int);
}
constexpr double kPairBytes = 64.0 + sizeof(std::pair<int, int>) + sizeof(roadmap::CostEstimate) +
                              sizeof(std::pair<int, int>) + sizeof(gtsp::GtspEdge);
constexpr double kUncheckedBytes = 64.0 + sizeof(std::pair<int, int>);
constexpr double kPathWaypoints = 12.0;

// Gives a transient charge back when the structure it paid for goes out of scope.
class ReleaseOnExit {
 public:
  ReleaseOnExit(common::MemoryBudget& memory, double bytes) : memory_(memory), bytes_(bytes) {}
  ReleaseOnExit(const ReleaseOnExit&) = delete;
  ReleaseOnExit& operator=(const ReleaseOnExit&) = delete;
  ~ReleaseOnExit() { memory_.Release(bytes_); }

 private:
  common::MemoryBudget& memory_;
  double bytes_;
};

absl::StatusOr<Configurations> ComputeConfigurations(const Problem& problem,
                                                     std::vector<UnreachableTask>& unreachable,
                                                     bool torus_copies,
                                                     common::MemoryBudget& memory,
                                                     const common::Termination& stop) {
  Configurations c;
  const RobotCell& cell = *problem.cell;
  const kinematics::JointSpace& space = cell.joint_space();
  const double bytes_each = ConfigurationBytes(space.dof());
  c.of_task.resize(problem.tasks.size());
  for (size_t t = 0; t < problem.tasks.size(); ++t) {
    TASKSEQ_RETURN_IF_ERROR(CheckStop(stop, "ik"));
    const kinematics::IkSolutions ik = cell.SolveIk(problem.tasks[t]);
    if (!ik.reachable()) {
      unreachable.push_back({problem.tasks[t].id, absl::StrCat("no IK solution: ", ik.reason)});
      continue;
    }
    int inside = 0;
    int free = 0;
    for (const Eigen::VectorXd& q : ik.solutions) {
      std::vector<Eigen::VectorXd> copies = kinematics::TorusCopies(space, q);
      if (!torus_copies && copies.size() > 1) copies.resize(1);
      inside += static_cast<int>(copies.size());
      TASKSEQ_RETURN_IF_ERROR(
          memory.Charge(static_cast<double>(copies.size()) * bytes_each,
                        absl::StrCat("configurations (IK solutions and their 2pi copies; ",
                                     c.qs.size() + copies.size(), " by task ", t, ")")));
      for (Eigen::VectorXd& copy : copies) {
        if (!cell.checker().IsFree(copy)) {
          memory.Release(bytes_each);
          continue;
        }
        ++free;
        c.of_task[t].push_back(static_cast<int>(c.qs.size()));
        c.task_of.push_back(static_cast<int>(t));
        c.qs.push_back(std::move(copy));
      }
    }
    if (free == 0) {
      unreachable.push_back(
          {problem.tasks[t].id,
           inside == 0
               ? absl::StrCat("all ", ik.solutions.size(),
                              " IK solutions are outside the joint limits")
               : absl::StrCat(
                     "all ", inside,
                     " configurations (IK solutions and their 2pi copies) are in collision")});
      continue;
    }
    c.reachable.push_back(static_cast<int>(t));
  }
  if (problem.q_home) {
    c.home = static_cast<int>(c.qs.size());
    c.qs.push_back(*problem.q_home);
    c.task_of.push_back(-1);
  }
  return c;
}

// Per-leg refinement: shortcut, then STOMP; every result validated at the fine resolution.
struct Refined {
  std::vector<Eigen::VectorXd> path;
  double cost = kInf;
};

absl::StatusOr<Refined> RefineLeg(const std::vector<Eigen::VectorXd>& rough,
                                  const collision::MotionChecker& fine,
                                  const SequencingOptions& options, uint64_t seed,
                                  const common::Termination& stop) {
  if (rough.empty()) return absl::InternalError("refinement: a leg has no path to refine");
  refine::ShortcutOptions shortcut = options.shortcut;
  shortcut.seed = seed;
  std::vector<Eigen::VectorXd> path;
  // The roadmap path passed the estimation resolution; a segment that fails the fine one
  // grazes an obstacle: replace just that segment by a fresh local plan.
  path.push_back(rough.front());
  for (size_t i = 1; i < rough.size(); ++i) {
    if (fine.IsFree(rough[i - 1], rough[i])) {
      path.push_back(rough[i]);
      continue;
    }
    auto detour = refine::PlanFresh(rough[i - 1], rough[i], fine, 0.5, seed + i, stop);
    if (detour) {
      path.insert(path.end(), detour->begin() + 1, detour->end());
      continue;
    }
    auto whole = refine::PlanFresh(rough.front(), rough.back(), fine, 2.0, seed, stop);
    if (!whole) {
      return absl::InternalError(
          "refinement: a leg's roadmap path fails fine validation and no fresh plan was found");
    }
    path = *std::move(whole);
    break;
  }
  path = refine::ShortenPath(path, fine, shortcut, stop);
  if (options.smooth && path.size() > 2) {
    refine::StompOptions stomp = options.stomp;
    stomp.seed = seed;
    const refine::StompResult smoothed = refine::SmoothPath(path, fine, stomp, stop);
    if (smoothed.improved) path = smoothed.path;
  }
  // A fresh plan, shortened, replaces the leg when it is shorter (a roadmap path can sit
  // in the wrong homotopy class of a narrow passage).
  if (options.fresh_plan_time_s > 0.0 && path.size() > 2) {
    auto fresh = refine::PlanFresh(path.front(), path.back(), fine, options.fresh_plan_time_s,
                                   seed ^ 0x5bd1e995u, stop);
    if (fresh) {
      std::vector<Eigen::VectorXd> shorter = refine::ShortenPath(*fresh, fine, shortcut, stop);
      if (fine.space().PathLength(shorter) < fine.space().PathLength(path) - 1e-9) {
        path = std::move(shorter);
      }
    }
  }
  const std::string why = refine::WhyPathInvalid(path, fine);
  if (!why.empty()) {
    return absl::InternalError(absl::StrCat("refinement produced an invalid leg: ", why));
  }
  return Refined{path, fine.space().PathLength(path)};
}

// The closed tour's legs, in tour order, each as its (min, max) configuration pair.
std::vector<std::pair<int, int>> LegKeys(const std::vector<int>& tour) {
  std::vector<std::pair<int, int>> keys;
  if (tour.size() < 2) return keys;
  for (size_t i = 0; i < tour.size(); ++i) {
    const int a = tour[i];
    const int b = tour[(i + 1) % tour.size()];
    keys.emplace_back(std::min(a, b), std::max(a, b));
  }
  return keys;
}

// The tour's legs, each once, sorted: the pairs to estimate.
std::vector<std::pair<int, int>> UniqueLegKeys(const std::vector<int>& tour) {
  std::vector<std::pair<int, int>> keys = LegKeys(tour);
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  return keys;
}

// The best configuration per cluster for a fixed cyclic order (layered shortest path).
// Clusters (ids[k] names cluster k, at points[k]) in the order of an earlier tour's ids;
// clusters it does not name are inserted, one by one in index order, where they lengthen the
// closed task-space tour least.
std::vector<int> WarmClusterOrder(const std::vector<std::string>& ids,
                                  const std::vector<Eigen::Vector3d>& points,
                                  const std::vector<std::string>& warm) {
  std::map<std::string, int> cluster_of;
  for (size_t k = 0; k < ids.size(); ++k) cluster_of.emplace(ids[k], static_cast<int>(k));
  std::vector<int> order;
  std::vector<bool> placed(ids.size(), false);
  for (const std::string& id : warm) {
    const auto it = cluster_of.find(id);
    if (it == cluster_of.end() || placed[it->second]) continue;
    placed[it->second] = true;
    order.push_back(it->second);
  }
  for (size_t k = 0; k < ids.size(); ++k) {
    if (placed[k]) continue;
    size_t best_at = order.size();
    double best = kInf;
    for (size_t i = 0; i < order.size(); ++i) {
      const Eigen::Vector3d& a = points[order[i]];
      const Eigen::Vector3d& b = points[order[(i + 1) % order.size()]];
      const double added = (a - points[k]).norm() + (points[k] - b).norm() - (a - b).norm();
      if (added < best) {
        best = added;
        best_at = i + 1;
      }
    }
    order.insert(order.begin() + static_cast<long>(best_at), static_cast<int>(k));
  }
  return order;
}

std::vector<int> BestConfigurationsForOrder(const std::vector<std::vector<int>>& layers,
                                            const std::vector<Eigen::VectorXd>& qs,
                                            const kinematics::JointSpace& space) {
  const size_t m = layers.size();
  if (m == 0) return {};
  if (m == 1) return {layers[0][0]};
  size_t start = 0;
  for (size_t i = 1; i < m; ++i) {
    if (layers[i].size() < layers[start].size()) start = i;
  }
  double best = kInf;
  std::vector<int> best_choice;
  for (int s : layers[start]) {
    std::vector<std::vector<double>> cost(m);
    std::vector<std::vector<int>> parent(m);
    cost[0] = {0.0};
    std::vector<int> prev_layer = {s};
    for (size_t k = 1; k < m; ++k) {
      const auto& layer = layers[(start + k) % m];
      cost[k].assign(layer.size(), kInf);
      parent[k].assign(layer.size(), -1);
      for (size_t j = 0; j < layer.size(); ++j) {
        for (size_t i = 0; i < prev_layer.size(); ++i) {
          const double c = cost[k - 1][i] + space.Distance(qs[prev_layer[i]], qs[layer[j]]);
          if (c < cost[k][j]) {
            cost[k][j] = c;
            parent[k][j] = static_cast<int>(i);
          }
        }
      }
      prev_layer = layer;
    }
    for (size_t j = 0; j < prev_layer.size(); ++j) {
      const double c = cost[m - 1][j] + space.Distance(qs[prev_layer[j]], qs[s]);
      if (c < best) {
        best = c;
        best_choice.assign(m, -1);
        int at = static_cast<int>(j);
        for (size_t k = m - 1; k >= 1; --k) {
          best_choice[(start + k) % m] = layers[(start + k) % m][at];
          at = parent[k][at];
        }
        best_choice[start] = s;
      }
    }
  }
  return best_choice;
}

}  // namespace

absl::Status ValidateProblem(const Problem& problem) {
  if (problem.cell == nullptr) return absl::InvalidArgumentError("problem: no robot cell");
  std::set<std::string> ids;
  for (size_t i = 0; i < problem.tasks.size(); ++i) {
    const Task& t = problem.tasks[i];
    if (t.id.empty()) return absl::InvalidArgumentError(absl::StrCat("tasks[", i, "].id: empty"));
    if (t.id == "home") {
      return absl::InvalidArgumentError(absl::StrCat("tasks[", i, "].id: 'home' is reserved"));
    }
    if (!ids.insert(t.id).second) {
      return absl::InvalidArgumentError(
          absl::StrCat("tasks[", i, "].id: duplicate id '", t.id, "'"));
    }
  }
  if (problem.q_home) {
    const kinematics::JointSpace& space = problem.cell->joint_space();
    const std::string why = space.WhyOutside(*problem.q_home);
    if (!why.empty()) return absl::InvalidArgumentError(absl::StrCat("home: ", why));
    if (!problem.cell->checker().IsFree(*problem.q_home)) {
      return absl::InvalidArgumentError("home: the home configuration is in collision");
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<SequencingResult> Solve(const Problem& problem, const SequencingOptions& options,
                                       const common::Termination& stop,
                                       const common::ProgressSink& progress) {
  TASKSEQ_RETURN_IF_ERROR(ValidateProblem(problem));
  const RobotCell& cell = *problem.cell;
  const kinematics::JointSpace& space = cell.joint_space();
  const long checks_start = cell.checker().num_checks();
  SequencingResult result;
  StageClock clock(result.timings);
  const bool robotsp = options.method == Method::kRoboTsp;
  const auto report = [&](const std::string& stage, double done, double total, double best,
                          const std::string& message) {
    common::Report(progress, {stage, done, total, best, message});
  };

  // IK, torus copies, collision filter.
  clock.Next("ik");
  report("ik", 0, 1, kInf, absl::StrCat(problem.tasks.size(), " tasks"));
  common::MemoryBudget memory(options.memory_limit_bytes);
  TASKSEQ_ASSIGN_OR_RETURN(
      const Configurations c,
      ComputeConfigurations(problem, result.unreachable, /*torus_copies=*/!robotsp, memory, stop));
  result.stats.tasks = static_cast<int>(problem.tasks.size());
  result.stats.reachable_tasks = static_cast<int>(c.reachable.size());
  result.stats.configurations = static_cast<int>(c.qs.size()) - (c.home >= 0);
  report("ik", 1, 1, kInf,
         absl::StrCat(c.reachable.size(), " reachable, ", result.unreachable.size(),
                      " unreachable, ", result.stats.configurations, " configurations"));
  TASKSEQ_RETURN_IF_ERROR(CheckStop(stop, "ik"));
  const int clusters = static_cast<int>(c.reachable.size()) + (c.home >= 0);
  if (c.reachable.empty()) {
    clock.Next("");
    result.stats.collision_checks = cell.checker().num_checks() - checks_start;
    result.stats.estimated_peak_memory_bytes = memory.peak_bytes();
    return result;
  }

  const collision::MotionChecker motion(space, cell.checker(), options.resolution);
  const collision::MotionChecker fine(space, cell.checker(), options.validation_resolution);

  // One cluster per reachable task; home is the last cluster.
  std::vector<std::vector<int>> cluster_vertices(clusters);
  for (size_t k = 0; k < c.reachable.size(); ++k) cluster_vertices[k] = c.of_task[c.reachable[k]];
  if (c.home >= 0) cluster_vertices.back() = {c.home};
  const int home_cluster = c.home >= 0 ? clusters - 1 : -1;

  // Steps 1-3 choose the tour: a sequence of configuration indices.
  std::vector<int> tour;
  std::map<std::pair<int, int>, roadmap::CostEstimate> estimates;  // keyed (min, max)
  std::map<std::pair<int, int>, Refined> refined;  // keyed (min, max), path from min to max
  std::unique_ptr<roadmap::Roadmap> own_map;
  const roadmap::Roadmap* map = problem.roadmap;
  // Lazy edge costs: pairs whose estimate is still the joint distance, unchecked.
  const bool lazy =
      !robotsp && (options.edge_cost_mode == EdgeCostMode::kLazy ||
                   (options.edge_cost_mode == EdgeCostMode::kAuto && space.dof() > 3));
  std::set<std::pair<int, int>> unchecked;

  const auto build_roadmap = [&]() -> absl::Status {
    clock.Next("roadmap");
    if (map != nullptr) {
      result.stats.roadmap_nodes = map->num_nodes();
      return absl::OkStatus();
    }
    roadmap::RoadmapOptions rm = options.roadmap;
    rm.sampling.seed = common::DeriveSeed(options.seed, 1);
    auto built = roadmap::Roadmap::Build(space, cell.checker(), rm, stop, progress, &memory);
    if (!built.ok()) return built.status();
    own_map = std::make_unique<roadmap::Roadmap>(*std::move(built));
    map = own_map.get();
    result.stats.roadmap_nodes = map->num_nodes();
    return CheckStop(stop, "roadmap");
  };
  // Everything but the two configurations that an estimate or a refined leg depends on.
  const std::string estimate_tag =
      absl::StrCat("e", options.resolution, "/", options.edge_costs.attach_neighbours, "/",
                   options.edge_costs.attach_radius_factor, "/", options.edge_costs.try_straight,
                   "/", options.edge_costs.shortcut);
  const std::string refine_tag =
      absl::StrCat("r", options.validation_resolution, "/", options.smooth, "/",
                   options.fresh_plan_time_s, "/", options.stomp.iterations, "/",
                   options.stomp.smoothness_weight, "/", options.shortcut.seed, "/", estimate_tag);
  const auto estimate = [&](const std::vector<std::pair<int, int>>& pairs) -> absl::Status {
    clock.Next("edge costs");
    roadmap::EdgeCostOptions ec = options.edge_costs;
    ec.num_threads = options.num_threads;
    std::vector<std::pair<int, int>> todo;
    for (const auto& pair : pairs) {
      auto known =
          problem.leg_cache == nullptr
              ? std::nullopt
              : problem.leg_cache->FindEstimate(c.qs[pair.first], c.qs[pair.second], estimate_tag);
      if (!known) {
        todo.push_back(pair);
        continue;
      }
      estimates[pair] = *std::move(known);
      unchecked.erase(pair);
    }
    auto costs = roadmap::EstimateEdgeCosts(*map, motion, c.qs, todo, ec, stop, progress);
    if (!costs.ok()) return costs.status();
    const bool complete = !stop.ShouldStop();
    for (size_t p = 0; p < todo.size(); ++p) {
      if (problem.leg_cache != nullptr && complete) {
        problem.leg_cache->PutEstimate(c.qs[todo[p].first], c.qs[todo[p].second], estimate_tag,
                                       costs->estimates[p]);
      }
      estimates[todo[p]] = std::move(costs->estimates[p]);
      unchecked.erase(todo[p]);
    }
    result.stats.configuration_pairs += static_cast<long>(pairs.size());
    return CheckStop(stop, "edge costs");
  };

  gtsp::GtspOptions gtsp_options;
  gtsp_options.mode =
      options.gtsp_mode.value_or(lazy ? gtsp::GtspMode::kFast : gtsp::GtspMode::kDefault);
  gtsp_options.seed = options.seed;
  gtsp_options.time_limit_s = options.gtsp_time_limit_s;
  gtsp_options.num_threads = options.num_threads;
  gtsp_options.start_cluster = home_cluster;
  const auto gtsp_progress = [&](const common::ProgressEvent& e) {
    report("gtsp", e.done, e.total, e.best_cost, "");
  };
  // A re-solve (warm from the current tour, after a few costs changed) is brief; the first
  // solve searches fully, from `warm` when given.
  const auto solve_gtsp = [&](const std::vector<gtsp::GtspEdge>& edge_list,
                              const std::vector<int>& warm,
                              bool resolve = true) -> absl::StatusOr<gtsp::GtspTour> {
    // Up to 4096 configurations a dense matrix (at most 128 MiB) is faster to search.
    const size_t n = c.qs.size();
    // The instance (a matrix, or adjacency lists both ways) and the solver's copies of it.
    const double instance_bytes =
        2.0 * (n > 4096 ? 2.0 * static_cast<double>(edge_list.size()) * sizeof(gtsp::GtspEdge)
                        : static_cast<double>(n) * static_cast<double>(n) * sizeof(double));
    TASKSEQ_RETURN_IF_ERROR(memory.Charge(
        instance_bytes,
        absl::StrCat("the GTSP instance (", n, " configurations, ", edge_list.size(), " edges)")));
    const ReleaseOnExit release(memory, instance_bytes);
    auto instance = [&]() {
      if (n > 4096) return gtsp::GtspInstance::FromEdges(cluster_vertices, edge_list, true);
      std::vector<double> dense(n * n, gtsp::kNoEdge);
      for (size_t v = 0; v < n; ++v) dense[v * n + v] = 0.0;
      for (const gtsp::GtspEdge& e : edge_list) {
        dense[static_cast<size_t>(e.from) * n + e.to] = e.cost;
        dense[static_cast<size_t>(e.to) * n + e.from] = e.cost;
      }
      return gtsp::GtspInstance::FromMatrix(cluster_vertices, std::move(dense));
    }();
    if (!instance.ok()) return instance.status();
    gtsp::GtspOptions o = gtsp_options;
    o.warm_start = warm;
    if (resolve && !warm.empty()) {
      o.mode = gtsp::GtspMode::kFast;
      // Lazy re-solves repeat and change little: one trial from the warm tour, briefly.
      if (lazy) {
        o.max_iterations = 40L * clusters;
        o.cold_trials = 1;
      }
    }
    return gtsp::SolveGtsp(*instance, o, stop, gtsp_progress);
  };
  // The GTSP's edges: refined costs where a leg has been refined (lazy confirmation),
  // estimates elsewhere.
  const auto edge_list = [&]() {
    std::vector<gtsp::GtspEdge> list;
    for (const auto& [key, est] : estimates) {
      if (!std::isfinite(est.cost)) continue;
      const auto it = refined.find(key);
      list.push_back({key.first, key.second, it != refined.end() ? it->second.cost : est.cost});
    }
    return list;
  };

  // A tour's cost by the current estimates.
  const auto estimated_cost = [&](const std::vector<int>& t) {
    double total = 0.0;
    for (const auto& key : LegKeys(t)) total += estimates.at(key).cost;
    return total;
  };

  // RoboTSP's tour: a TSP over task positions (home by its tool position), then the best
  // configuration per task in that order, by joint-space distance.
  const auto task_space_tour = [&]() -> absl::StatusOr<std::vector<int>> {
    std::vector<Eigen::Vector3d> points;
    for (int t : c.reachable) points.push_back(problem.tasks[t].X_WK.translation());
    if (c.home >= 0) points.push_back(cell.CalcToolPose(*problem.q_home).translation());
    const int m = static_cast<int>(points.size());
    const bool warm = !robotsp && !problem.warm_start_order.empty();
    // The TSP's dense distance matrix and the solver's view of it: m^2 doubles, twice.
    const double matrix_bytes =
        warm ? 0.0 : 2.0 * static_cast<double>(m) * static_cast<double>(m) * sizeof(double);
    TASKSEQ_RETURN_IF_ERROR(memory.Charge(
        matrix_bytes, absl::StrCat("the task-space tour's distance matrix (", m, " tasks)")));
    const ReleaseOnExit release(memory, matrix_bytes);
    std::vector<std::vector<int>> singletons(m);
    std::vector<double> d(warm ? 0 : static_cast<size_t>(m) * m);
    for (int i = 0; i < m; ++i) {
      singletons[i] = {i};
      if (warm) continue;
      for (int j = 0; j < m; ++j)
        d[static_cast<size_t>(i) * m + j] = (points[i] - points[j]).norm();
    }
    std::vector<int> order;
    if (warm) {
      std::vector<std::string> ids;
      for (int t : c.reachable) ids.push_back(problem.tasks[t].id);
      if (c.home >= 0) ids.emplace_back("home");
      order = WarmClusterOrder(ids, points, problem.warm_start_order);
    } else {
      TASKSEQ_ASSIGN_OR_RETURN(auto tsp_instance,
                               gtsp::GtspInstance::FromMatrix(singletons, std::move(d)));
      gtsp::GtspOptions o = gtsp_options;
      o.start_cluster = c.home >= 0 ? m - 1 : -1;
      TASKSEQ_ASSIGN_OR_RETURN(const gtsp::GtspTour tsp,
                               gtsp::SolveGtsp(tsp_instance, o, stop, gtsp_progress));
      order = tsp.vertices;
    }
    std::vector<std::vector<int>> layers;
    for (int cluster : order) layers.push_back(cluster_vertices[cluster]);
    return BestConfigurationsForOrder(layers, c.qs, space);
  };

  if (!robotsp) {
    // Step 1: task correlation (home is correlated with every task).
    std::vector<CorrelationTask> ctasks;
    for (int t : c.reachable)
      ctasks.push_back({problem.tasks[t].X_WK, problem.tasks[t].position_only});
    CorrelationOptions correlation = options.correlation;
    TASKSEQ_RETURN_IF_ERROR(build_roadmap());
    absl::StatusOr<gtsp::GtspTour> gtsp_tour = absl::NotFoundError("not solved");
    double charged_pairs = 0.0;  // Widening re-lists the pairs so far: charge only new ones.
    // RoboTSP's tour seeds the search, so ours starts where the classical method ends.
    TASKSEQ_ASSIGN_OR_RETURN(const std::vector<int> task_tour, task_space_tour());
    // If the correlated graph admits no tour, widen the neighbourhood and try again.
    while (true) {
      clock.Next("correlation");
      TASKSEQ_ASSIGN_OR_RETURN(const TaskCorrelation correlated,
                               CorrelateTasks(ctasks, correlation));
      result.stats.correlated_task_pairs = static_cast<long>(correlated.num_pairs());
      report("correlation", 1, 1, kInf,
             absl::StrCat(correlated.num_pairs(), " correlated task pairs"));
      // Charged before the pairs are listed: a wide neighbourhood of big clusters can
      // correlate more configuration pairs than memory holds.
      double pair_count = 0.0;
      for (const auto& [i, j] : correlated.Pairs()) {
        pair_count += static_cast<double>(cluster_vertices[i].size()) *
                      static_cast<double>(cluster_vertices[j].size());
      }
      if (c.home >= 0) pair_count += static_cast<double>(c.qs.size());
      const double pair_bytes = lazy
                                    ? kPairBytes + kUncheckedBytes
                                    : kPairBytes + kPathWaypoints * ConfigurationBytes(space.dof());
      TASKSEQ_RETURN_IF_ERROR(memory.Charge(
          (pair_count - charged_pairs) * pair_bytes,
          absl::StrCat("configuration pairs (", static_cast<long>(pair_count), " of them, from ",
                       correlated.num_pairs(), " correlated task pairs)")));
      charged_pairs = pair_count;
      std::vector<std::pair<int, int>> new_pairs;
      const auto add = [&](int a, int b) {
        const std::pair<int, int> key(std::min(a, b), std::max(a, b));
        if (!estimates.count(key)) new_pairs.push_back(key);
      };
      for (const auto& [i, j] : correlated.Pairs()) {
        for (int a : cluster_vertices[i]) {
          for (int b : cluster_vertices[j]) add(a, b);
        }
      }
      if (c.home >= 0) {
        for (size_t a = 0; a < c.qs.size(); ++a) {
          if (static_cast<int>(a) != c.home) add(static_cast<int>(a), c.home);
        }
      }
      std::sort(new_pairs.begin(), new_pairs.end());
      new_pairs.erase(std::unique(new_pairs.begin(), new_pairs.end()), new_pairs.end());
      if (lazy) {
        for (const auto& key : new_pairs) {
          roadmap::CostEstimate bound;
          bound.cost = space.Distance(c.qs[key.first], c.qs[key.second]);
          estimates[key] = std::move(bound);
          unchecked.insert(key);
        }
        result.stats.configuration_pairs += static_cast<long>(new_pairs.size());
      } else {
        TASKSEQ_RETURN_IF_ERROR(estimate(new_pairs));
      }
      clock.Next("gtsp");
      gtsp_tour = solve_gtsp(edge_list(), task_tour, /*resolve=*/false);
      if (gtsp_tour.ok() || gtsp_tour.status().code() != absl::StatusCode::kNotFound ||
          correlation.k >= static_cast<int>(ctasks.size()) - 1) {
        break;
      }
      correlation.k = std::max(1, correlation.k * 2);
    }
    if (!gtsp_tour.ok()) return gtsp_tour.status();
    TASKSEQ_RETURN_IF_ERROR(CheckStop(stop, "gtsp"));
    tour = gtsp_tour->vertices;
    result.stats.estimated_tour_cost = gtsp_tour->cost;
  } else {
    // RoboTSP: a TSP over task positions (home by its tool position), then the best
    // configuration per task in that order, by joint-space distance.
    clock.Next("gtsp");
    TASKSEQ_ASSIGN_OR_RETURN(tour, task_space_tour());
    TASKSEQ_RETURN_IF_ERROR(build_roadmap());
    TASKSEQ_RETURN_IF_ERROR(estimate(UniqueLegKeys(tour)));
    for (const auto& key : LegKeys(tour)) {
      const roadmap::CostEstimate& est = estimates.at(key);
      if (!std::isfinite(est.cost)) {
        return absl::FailedPreconditionError(absl::StrCat(
            "robotsp: no collision-free path between the configurations chosen for consecutive "
            "tasks (",
            est.reason, ")"));
      }
    }
    result.stats.estimated_tour_cost = estimated_cost(tour);
  }

  // Lazy costs: checks the unchecked legs of `t`; true when all of its legs are passable.
  const auto check_legs = [&](const std::vector<int>& t) -> absl::StatusOr<bool> {
    std::vector<std::pair<int, int>> legs;
    for (const auto& key : UniqueLegKeys(t)) {
      if (unchecked.count(key)) legs.push_back(key);
    }
    if (!legs.empty()) TASKSEQ_RETURN_IF_ERROR(estimate(legs));
    const std::vector<std::pair<int, int>> keys = LegKeys(t);
    return std::all_of(keys.begin(), keys.end(),
                       [&](const auto& key) { return std::isfinite(estimates.at(key).cost); });
  };

  // Step 4: refinement, and (ours) lazy confirmation.
  const auto refine_tour = [&](const std::vector<int>& t) -> absl::Status {
    clock.Next("refine");
    const std::vector<std::pair<int, int>> keys = LegKeys(t);
    for (size_t i = 0; i < keys.size(); ++i) {
      const auto& key = keys[i];
      if (refined.count(key)) continue;
      TASKSEQ_RETURN_IF_ERROR(CheckStop(stop, "refine"));
      const roadmap::CostEstimate& est = estimates.at(key);
      const uint64_t seed = common::DeriveSeed(
          options.seed, static_cast<uint64_t>(key.first) * 1000003u + key.second);
      const std::string tag = absl::StrCat(refine_tag, "/", seed, "/", est.cost);
      if (problem.leg_cache != nullptr) {
        if (auto known = problem.leg_cache->FindRefined(c.qs[key.first], c.qs[key.second], tag)) {
          refined[key] = Refined{std::move(known->path), known->cost};
          continue;
        }
      }
      TASKSEQ_ASSIGN_OR_RETURN(Refined r, RefineLeg(est.path, fine, options, seed, stop));
      if (problem.leg_cache != nullptr && !stop.ShouldStop()) {
        problem.leg_cache->PutRefined(c.qs[key.first], c.qs[key.second], tag, {r.path, r.cost});
      }
      refined[key] = std::move(r);
      report("refine", static_cast<double>(i + 1), static_cast<double>(keys.size()), kInf, "");
    }
    return absl::OkStatus();
  };
  const auto tour_cost = [&](const std::vector<int>& t) {
    double total = 0.0;
    for (const auto& key : LegKeys(t)) total += refined.at(key).cost;
    return total;
  };
  if (lazy) {
    // Check the tour's unchecked legs and re-solve with what was learned, until the GTSP's
    // tour uses checked legs only: every other pair's cost is a lower bound, so no unchecked
    // leg can make that tour cheaper. Refinement and confirmation follow as for eager costs.
    for (int round = 0;; ++round) {
      const long before = static_cast<long>(unchecked.size());
      const double bound = estimated_cost(tour);
      TASKSEQ_ASSIGN_OR_RETURN(const bool passable, check_legs(tour));
      // Checking did not raise the tour's cost: it is the GTSP's answer on exact costs.
      if (passable && estimated_cost(tour) <= bound + 1e-9 * std::max(1.0, bound)) break;
      if (round == options.lazy_rounds) {
        if (passable) break;  // Checked and free, if perhaps not the best: refine it.
        return absl::NotFoundError(
            absl::StrCat("lazy edge costs: every tour had a blocked leg after ", round,
                         " re-solves (lazy_rounds)"));
      }
      clock.Next("gtsp");
      auto next = solve_gtsp(edge_list(), tour);
      if (!next.ok()) return next.status();
      report("gtsp", round + 1, options.lazy_rounds, next->cost,
             absl::StrCat(before - static_cast<long>(unchecked.size()), " legs checked"));
      tour = next->vertices;
      result.stats.estimated_tour_cost = next->cost;
    }
  }
  TASKSEQ_RETURN_IF_ERROR(refine_tour(tour));
  if (!robotsp) {
    for (int round = 0; round < options.confirmation_rounds; ++round) {
      clock.Next("confirm");
      // Re-solve warm, with the refined costs in place of their estimates.
      auto next = solve_gtsp(edge_list(), tour);
      if (!next.ok()) return next.status();
      ++result.stats.confirmation_rounds;
      report("confirm", round + 1, options.confirmation_rounds, tour_cost(tour), "");
      if (next->vertices == tour) break;
      // Lazy costs: a leg new to the tour is checked first; a blocked one sends the GTSP
      // round again with that knowledge.
      TASKSEQ_ASSIGN_OR_RETURN(const bool passable, check_legs(next->vertices));
      if (!passable) continue;
      TASKSEQ_RETURN_IF_ERROR(refine_tour(next->vertices));
      if (tour_cost(next->vertices) < tour_cost(tour) - 1e-12) {
        tour = next->vertices;
      } else {
        break;
      }
    }
  }

  // The result: stops from home (if any), dense legs.
  clock.Next("output");
  if (c.home >= 0) {
    const auto it = std::find(tour.begin(), tour.end(), c.home);
    std::rotate(tour.begin(), it, tour.end());
  }
  for (int v : tour) {
    const int t = c.task_of[v];
    result.stops.push_back({t < 0 ? "home" : problem.tasks[t].id, t, c.qs[v]});
  }
  const std::vector<std::pair<int, int>> keys = LegKeys(tour);
  for (size_t i = 0; i < keys.size(); ++i) {
    const auto& key = keys[i];
    const Refined& r = refined.at(key);
    Leg leg;
    leg.from = static_cast<int>(i);
    leg.to = static_cast<int>((i + 1) % tour.size());
    leg.path = refine::Densify(r.path, space, options.output_step);
    if (tour[i] != key.first) std::reverse(leg.path.begin(), leg.path.end());
    leg.cost = space.PathLength(leg.path);
    leg.estimated_cost = estimates.at(key).cost;
    result.cost += leg.cost;
    result.legs.push_back(std::move(leg));
  }
  clock.Next("");
  result.stats.collision_checks = cell.checker().num_checks() - checks_start;
  result.stats.estimated_peak_memory_bytes = memory.peak_bytes();
  report("done", 1, 1, result.cost, absl::StrCat(result.stops.size(), " stops"));
  return result;
}

}  // namespace taskseq::sequencing
