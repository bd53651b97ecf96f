// Real robots: collision checks per second (UR5 meshes against its sphere approximation),
// IK solves per second per family (closed forms against the numeric solver on the same
// arm), the UR5 table job at 25-200 tasks and the UR5 in cluttered cells at +-pi and +-2pi,
// ours against RoboTSP in the same run (--reps N: N runs a figure; for the jobs, seeds 1..N).
//   build/bench/robot_bench [--reps 3] [--sizes 25,50,100,200] [--skip-jobs]
//   build/bench/robot_bench --scale DIR [--reps 1]   (DIR from generate_robot_jobs.py --scale)

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "api/job_files.h"
#include "core/collision/fcl_world.h"
#include "core/collision/motion_checker.h"
#include "core/common/random.h"
#include "core/kinematics/ik_solver.h"
#include "core/model/urdf_model.h"
#include "core/sequencing/chain_cell.h"
#include "server/job.h"

namespace {

using namespace taskseq;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const fs::path kSource = TASKSEQ_SOURCE_DIR;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Seconds(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

template <typename T>
T OrDie(absl::StatusOr<T> v, const char* what) {
  if (!v.ok()) {
    std::fprintf(stderr, "%s: %s\n", what, std::string(v.status().message()).c_str());
    std::exit(1);
  }
  return *std::move(v);
}

std::vector<Eigen::VectorXd> RandomConfigs(const kinematics::JointSpace& space, int n,
                                           uint64_t seed) {
  common::Rng rng(seed);
  std::vector<Eigen::VectorXd> qs;
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd q(space.dof());
    for (int j = 0; j < q.size(); ++j) {
      q[j] = rng.Uniform(std::max(space.lower()[j], -std::numbers::pi),
                         std::min(space.upper()[j], std::numbers::pi));
    }
    qs.push_back(q);
  }
  return qs;
}

// The UR5 table cell's obstacles, with the robot from `urdf`.
std::unique_ptr<collision::FclWorld> Ur5World(const std::string& urdf,
                                              model::RobotModel& model_out) {
  auto job = OrDie(api::ReadJobFile((kSource / "examples/ur5_table.json").string()), "job");
  auto loaded = OrDie(server::LoadJob(job, kSource / "examples"), "job");
  std::ifstream srdf(kSource / "examples/robots/ur5/ur5.srdf");
  std::stringstream srdf_text;
  srdf_text << srdf.rdbuf();
  model::UrdfOptions options{"base_link", "tool0", srdf_text.str()};
  model_out = OrDie(model::LoadUrdfFile(kSource / "examples/robots/ur5" / urdf, options), "urdf");
  std::vector<collision::Obstacle> obstacles;
  for (const auto& o : job.obstacles()) {
    // The spheres of the approximation's base reach into the pedestal: leave it out of both.
    if (o.name() == "pedestal") continue;
    const auto& s = o.box().size();
    collision::Obstacle ob{o.name(), collision::Shape::Box({s.x(), s.y(), s.z()}),
                           Eigen::Isometry3d::Identity()};
    ob.X_WG.translation() =
        Eigen::Vector3d(o.pose().position().x(), o.pose().position().y(), o.pose().position().z());
    obstacles.push_back(ob);
  }
  collision::FclWorldOptions options_world;
  options_world.disabled_pairs = model_out.disabled_pairs;
  return OrDie(collision::FclWorld::Create(model_out.chain, model_out.X_WB, model_out.geometry,
                                           obstacles, options_world),
               "world");
}

void CollisionTable(int reps) {
  std::printf(
      "\n== Collision checks per second, UR5 in the table cell without its pedestal "
      "(1 thread) ==\n");
  std::printf("%-34s %10s %12s %8s\n", "model", "free", "checks/s", "ratio");
  double mesh_rate = 0.0;
  for (const char* urdf : {"ur5.urdf", "ur5_spherized.urdf"}) {
    model::RobotModel model{"", kinematics::SerialChain::Planar({1}, -1, 1), {}, {}, {}, {}, {}, 0,
                            0};
    auto world = Ur5World(urdf, model);
    const auto qs = RandomConfigs(model.chain.joint_space(), 20000, 5);
    std::vector<double> rates;
    int free = 0;
    for (int r = 0; r < reps; ++r) {
      free = 0;
      const auto t0 = Clock::now();
      for (const auto& q : qs) free += world->IsFree(q);
      rates.push_back(static_cast<double>(qs.size()) / Seconds(t0));
    }
    const double rate = Median(rates);
    if (mesh_rate == 0.0) mesh_rate = rate;
    std::printf(
        "%-34s %9.1f%% %12.0f %7.2fx\n",
        (std::string(urdf) + " (" + std::to_string(model.num_triangles) + " triangles)").c_str(),
        100.0 * free / qs.size(), rate, rate / mesh_rate);
  }
}

struct IkCase {
  const char* label;
  const char* robot;
  const char* urdf;
  model::UrdfOptions options;
  kinematics::IkChoice choice;
};

void IkTable(int reps) {
  std::printf("\n== IK solves per second (1 thread; poses from FK of random configurations) ==\n");
  std::printf("%-40s %12s %10s %10s\n", "solver", "solves/s", "solutions", "vs numeric");
  kinematics::IkChoice numeric;
  numeric.family = kinematics::IkFamily::kNumeric;
  kinematics::IkChoice panda;
  panda.free_joint = "panda_joint7";
  panda.free_joint_step = 0.5;
  panda.numeric.starts = 8;
  const std::vector<IkCase> cases = {
      {"KR5, OPW closed form", "kr5", "kr5.urdf", {"base_link", "palm", ""}, {}},
      {"KR5, numeric (24 starts)", "kr5", "kr5.urdf", {"base_link", "palm", ""}, numeric},
      {"UR5, UR closed form", "ur5", "ur5.urdf", {"base_link", "tool0", ""}, {}},
      {"UR5, numeric (24 starts)", "ur5", "ur5.urdf", {"base_link", "tool0", ""}, numeric},
      {"Panda, joint 7 every 0.5 rad + numeric",
       "panda",
       "panda.urdf",
       {"", "panda_grasptarget", ""},
       panda},
  };
  double closed_rate = 0.0;
  for (const IkCase& c : cases) {
    auto model = OrDie(
        model::LoadUrdfFile(kSource / "examples/robots" / c.robot / c.urdf, c.options), c.label);
    auto ik = OrDie(kinematics::MakeIkSolver(model.chain, c.choice), c.label);
    const bool is_numeric = std::strstr(c.label, "numeric") != nullptr;
    const int n = is_numeric ? (std::strstr(c.label, "Panda") ? 50 : 500) : 200000;
    std::vector<Eigen::Isometry3d> targets;
    for (const auto& q : RandomConfigs(model.chain.joint_space(), std::min(n, 5000), 9)) {
      targets.push_back(model.chain.CalcToolPose(q));
    }
    std::vector<double> rates;
    double mean_solutions = 0.0;
    std::vector<Eigen::VectorXd> out;
    for (int r = 0; r < reps; ++r) {
      long solutions = 0;
      const auto t0 = Clock::now();
      for (int i = 0; i < n; ++i) {
        out.clear();
        ik->Solve(targets[i % targets.size()], false, out);
        solutions += static_cast<long>(out.size());
      }
      rates.push_back(n / Seconds(t0));
      mean_solutions = static_cast<double>(solutions) / n;
    }
    const double rate = Median(rates);
    if (!is_numeric) closed_rate = rate;
    char ratio[32] = "";
    if (is_numeric && closed_rate > 0 && std::strstr(c.label, "Panda") == nullptr) {
      std::snprintf(ratio, sizeof(ratio), "%.0fx", closed_rate / rate);
    }
    std::printf("%-40s %12.0f %10.2f %10s\n", c.label, rate, mean_solutions, ratio);
  }
  std::printf("(vs numeric: closed-form solves/s over the numeric solver's on the same arm)\n");
}

struct JobRun {
  double cost = 0.0;
  double time_s = 0.0;
  double peak_mib = 0.0;  // the solve's memory budget at its peak
  int reached = 0;
  int tasks = 0;
  int invalid_legs = 0;
};

// `limit` > 0 replaces every joint's limits by [-limit, limit]; `memory_mib` > 0 bounds the
// solve's memory; `seed` > 0 replaces the job's.
JobRun SolveJob(const fs::path& file, v1::Method method, bool validate, double limit,
                double memory_mib = 0.0, uint64_t seed = 0) {
  auto proto = OrDie(api::ReadJobFile(file.string()), "job");
  proto.mutable_options()->set_method(method);
  if (seed > 0) proto.mutable_options()->set_seed(seed);
  if (limit > 0.0) {
    proto.clear_joint_limits();
    for (int i = 0; i < 6; ++i) {
      v1::JointLimit* l = proto.add_joint_limits();
      l->set_lower(-limit);
      l->set_upper(limit);
    }
  }
  auto job = OrDie(server::LoadJob(proto, file.parent_path()), "job");
  job.options.memory_limit_bytes = memory_mib * 1048576.0;
  const auto t0 = Clock::now();
  auto result = OrDie(sequencing::Solve(job.problem, job.options), file.string().c_str());
  JobRun run;
  run.time_s = Seconds(t0);
  run.cost = result.cost;
  run.peak_mib = result.stats.estimated_peak_memory_bytes / 1048576.0;
  run.tasks = static_cast<int>(job.problem.tasks.size());
  run.reached = static_cast<int>(result.stops.size()) - (job.problem.q_home ? 1 : 0);
  if (validate) {
    const collision::MotionChecker fine(job.cell->joint_space(), job.cell->checker(), 0.001);
    for (const auto& leg : result.legs) {
      for (size_t i = 0; i + 1 < leg.path.size(); ++i) {
        if (!fine.IsFree(leg.path[i], leg.path[i + 1])) {
          ++run.invalid_legs;
          break;
        }
      }
    }
  }
  return run;
}

// The lowest and highest of `values`, as "low-high".
std::string Range(std::vector<double> values) {
  const auto [low, high] = std::minmax_element(values.begin(), values.end());
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f-%.2f", *low, *high);
  return text;
}

// One row: ours and RoboTSP on `file` with seeds 1..`seeds`, every leg validated. Costs
// depend on the seed, times on it and on the machine: medians of both, and the times' range.
void JobRow(const std::string& label, const fs::path& file, double limit, int seeds) {
  std::vector<double> ours_t, base_t, ours_c, base_c;
  JobRun ours, base;
  int invalid[2] = {0, 0};
  for (int r = 0; r < seeds; ++r) {
    const uint64_t seed = static_cast<uint64_t>(r) + 1;
    ours = SolveJob(file, v1::METHOD_TASKSEQ, true, limit, 0.0, seed);
    base = SolveJob(file, v1::METHOD_ROBOTSP, true, limit, 0.0, seed);
    ours_t.push_back(ours.time_s);
    base_t.push_back(base.time_s);
    ours_c.push_back(ours.cost);
    base_c.push_back(base.cost);
    invalid[0] += ours.invalid_legs;
    invalid[1] += base.invalid_legs;
  }
  std::printf("%-14s | %9.3f %8.2f %11s %3d/%-3d | %9.3f %8.2f %3d/%-3d | %10.3f %10.2f | %d, %d\n",
              label.c_str(), Median(ours_c), Median(ours_t), Range(ours_t).c_str(), ours.reached,
              ours.tasks, Median(base_c), Median(base_t), base.reached, base.tasks,
              Median(ours_c) / Median(base_c), Median(ours_t) / Median(base_t), invalid[0],
              invalid[1]);
}

void JobHeader(const char* title) {
  std::printf("\n== %s: taskseq vs RoboTSP ==\n", title);
  std::printf("%-14s | %9s %8s %11s %7s | %9s %8s %7s | %10s %10s | %s\n", "job", "ours rad",
              "time s", "time range", "reached", "rtsp rad", "time s", "reached", "cost ratio",
              "time ratio", "legs invalid at 1 mrad (ours, rtsp)");
}

void JobTables(const std::vector<int>& sizes, int reps) {
  constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
  JobHeader("UR5 table job (meshes, SRDF, free tool axis every pi/4)");
  for (int size : sizes) {
    const fs::path file = kSource / "bench/data" / ("ur5_table_" + std::to_string(size) + ".json");
    JobRow(std::to_string(size) + " tasks", file, 0.0, reps);
  }
  JobHeader("UR5 cluttered cells (100-102 varied tool orientations), at +-pi and the real +-2pi");
  JobRow("shelf +-pi", kSource / "examples/ur5_shelf.json", 0.0, reps);
  JobRow("shelf +-2pi", kSource / "examples/ur5_shelf.json", kTwoPi, reps);
  JobRow("cage +-pi", kSource / "examples/ur5_cage.json", 0.0, reps);
  JobRow("cage +-2pi", kSource / "examples/ur5_cage.json", kTwoPi, reps);
  JobRow("table96 +-2pi", kSource / "bench/data/ur5_table_100.json", kTwoPi, reps);
  std::printf(
      "(costs and times: medians over seeds 1-%d, a run each; time range: ours, lowest-highest; "
      "cost and time ratio: ours / RoboTSP of the medians; invalid legs: over all runs)\n",
      reps);
}

// The UR5 table job at 261 to 9,913 tasks (examples/generate_robot_jobs.py --scale DIR), ours
// under a 4 GiB job memory limit, beside RoboTSP.
void ScaleTable(const fs::path& folder, int reps) {
  constexpr double kJobMemoryMib = 4096.0;
  std::vector<fs::path> files;
  for (const int size : {300, 1000, 3000, 10000}) {
    const fs::path file = folder / ("ur5_table_" + std::to_string(size) + ".json");
    if (fs::exists(file)) files.push_back(file);
  }
  std::printf("\n== UR5 table job at scale (ours under a %.0f MiB job limit) ==\n", kJobMemoryMib);
  std::printf("%6s | %9s %8s %9s | %9s %8s | %10s %10s | %s\n", "tasks", "ours rad", "time s",
              "peak MiB", "rtsp rad", "time s", "cost ratio", "time ratio",
              "legs invalid at 1 mrad (ours, rtsp)");
  for (const fs::path& file : files) {
    std::vector<double> ours_t, base_t;
    JobRun ours, base;
    int invalid[2] = {0, 0};
    for (int r = 0; r < reps; ++r) {
      ours = SolveJob(file, v1::METHOD_TASKSEQ, r == 0, 0.0, kJobMemoryMib);
      base = SolveJob(file, v1::METHOD_ROBOTSP, r == 0, 0.0);
      ours_t.push_back(ours.time_s);
      base_t.push_back(base.time_s);
      if (r == 0) invalid[0] = ours.invalid_legs, invalid[1] = base.invalid_legs;
    }
    std::printf("%6d | %9.3f %8.1f %9.0f | %9.3f %8.1f | %10.4f %10.2f | %d, %d\n", ours.tasks,
                ours.cost, Median(ours_t), ours.peak_mib, base.cost, Median(base_t),
                ours.cost / base.cost, Median(ours_t) / Median(base_t), invalid[0], invalid[1]);
    std::fflush(stdout);
  }
  std::printf("(times: medians over %d runs; peak: the solve's memory budget at its peak)\n", reps);
}

}  // namespace

int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape): a benchmark may abort
  int reps = 3;
  std::vector<int> sizes = {25, 50, 100, 200};
  std::string scale;
  bool skip_jobs = false;
  CLI::App app{"robot_bench: collision checks, IK and UR5 jobs, ours beside RoboTSP"};
  app.add_option("--reps", reps, "Runs a figure; for the jobs, seeds 1..N")
      ->check(CLI::Range(1, 1000));
  app.add_option("--sizes", sizes, "Task counts of the UR5 table job")
      ->delimiter(',')
      ->check(CLI::Range(1, 100000));
  app.add_flag("--skip-jobs", skip_jobs, "Only the collision and IK tables");
  app.add_option("--scale", scale, "The jobs generate_robot_jobs.py --scale wrote here")
      ->check(CLI::ExistingDirectory);
  CLI11_PARSE(app, argc, argv);
  const bool jobs = !skip_jobs;
  if (!scale.empty()) {
    ScaleTable(scale, reps);
    return 0;
  }
  CollisionTable(reps);
  IkTable(reps);
  if (jobs) JobTables(sizes, reps);
  return 0;
}
