// Collision checks per second: FCL's dynamic AABB tree (ours) against all pairs (baseline),
// for the planar scenario and for a 6-DOF arm of primitives (UR5 DH geometry, capsule
// links) among 10 boxes. Configurations are uniform random, the same for both.
//   build/bench/collision_bench --benchmark_repetitions=5

#include <benchmark/benchmark.h>

#include <numbers>

#include "bench/planar_scenario.h"
#include "bench/ratio_table.h"
#include "core/collision/fcl_world.h"
#include "core/common/random.h"

namespace taskseq::bench {
namespace {

constexpr double kPi = std::numbers::pi;

std::unique_ptr<collision::FclWorld> PlanarWorld(bool broadphase) {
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
  options.use_broadphase = broadphase;
  return *collision::FclWorld::Create(chain, Eigen::Isometry3d::Identity(), links, obstacles,
                                      options);
}

// UR5 by its DH constants (../shared/data/robots/SOURCES.md), a capsule per link, ten
// boxes on and around a table.
std::unique_ptr<collision::FclWorld> ArmWorld(bool broadphase) {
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
  options.use_broadphase = broadphase;
  return *collision::FclWorld::Create(chain, Eigen::Isometry3d::Identity(), links, obstacles,
                                      options);
}

void Run(benchmark::State& state, const collision::FclWorld& world, int dof) {
  common::Rng rng(3);
  std::vector<Eigen::VectorXd> qs(1024, Eigen::VectorXd::Zero(dof));
  for (auto& q : qs) {
    for (int i = 0; i < dof; ++i) q[i] = rng.Uniform(-kPi, kPi);
  }
  size_t i = 0;
  long free = 0;
  for (auto _ : state) {
    free += world.IsFree(qs[i++ & 1023]);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["free_fraction"] = static_cast<double>(free) / state.iterations();
}

void BM_Planar_ours(benchmark::State& state) { Run(state, *PlanarWorld(true), 2); }
void BM_Planar_baseline(benchmark::State& state) { Run(state, *PlanarWorld(false), 2); }
void BM_Arm6_ours(benchmark::State& state) { Run(state, *ArmWorld(true), 6); }
void BM_Arm6_baseline(benchmark::State& state) { Run(state, *ArmWorld(false), 6); }

BENCHMARK(BM_Planar_ours)->Name("Planar/ours");
BENCHMARK(BM_Planar_baseline)->Name("Planar/baseline");
BENCHMARK(BM_Arm6_ours)->Name("Arm6Boxes10/ours");
BENCHMARK(BM_Arm6_baseline)->Name("Arm6Boxes10/baseline");

}  // namespace
}  // namespace taskseq::bench

TASKSEQ_BENCHMARK_MAIN_WITH_RATIOS()
