#include "core/roadmap/roadmap.h"

#include <cmath>
#include <cstring>
#include <numbers>
#include <tuple>

#include <gtest/gtest.h>

#include "core/roadmap/edge_costs.h"
#include "tests/roadmap/fake_worlds.h"

namespace taskseq::roadmap {
namespace {

using testing::DiskWorld;
using testing::WallWorld;

Eigen::VectorXd Q(double x, double y) { return Eigen::Vector2d(x, y); }

kinematics::JointSpace Box2d() { return kinematics::JointSpace::Symmetric(2, 1.0); }

RoadmapOptions SmallOptions(int count, uint64_t seed = 1) {
  RoadmapOptions options;
  options.sampling.target_count = count;
  options.sampling.seed = seed;
  return options;
}

TEST(PoissonDiskTest, FreeWellSpreadAndDeterministic) {
  const DiskWorld world({{Eigen::Vector2d(0, 0), 0.4}});
  const auto space = Box2d();
  PoissonDiskOptions options;
  options.target_count = 400;
  const auto a = SamplePoissonDisk(space, world, options);
  const auto b = SamplePoissonDisk(space, world, options);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->qs.size(), 400u);
  for (size_t i = 0; i < a->qs.size(); ++i) {
    EXPECT_TRUE(world.IsFree(a->qs[i]));
    EXPECT_TRUE(space.Contains(a->qs[i]));
    EXPECT_EQ(a->qs[i], b->qs[i]);
  }
  // Free area about 4 - 0.5 = 3.5; a uniform sample of 400 points would have pairs far
  // closer than this; best-candidate keeps them apart.
  EXPECT_GT(a->min_spacing, 0.25 * std::sqrt(3.5 / 400));
  options.target_count = 0;
  EXPECT_FALSE(SamplePoissonDisk(space, world, options).ok());
}

// Rounds are checked ahead side by side on a guess of their order, then taken in turn: the
// samples, and the checks the sampler counts, are those of one round at a time (rounds_ahead
// 1, one thread), with obstacles, at saturation and when the check budget runs out.
TEST(PoissonDiskTest, SamplesDoNotDependOnRoundsAheadOrThreads) {
  const DiskWorld world({{Eigen::Vector2d(0.3, 0.2), 0.5}, {Eigen::Vector2d(-0.6, -0.5), 0.3}});
  const DiskWorld nearly_blocked({{Eigen::Vector2d(0, 0), 1.3}});
  struct Case {
    const DiskWorld* world;
    int target_count;
    double min_spacing;
  };
  for (const Case& c :
       {Case{&world, 700, 0.0}, Case{&world, 100000, 0.15}, Case{&nearly_blocked, 300, 0.0}}) {
    PoissonDiskOptions serial;
    serial.target_count = c.target_count;
    serial.min_spacing = c.min_spacing;
    serial.max_checks_per_sample = 20;
    serial.rounds_ahead = 1;
    serial.num_threads = 1;
    const auto expected = SamplePoissonDisk(Box2d(), *c.world, serial);
    ASSERT_TRUE(expected.ok());
    ASSERT_GT(expected->qs.size(), 10u);
    for (const auto& [rounds_ahead, threads] : {std::pair(64, 2), std::pair(7, 0)}) {
      PoissonDiskOptions batched = serial;
      batched.rounds_ahead = rounds_ahead;
      batched.num_threads = threads;
      const auto samples = SamplePoissonDisk(Box2d(), *c.world, batched);
      ASSERT_TRUE(samples.ok());
      EXPECT_EQ(samples->qs, expected->qs) << c.target_count << " " << rounds_ahead;
      EXPECT_EQ(samples->collision_checks, expected->collision_checks);
    }
  }
}

TEST(PoissonDiskTest, MinSpacingIsHonouredAndSaturates) {
  const DiskWorld world({});
  PoissonDiskOptions options;
  options.target_count = 100000;
  options.min_spacing = 0.2;
  const auto samples = SamplePoissonDisk(Box2d(), world, options);
  ASSERT_TRUE(samples.ok());
  EXPECT_GE(samples->min_spacing, 0.2);
  // A 2 x 2 square holds at most about 4 / (0.2^2 * sqrt(3) / 2) = 115 such points.
  EXPECT_GT(samples->qs.size(), 40u);
  EXPECT_LT(samples->qs.size(), 120u);
}

// Free for its first `free_checks` checks, blocked after them; cancels `stop` at its
// `cancel_at`-th check.
class NarrowingWorld final : public collision::ConfigurationChecker {
 public:
  NarrowingWorld(long free_checks, long cancel_at, common::Termination stop)
      : free_checks_(free_checks), cancel_at_(cancel_at), stop_(std::move(stop)) {}
  bool IsFree(const Eigen::VectorXd& /*q*/) const override {
    CountCheck();
    if (num_checks() == cancel_at_) stop_.Cancel();
    return num_checks() <= free_checks_;
  }

 private:
  long free_checks_;
  long cancel_at_;
  common::Termination stop_;
};

TEST(PoissonDiskTest, AStopEndsSamplingWhereNoFreeSampleIsFound) {
  // Three samples, then a space where no candidate is free: the count never moves again, and
  // the stop must still be seen within a sample's candidates, not at the check budget.
  const common::Termination stop;
  const NarrowingWorld world(/*free_checks=*/3, /*cancel_at=*/500, stop);
  PoissonDiskOptions options;
  options.target_count = 1000;  // a budget of 200,000 checks
  const auto samples = SamplePoissonDisk(Box2d(), world, options, stop);
  ASSERT_TRUE(samples.ok());
  EXPECT_EQ(samples->qs.size(), 3u);
  EXPECT_LE(samples->collision_checks, 500 + options.candidates);
}

TEST(PoissonDiskTest, WorksInSevenDimensions) {
  const DiskWorld world({});
  PoissonDiskOptions options;
  options.target_count = 500;
  const auto samples = SamplePoissonDisk(kinematics::JointSpace::Symmetric(7, 3.0), world, options);
  ASSERT_TRUE(samples.ok());
  EXPECT_EQ(samples->qs.size(), 500u);
  EXPECT_GT(samples->min_spacing, 0.5);
}

TEST(RoadmapTest, StraightLineWhenFreeAndDetourAroundADisk) {
  const DiskWorld world({{Eigen::Vector2d(0, 0), 0.3}});
  const auto space = Box2d();
  const collision::MotionChecker motion(space, world, 0.005);
  const auto roadmap = Roadmap::Build(space, world, SmallOptions(800));
  ASSERT_TRUE(roadmap.ok()) << roadmap.status();
  const std::vector<Eigen::VectorXd> configs = {Q(-0.8, 0.8), Q(0.8, 0.8), Q(-0.8, 0), Q(0.8, 0)};
  const auto costs = EstimateEdgeCosts(*roadmap, motion, configs, {{0, 1}, {2, 3}});
  ASSERT_TRUE(costs.ok()) << costs.status();
  const CostEstimate& free = costs->estimates[0];
  EXPECT_TRUE(free.straight);
  EXPECT_DOUBLE_EQ(free.cost, 1.6);
  ASSERT_EQ(free.path.size(), 2u);
  const CostEstimate& around = costs->estimates[1];
  EXPECT_FALSE(around.straight);
  // The geodesic around a disk of radius 0.3 between (-0.8, 0) and (0.8, 0):
  // two tangents of sqrt(0.8^2 - 0.3^2) and an arc of 0.3 * (pi - 2 acos(0.3 / 0.8)).
  const double tangent = std::sqrt(0.64 - 0.09);
  const double geodesic = 2 * tangent + 0.3 * (std::numbers::pi - 2 * std::acos(0.3 / 0.8));
  EXPECT_GE(around.cost, geodesic - 1e-9);
  EXPECT_LT(around.cost, geodesic * 1.08);
  EXPECT_EQ(costs->stats.straight, 1);
  EXPECT_EQ(costs->stats.via_roadmap, 1);
}

TEST(RoadmapTest, NoPathThroughAClosedWall) {
  const WallWorld world(0.0, 0.05, 0.0, 0.0);
  const auto space = Box2d();
  const collision::MotionChecker motion(space, world, 0.005);
  const auto roadmap = Roadmap::Build(space, world, SmallOptions(500));
  ASSERT_TRUE(roadmap.ok());
  const auto costs = EstimateEdgeCosts(*roadmap, motion, {Q(-0.5, 0), Q(0.5, 0.2)}, {{0, 1}});
  ASSERT_TRUE(costs.ok());
  EXPECT_TRUE(std::isinf(costs->estimates[0].cost));
  EXPECT_NE(costs->estimates[0].reason.find("no collision-free path"), std::string::npos);
  EXPECT_EQ(costs->stats.no_path, 1);
}

TEST(RoadmapTest, LazyPathsNeverContainACollidingEdge) {
  const WallWorld world(0.0, 0.05, 0.6, 0.08);  // a narrow gap near the top
  const auto space = Box2d();
  const collision::MotionChecker motion(space, world, 0.01);
  const collision::MotionChecker fine(space, world, 0.0005);
  const auto roadmap = Roadmap::Build(space, world, SmallOptions(1500));
  ASSERT_TRUE(roadmap.ok());
  std::vector<Eigen::VectorXd> configs;
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < 6; ++i) {
    configs.push_back(Q(-0.9 + 0.1 * i, -0.8 + 0.3 * i));
    configs.push_back(Q(0.4 + 0.1 * i, 0.9 - 0.3 * i));
    pairs.emplace_back(2 * i, 2 * i + 1);
  }
  const auto costs = EstimateEdgeCosts(*roadmap, motion, configs, pairs);
  ASSERT_TRUE(costs.ok());
  for (const CostEstimate& est : costs->estimates) {
    ASSERT_TRUE(std::isfinite(est.cost)) << est.reason;
    for (size_t k = 1; k < est.path.size(); ++k) {
      EXPECT_TRUE(fine.IsFree(est.path[k - 1], est.path[k]));
    }
    EXPECT_NEAR(est.cost, space.PathLength(est.path), 1e-12);
  }
  // Lazy: far fewer edges checked than exist.
  EXPECT_LT(costs->stats.edges_checked, roadmap->num_edges() / 2);
}

TEST(RoadmapTest, SearchesTowardsFewTargetsFindTheSameCostsCheckingFewerEdges) {
  // A source left of a wall and targets right of it, past its gap. With more targets than
  // kMaxBoundedTargets the search is Dijkstra's; towards one target it is A*, keyed by the distance
  // left. Without lazy rounds: the rule every search falls back to, checking as it settles.
  const WallWorld world(0.0, 0.05, 0.6, 0.08);
  const auto space = Box2d();
  const collision::MotionChecker motion(space, world, 0.01);
  std::vector<Eigen::VectorXd> configs{Q(-0.7, -0.6)};
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < 20; ++i) {
    configs.push_back(Q(0.3 + 0.03 * i, -0.8 + 0.08 * i));
    pairs.emplace_back(0, i + 1);
  }
  EdgeCostOptions options;
  options.try_straight = false;
  options.num_threads = 1;
  options.lazy_rounds = 0;
  const auto all_map = Roadmap::Build(space, world, SmallOptions(1500, 3));
  ASSERT_TRUE(all_map.ok());
  const auto all = EstimateEdgeCosts(*all_map, motion, configs, pairs, options);
  ASSERT_TRUE(all.ok());
  long fewer = 0;
  for (int t : {0, 7, 19}) {
    const auto one_map = Roadmap::Build(space, world, SmallOptions(1500, 3));
    ASSERT_TRUE(one_map.ok());
    const auto one = EstimateEdgeCosts(*one_map, motion, configs, {pairs[t]}, options);
    ASSERT_TRUE(one.ok());
    ASSERT_TRUE(std::isfinite(one->estimates[0].cost)) << one->estimates[0].reason;
    EXPECT_NEAR(one->estimates[0].cost, all->estimates[t].cost, 1e-9) << "target " << t;
    if (one->stats.edges_checked < all->stats.edges_checked / 2) ++fewer;
  }
  EXPECT_EQ(fewer, 3);
}

TEST(RoadmapTest, LazyRoundsFindTheSamePathsCheckingFewerEdges) {
  // Round a disk: checking every edge a node is settled through checks the whole region the
  // A* settles on its way round; lazy rounds check the candidate paths' edges only.
  const DiskWorld world({{Eigen::Vector2d(0.0, 0.0), 0.35}, {Eigen::Vector2d(0.5, 0.6), 0.15}});
  const auto space = Box2d();
  const collision::MotionChecker motion(space, world, 0.01);
  std::vector<Eigen::VectorXd> configs{Q(-0.8, 0.05), Q(0.8, -0.05), Q(0.75, 0.7), Q(-0.1, -0.8)};
  const std::vector<std::pair<int, int>> pairs{{0, 1}, {0, 2}, {3, 2}};
  EdgeCostOptions options;
  options.try_straight = false;
  options.num_threads = 1;  // sources side by side share verdicts: the counts would vary
  std::vector<EdgeCosts> results;
  for (int rounds : {0, 24}) {
    const auto roadmap = Roadmap::Build(space, world, SmallOptions(1200, 1));
    ASSERT_TRUE(roadmap.ok());
    options.lazy_rounds = rounds;
    auto costs = EstimateEdgeCosts(*roadmap, motion, configs, pairs, options);
    ASSERT_TRUE(costs.ok());
    results.push_back(*std::move(costs));
  }
  for (size_t p = 0; p < pairs.size(); ++p) {
    ASSERT_TRUE(std::isfinite(results[1].estimates[p].cost)) << results[1].estimates[p].reason;
    EXPECT_NEAR(results[1].estimates[p].cost, results[0].estimates[p].cost, 1e-9) << p;
    const auto& path = results[1].estimates[p].path;
    for (size_t k = 1; k < path.size(); ++k) EXPECT_TRUE(motion.IsFree(path[k - 1], path[k]));
  }
  EXPECT_LT(results[1].stats.edges_checked, results[0].stats.edges_checked / 2);  // 55 of 268
  EXPECT_GT(results[1].stats.searches, results[0].stats.searches);  // blocked edges re-routed
}

TEST(RoadmapTest, SameResultWithOneAndTwoThreads) {
  const DiskWorld world({{Eigen::Vector2d(0.2, 0.1), 0.3}, {Eigen::Vector2d(-0.5, -0.4), 0.2}});
  const auto space = Box2d();
  const collision::MotionChecker motion(space, world, 0.01);
  std::vector<Eigen::VectorXd> configs;
  for (int i = 0; i < 12; ++i)
    configs.push_back(Q(std::cos(i * 0.5) * 0.85, std::sin(i * 0.5) * 0.85));
  std::vector<std::pair<int, int>> pairs;
  for (int a = 0; a < 12; ++a) {
    for (int b = a + 1; b < 12; ++b) pairs.emplace_back(a, b);
  }
  std::vector<EdgeCosts> results;
  for (int threads : {1, 2}) {
    const auto roadmap = Roadmap::Build(space, world, SmallOptions(600, 9));
    ASSERT_TRUE(roadmap.ok());
    EdgeCostOptions options;
    options.num_threads = threads;
    auto costs = EstimateEdgeCosts(*roadmap, motion, configs, pairs, options);
    ASSERT_TRUE(costs.ok());
    results.push_back(*std::move(costs));
  }
  for (size_t p = 0; p < pairs.size(); ++p) {
    EXPECT_EQ(results[0].estimates[p].cost, results[1].estimates[p].cost);
    EXPECT_EQ(results[0].estimates[p].path, results[1].estimates[p].path);
  }
}

TEST(RoadmapTest, SerialisationRoundTripGivesIdenticalResults) {
  const DiskWorld world({{Eigen::Vector2d(0, 0), 0.35}});
  const auto space = Box2d();
  const collision::MotionChecker motion(space, world, 0.01);
  auto roadmap = Roadmap::Build(space, world, SmallOptions(500));
  ASSERT_TRUE(roadmap.ok());
  const std::vector<Eigen::VectorXd> configs = {Q(-0.7, 0.05), Q(0.7, -0.05), Q(0, 0.8)};
  const std::vector<std::pair<int, int>> pairs = {{0, 1}, {0, 2}, {1, 2}};
  const auto first = EstimateEdgeCosts(*roadmap, motion, configs, pairs);
  ASSERT_TRUE(first.ok());
  const std::string bytes = roadmap->Serialize();
  auto loaded = Roadmap::Deserialize(bytes, space);
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  EXPECT_EQ(loaded->num_nodes(), roadmap->num_nodes());
  EXPECT_EQ(loaded->num_edges(), roadmap->num_edges());
  EXPECT_EQ(loaded->CountEdges(EdgeState::kValid), roadmap->CountEdges(EdgeState::kValid));
  EXPECT_EQ(loaded->Serialize(), bytes);
  const auto second = EstimateEdgeCosts(*loaded, motion, configs, pairs);
  ASSERT_TRUE(second.ok());
  for (size_t p = 0; p < pairs.size(); ++p) {
    EXPECT_EQ(first->estimates[p].cost, second->estimates[p].cost);
  }
  // Warm: the verdicts came along, so nothing new needed checking.
  EXPECT_EQ(second->stats.edges_checked, 0);
  // Corruption is detected, never trusted.
  std::string corrupt = bytes;
  corrupt[corrupt.size() / 2] ^= 0x5a;
  EXPECT_FALSE(Roadmap::Deserialize(corrupt, space).ok());
  EXPECT_FALSE(Roadmap::Deserialize(bytes.substr(0, bytes.size() - 9), space).ok());
  EXPECT_FALSE(Roadmap::Deserialize("", space).ok());
  EXPECT_FALSE(Roadmap::Deserialize(bytes, kinematics::JointSpace::Symmetric(2, 2.0)).ok());
}

// `bytes` with `value` written at `offset` and the trailing checksum (FNV-1a, as anyone can
// compute it) made to match again: what someone who can write the cache folder can do.
std::string Crafted(std::string bytes, size_t offset, double value) {
  std::memcpy(bytes.data() + offset, &value, sizeof(value));
  uint64_t h = 14695981039346656037ull;
  for (size_t i = 0; i + sizeof(uint64_t) < bytes.size(); ++i) {
    h ^= static_cast<unsigned char>(bytes[i]);
    h *= 1099511628211ull;
  }
  std::memcpy(bytes.data() + bytes.size() - sizeof(h), &h, sizeof(h));
  return bytes;
}

TEST(RoadmapTest, ACraftedFileWithAGoodChecksumIsStillRefusedWhenItsContentIsImpossible) {
  const DiskWorld world({{Eigen::Vector2d(0, 0), 0.35}});
  const auto space = Box2d();
  auto roadmap = Roadmap::Build(space, world, SmallOptions(200));
  ASSERT_TRUE(roadmap.ok());
  const std::string bytes = roadmap->Serialize();
  ASSERT_TRUE(Roadmap::Deserialize(Crafted(bytes, 36 + 8, roadmap->node(0)[1]), space).ok());
  // Header: magic 4, version 4, fingerprint 8, dof 4, node count 8, radius 8; then the nodes.
  constexpr size_t kRadius = 28;
  constexpr size_t kFirstNode = 36;
  const size_t first_edge =
      kFirstNode + 2 * sizeof(double) * roadmap->num_nodes() + 8 * (roadmap->num_nodes() + 2);
  for (const auto& [offset, value, why] : std::vector<std::tuple<size_t, double, std::string>>{
           {kFirstNode, std::nan(""), "a node outside the joint limits"},
           {kFirstNode + 8, 50.0, "a node outside the joint limits"},
           {kRadius, -1.0, "bad connection radius"},
           {first_edge + 4, -0.5, "an edge length that its nodes do not give"},
           {first_edge + 4, 1e-9, "an edge length that its nodes do not give"}}) {
    const auto loaded = Roadmap::Deserialize(Crafted(bytes, offset, value), space);
    ASSERT_FALSE(loaded.ok()) << why;
    EXPECT_NE(loaded.status().message().find(why), std::string::npos) << loaded.status();
  }
}

TEST(RoadmapTest, BuildEstimateCoversWhatTheRoadmapHolds) {
  const DiskWorld world({{Eigen::Vector2d(0, 0), 0.35}});
  for (int count : {200, 2000}) {
    const RoadmapOptions options = SmallOptions(count);
    auto roadmap = Roadmap::Build(Box2d(), world, options);
    ASSERT_TRUE(roadmap.ok());
    const double estimate = Roadmap::EstimateBuildBytes(2, options);
    EXPECT_GE(estimate, static_cast<double>(roadmap->memory_bytes())) << count;
    // An estimate, not a refusal of everything: within a small factor of what it keeps.
    EXPECT_LT(estimate, 8.0 * static_cast<double>(roadmap->memory_bytes())) << count;
  }
  RoadmapOptions huge = SmallOptions(2'000'000'000);
  EXPECT_GT(Roadmap::EstimateBuildBytes(7, huge), 1e12);
}

TEST(RoadmapTest, ContinuousJointsConnectAcrossTheSeam) {
  const auto space =
      kinematics::JointSpace::Create({{"a", kinematics::JointType::kContinuous, 0, 0},
                                      {"b", kinematics::JointType::kRevolute, -1, 1}});
  ASSERT_TRUE(space.ok());
  const DiskWorld world({});
  const collision::MotionChecker motion(*space, world, 0.01);
  const auto roadmap = Roadmap::Build(*space, world, SmallOptions(300));
  ASSERT_TRUE(roadmap.ok());
  // Just either side of +-pi: the short way round is 0.2 rad, not 2pi - 0.2.
  const auto near = roadmap->Near(Q(3.1, 0.0), 0.5, 100);
  bool across = false;
  for (const auto& [node, d] : near) across |= roadmap->node(node)[0] < 0;
  EXPECT_TRUE(across);
  const auto costs = EstimateEdgeCosts(*roadmap, motion, {Q(3.04, 0), Q(-3.04, 0)}, {{0, 1}});
  ASSERT_TRUE(costs.ok());
  EXPECT_NEAR(costs->estimates[0].cost, 2 * std::numbers::pi - 6.08, 1e-9);
}

// A window 2pi wide is a fundamental domain of the torus: its roadmap's nodes, connected on
// the torus, join across the seam the window cuts, with no sampling again.
TEST(RoadmapTest, AWindowsNodesConnectedOnTheTorusJoinAcrossItsSeam) {
  const auto window = kinematics::JointSpace::Create(
      {{"a", kinematics::JointType::kRevolute, -std::numbers::pi, std::numbers::pi},
       {"b", kinematics::JointType::kRevolute, -1, 1}});
  const auto torus =
      kinematics::JointSpace::Create({{"a", kinematics::JointType::kContinuous, 0, 0},
                                      {"b", kinematics::JointType::kRevolute, -1, 1}});
  ASSERT_TRUE(window.ok() && torus.ok());
  const DiskWorld world({{Eigen::Vector2d(0, 0), 0.5}});
  const auto in_window = Roadmap::Build(*window, world, SmallOptions(300));
  ASSERT_TRUE(in_window.ok());
  const long checks = world.num_checks();
  common::MemoryBudget memory(0.0);
  const auto on_torus =
      Roadmap::FromFreeNodes(*torus, in_window->nodes(), SmallOptions(300), {}, {}, &memory);
  ASSERT_TRUE(on_torus.ok()) << on_torus.status();
  EXPECT_EQ(world.num_checks(), checks);  // nothing sampled or checked
  ASSERT_EQ(on_torus->num_nodes(), in_window->num_nodes());
  EXPECT_GT(on_torus->num_edges(), in_window->num_edges());
  EXPECT_GT(memory.used_bytes(), 0.0);
  int across = 0;
  for (int a = 0; a < on_torus->num_nodes(); ++a) {
    EXPECT_EQ(on_torus->node(a), in_window->node(a));
    for (size_t k = on_torus->neighbours_begin(a); k < on_torus->neighbours_end(a); ++k) {
      across += std::abs(on_torus->node(on_torus->neighbour(k))[0] - on_torus->node(a)[0]) >
                std::numbers::pi;
    }
  }
  EXPECT_GT(across, 0);
  EXPECT_TRUE(
      absl::IsFailedPrecondition(Roadmap::FromFreeNodes(*torus, {}, SmallOptions(300)).status()));
  EXPECT_TRUE(absl::IsInvalidArgument(
      Roadmap::FromFreeNodes(*torus, {Eigen::Vector3d::Zero()}, SmallOptions(300)).status()));
  common::MemoryBudget small(1000.0);
  EXPECT_TRUE(absl::IsResourceExhausted(
      Roadmap::FromFreeNodes(*torus, in_window->nodes(), SmallOptions(300), {}, {}, &small)
          .status()));
}

}  // namespace
}  // namespace taskseq::roadmap
