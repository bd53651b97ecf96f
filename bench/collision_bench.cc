// Collision checks per second: ours (conservative spheres first, the exact FCL check only where
// spheres touch) against FCL alone (its dynamic AABB tree over the obstacles: the checker
// before the spheres), with the same verdicts. Worlds: the planar scenario; a 6-DOF arm of
// capsules (UR5 DH geometry) among 10 boxes; the UR5 of examples/robots/ur5 (its collision
// meshes and SRDF) in the shelf of examples/ur5_shelf.json. "Ur5Shelf/spheres" is the sphere
// stage alone (FclWorld::SpheresClear), the rate of a sphere-model checker.
// Configurations are uniform random within +-pi, the same for all. "Ur5ShelfWorld" is the
// cost of making that world from its files (the URDF and meshes loaded anew each time, so no
// mesh cache helps), with the spheres fitted (ours) and without (baseline).
//   build/bench/collision_bench --benchmark_repetitions=5

#include <benchmark/benchmark.h>

#include <fstream>
#include <numbers>

#include <nlohmann/json.hpp>

#include "bench/planar_scenario.h"
#include "bench/ratio_table.h"
#include "core/collision/fcl_world.h"
#include "core/common/random.h"
#include "core/model/urdf_model.h"

namespace taskseq::bench {
namespace {

constexpr double kPi = std::numbers::pi;

std::unique_ptr<collision::FclWorld> PlanarWorld(bool spheres) {
  const PlanarScenario s = LoadPlanarScenario(2 * kPi);
  const auto chain = kinematics::SerialChain::Planar(s.link_lengths, -2 * kPi, 2 * kPi);
  std::vector<collision::LinkGeometry> links;
  for (int i = 0; i < 2; ++i) {
    collision::LinkGeometry g{i + 1, collision::Shape::Box({s.link_lengths[i], 1e-4, 1e-4}),
                              Eigen::Isometry3d::Identity()};
    g.X_LG.translation() = Eigen::Vector3d(s.link_lengths[i] / 2, 0, 0);
    links.push_back(g);
  }
  std::vector<collision::Obstacle> obstacles;
  for (const auto& b : s.boxes) {
    collision::Obstacle o{"box",
                          collision::Shape::Box({b.max.x() - b.min.x(), b.max.y() - b.min.y(), 1}),
                          Eigen::Isometry3d::Identity()};
    o.X_WG.translation() << 0.5 * (b.min + b.max), 0.0;
    obstacles.push_back(o);
  }
  collision::FclWorldOptions options;
  options.sphere_prefilter = spheres;
  return *collision::FclWorld::Create(chain, Eigen::Isometry3d::Identity(), links, obstacles,
                                      options);
}

// UR5 by its DH constants (../shared/data/robots/SOURCES.md), a capsule per link, ten
// boxes on and around a table.
std::unique_ptr<collision::FclWorld> ArmWorld(bool spheres) {
  const double d[6] = {0.089159, 0, 0, 0.10915, 0.09465, 0.0823};
  const double a[6] = {0, -0.425, -0.39225, 0, 0, 0};
  const double alpha[6] = {kPi / 2, 0, 0, kPi / 2, -kPi / 2, 0};
  std::vector<kinematics::ChainJoint> joints;
  Eigen::Isometry3d X_prev = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i) {
    kinematics::ChainJoint j;
    j.name = "joint" + std::to_string(i + 1);
    j.X_PJ = X_prev;
    j.lower = -2 * kPi;
    j.upper = 2 * kPi;
    joints.push_back(j);
    X_prev = Eigen::Translation3d(0, 0, d[i]) * Eigen::Translation3d(a[i], 0, 0) *
             Eigen::AngleAxisd(alpha[i], Eigen::Vector3d::UnitX());
  }
  const auto chain = *kinematics::SerialChain::Create(joints, X_prev);
  std::vector<collision::LinkGeometry> links;
  for (int i = 1; i <= 6; ++i) {
    const double length = std::max(0.05, std::abs(a[i - 1]) + d[i - 1]);
    collision::LinkGeometry g{i, collision::Shape::Capsule(0.05, length),
                              Eigen::Isometry3d::Identity()};
    links.push_back(g);
  }
  std::vector<collision::Obstacle> obstacles;
  common::Rng rng(10);
  for (int b = 0; b < 10; ++b) {
    collision::Obstacle o{"box",
                          collision::Shape::Box({rng.Uniform(0.05, 0.3), rng.Uniform(0.05, 0.3),
                                                 rng.Uniform(0.05, 0.3)}),
                          Eigen::Isometry3d::Identity()};
    o.X_WG.translation() =
        Eigen::Vector3d(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-0.2, 0.8));
    obstacles.push_back(o);
  }
  collision::FclWorldOptions options;
  options.sphere_prefilter = spheres;
  return *collision::FclWorld::Create(chain, Eigen::Isometry3d::Identity(), links, obstacles,
                                      options);
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The UR5 of examples/robots/ur5 (its SRDF, and the collision geometry of `urdf`) among the
// boxes of examples/ur5_shelf.json. The sphere model (ur5_spherized.urdf) leaves out the
// pedestal, which its base spheres reach into, and stands two posts (cylinders) beside the
// shelf, so that it meets boxes and cylinders.
std::unique_ptr<collision::FclWorld> Ur5ShelfWorld(bool spheres,
                                                   const std::string& urdf = "ur5.urdf") {
  const std::string dir = std::string(TASKSEQ_SOURCE_DIR) + "/examples/";
  auto model = model::LoadUrdfFile(dir + "robots/ur5/" + urdf,
                                   {"base_link", "tool0", ReadText(dir + "robots/ur5/ur5.srdf")});
  if (!model.ok()) std::abort();
  const bool sphere_model = urdf != "ur5.urdf";
  std::vector<collision::Obstacle> obstacles;
  // The parsed job is kept in a local: a range-for over a member of a temporary would read it
  // after its destruction.
  const nlohmann::json job = nlohmann::json::parse(ReadText(dir + "ur5_shelf.json"));
  for (const auto& o : job["obstacles"]) {
    if (sphere_model && o["name"] == "pedestal") continue;
    const auto& size = o["box"]["size"];
    const auto& p = o["pose"]["position"];
    const Eigen::Vector3d box_size(size["x"].get<double>(), size["y"].get<double>(),
                                   size["z"].get<double>());
    collision::Obstacle box{o["name"], collision::Shape::Box(box_size),
                            Eigen::Isometry3d::Identity()};
    box.X_WG.translation() =
        Eigen::Vector3d(p.value("x", 0.0), p.value("y", 0.0), p.value("z", 0.0));
    obstacles.push_back(box);
  }
  if (sphere_model) {
    for (const double y : {-0.55, 0.55}) {
      collision::Obstacle post{"post", collision::Shape::Cylinder(0.04, 1.6),
                               Eigen::Isometry3d::Identity()};
      post.X_WG.translation() = Eigen::Vector3d(0.6, y, 0.8);
      obstacles.push_back(post);
    }
  }
  collision::FclWorldOptions options;
  options.disabled_pairs = model->disabled_pairs;
  options.sphere_prefilter = spheres;
  return *collision::FclWorld::Create(model->chain, model->X_WB, model->geometry, obstacles,
                                      options);
}

// Runs `check` (true: free, or clear) over the same 1,024 uniform configurations in turn;
// `fraction` names the share of trues.
template <typename Check>
void Run(benchmark::State& state, int dof, const char* fraction, Check check) {
  common::Rng rng(3);
  std::vector<Eigen::VectorXd> qs(1024, Eigen::VectorXd::Zero(dof));
  for (auto& q : qs) {
    for (int i = 0; i < dof; ++i) q[i] = rng.Uniform(-kPi, kPi);
  }
  size_t i = 0;
  long yes = 0;
  for (auto _ : state) {
    yes += check(qs[i++ & 1023]);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters[fraction] = static_cast<double>(yes) / state.iterations();
}

void Run(benchmark::State& state, const collision::FclWorld& world, int dof) {
  Run(state, dof, "free_fraction", [&](const Eigen::VectorXd& q) { return world.IsFree(q); });
  state.counters["exact_fraction"] =
      static_cast<double>(world.num_exact_checks()) / static_cast<double>(world.num_checks());
}

void RunSpheresAlone(benchmark::State& state, const collision::FclWorld& world, int dof) {
  Run(state, dof, "clear_fraction",
      [&](const Eigen::VectorXd& q) { return world.SpheresClear(q); });
}

void BM_Planar_ours(benchmark::State& state) { Run(state, *PlanarWorld(true), 2); }
void BM_Planar_baseline(benchmark::State& state) { Run(state, *PlanarWorld(false), 2); }
void BM_Arm6_ours(benchmark::State& state) { Run(state, *ArmWorld(true), 6); }
void BM_Arm6_baseline(benchmark::State& state) { Run(state, *ArmWorld(false), 6); }
void BM_Ur5Shelf_ours(benchmark::State& state) { Run(state, *Ur5ShelfWorld(true), 6); }
void BM_Ur5Shelf_baseline(benchmark::State& state) { Run(state, *Ur5ShelfWorld(false), 6); }
void BM_Ur5Shelf_spheres(benchmark::State& state) {
  RunSpheresAlone(state, *Ur5ShelfWorld(true), 6);
}

void BM_Ur5SphereModel_ours(benchmark::State& state) {
  Run(state, *Ur5ShelfWorld(true, "ur5_spherized.urdf"), 6);
}
void BM_Ur5SphereModel_baseline(benchmark::State& state) {
  Run(state, *Ur5ShelfWorld(false, "ur5_spherized.urdf"), 6);
}

void BM_Ur5ShelfWorld(benchmark::State& state, bool spheres) {
  for (auto _ : state) benchmark::DoNotOptimize(Ur5ShelfWorld(spheres));
}

BENCHMARK(BM_Planar_ours)->Name("Planar/ours");
BENCHMARK(BM_Planar_baseline)->Name("Planar/baseline");
BENCHMARK(BM_Arm6_ours)->Name("Arm6Boxes10/ours");
BENCHMARK(BM_Arm6_baseline)->Name("Arm6Boxes10/baseline");
BENCHMARK(BM_Ur5Shelf_ours)->Name("Ur5Shelf/ours");
BENCHMARK(BM_Ur5Shelf_baseline)->Name("Ur5Shelf/baseline");
BENCHMARK(BM_Ur5Shelf_spheres)->Name("Ur5ShelfSpheres/ours");
BENCHMARK(BM_Ur5Shelf_baseline)->Name("Ur5ShelfSpheres/baseline");
BENCHMARK(BM_Ur5SphereModel_ours)->Name("Ur5SphereModel/ours");
BENCHMARK(BM_Ur5SphereModel_baseline)->Name("Ur5SphereModel/baseline");
BENCHMARK_CAPTURE(BM_Ur5ShelfWorld, ours, true)
    ->Name("Ur5ShelfWorld/ours")
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Ur5ShelfWorld, baseline, false)
    ->Name("Ur5ShelfWorld/baseline")
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace taskseq::bench

TASKSEQ_BENCHMARK_MAIN_WITH_RATIOS()
