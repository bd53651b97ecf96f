#include "core/roadmap/edge_cost_oracle.h"

#include <map>
#include <mutex>

#include <gtest/gtest.h>

#include "tests/roadmap/fake_worlds.h"

namespace taskseq::roadmap {
namespace {

using testing::DiskWorld;

Eigen::VectorXd Q(double x, double y) { return Eigen::Vector2d(x, y); }

// A disk between configurations 2 and 3; 0 and 1 see each other.
struct DiskCell {
  DiskWorld world{{{Eigen::Vector2d(0, 0), 0.3}}};
  kinematics::JointSpace space = kinematics::JointSpace::Symmetric(2, 1.0);
  collision::MotionChecker motion{space, world, 0.005};
  Roadmap roadmap = [this] {
    RoadmapOptions o;
    o.sampling.target_count = 800;
    return *Roadmap::Build(space, world, o);
  }();
  std::vector<Eigen::VectorXd> configs = {Q(-0.8, 0.8), Q(0.8, 0.8), Q(-0.8, 0), Q(0.8, 0)};
  EdgeCostContext Context(EstimateCache* cache = nullptr) const {
    EdgeCostContext c;
    c.roadmap = &roadmap;
    c.motion = &motion;
    c.configs = &configs;
    c.cache = cache;
    return c;
  }
};

// Counts what it is asked for.
class MapCache final : public EstimateCache {
 public:
  std::optional<CostEstimate> FindEstimate(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                                           const std::string& tag) const override {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto it = map_.find(Key(a, b, tag));
    if (it == map_.end()) return std::nullopt;
    return it->second;
  }
  void PutEstimate(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const std::string& tag,
                   const CostEstimate& estimate) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    map_.emplace(Key(a, b, tag), estimate);
  }
  size_t size() const { return map_.size(); }

 private:
  static std::string Key(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                         const std::string& tag) {
    return absl::StrCat(a[0], ",", a[1], ",", b[0], ",", b[1], "/", tag);
  }
  mutable std::mutex mutex_;
  std::map<std::string, CostEstimate> map_;
};

TEST(EdgeCostOracleTest, EagerEstimatesWhenAddedLazyStartsAtTheJointDistance) {
  const DiskCell cell;
  const std::vector<PairKey> pairs = {{0, 1}, {2, 3}, {0, 1}};
  EagerEdgeCosts eager(cell.Context());
  ASSERT_TRUE(eager.AddPairs(pairs, {}, {}).ok());
  LazyEdgeCosts lazy(cell.Context());
  ASSERT_TRUE(lazy.AddPairs(pairs, {}, {}).ok());
  EXPECT_EQ(eager.stats().pairs, 2);
  EXPECT_EQ(lazy.stats().pairs, 2);
  EXPECT_EQ(eager.num_unchecked(), 0);
  EXPECT_EQ(lazy.num_unchecked(), 2);
  EXPECT_FALSE(lazy.IsChecked({2, 3}));
  EXPECT_DOUBLE_EQ(lazy.cost({2, 3}), 1.6);  // A lower bound: the disk is between.
  EXPECT_GT(eager.cost({2, 3}), 1.6 + 1e-3);
  EXPECT_GT(lazy.BytesPerPair(), 0.0);
  EXPECT_GT(eager.BytesPerPair(), lazy.BytesPerPair());  // Eager keeps paths.
}

TEST(EdgeCostOracleTest, CheckedLegsCostWhatEagerCostsSays) {
  const DiskCell cell;
  EagerEdgeCosts eager(cell.Context());
  LazyEdgeCosts lazy(cell.Context());
  const std::vector<PairKey> pairs = {{0, 1}, {2, 3}, {0, 2}};
  ASSERT_TRUE(eager.AddPairs(pairs, {}, {}).ok());
  ASSERT_TRUE(lazy.AddPairs(pairs, {}, {}).ok());
  const auto passable = lazy.CheckLegs({{2, 3}, {0, 2}}, {}, {});
  ASSERT_TRUE(passable.ok());
  EXPECT_TRUE(*passable);
  EXPECT_EQ(lazy.num_unchecked(), 1);
  EXPECT_EQ(lazy.stats().legs_checked, 2);
  EXPECT_EQ(lazy.stats().pairs, 3);  // Checking counts no pair twice.
  for (const PairKey& key : {PairKey{2, 3}, PairKey{0, 2}}) {
    EXPECT_EQ(lazy.cost(key), eager.cost(key));
  }
  EXPECT_EQ(eager.CheckLegs({{2, 3}}, {}, {}).value(), true);
}

// Pairs added over several calls (as widened correlation adds them) are each held once, in
// key order, and a checked pair stays checked, with its path, when more are added around it.
TEST(EdgeCostOracleTest, PairsAddedInBatchesAreHeldOnceAndKeepTheirVerdicts) {
  const DiskCell cell;
  LazyEdgeCosts lazy(cell.Context());
  ASSERT_TRUE(lazy.AddPairs({{2, 3}, {0, 3}}, {}, {}).ok());
  EXPECT_TRUE(lazy.Contains({0, 3}));
  EXPECT_FALSE(lazy.Contains({0, 2}));
  EXPECT_FALSE(lazy.Contains({3, 4}));  // past the last
  ASSERT_TRUE(lazy.CheckLegs({{2, 3}}, {}, {}).ok());
  const double checked = lazy.cost({2, 3});
  ASSERT_TRUE(lazy.AddPairs({{1, 3}, {0, 1}, {2, 3}, {0, 3}, {1, 2}}, {}, {}).ok());
  ASSERT_TRUE(lazy.AddPairs({{0, 2}, {1, 2}}, {}, {}).ok());
  std::vector<PairKey> visited;
  lazy.ForEachPair([&](const PairKey& key, double cost) {
    visited.push_back(key);
    EXPECT_EQ(cost, lazy.cost(key));
  });
  const std::vector<PairKey> expected = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  EXPECT_EQ(visited, expected);
  EXPECT_TRUE(lazy.Contains({0, 2}));
  EXPECT_EQ(lazy.stats().pairs, 6);
  EXPECT_EQ(lazy.num_unchecked(), 5);
  EXPECT_TRUE(lazy.IsChecked({2, 3}));
  EXPECT_EQ(lazy.cost({2, 3}), checked);
  EXPECT_GE(lazy.estimate({2, 3}).path.size(), 2u);
  EXPECT_DOUBLE_EQ(lazy.cost({0, 1}), 1.6);  // still its bound
}

TEST(EdgeCostOracleTest, TheCacheIsFilledThenRead) {
  const DiskCell cell;
  MapCache cache;
  EagerEdgeCosts first(cell.Context(&cache));
  ASSERT_TRUE(first.AddPairs({{0, 1}, {2, 3}}, {}, {}).ok());
  EXPECT_EQ(cache.size(), 2u);
  const long checks = cell.world.num_checks();
  EagerEdgeCosts second(cell.Context(&cache));
  ASSERT_TRUE(second.AddPairs({{0, 1}, {2, 3}}, {}, {}).ok());
  EXPECT_EQ(cell.world.num_checks(), checks);  // Nothing estimated again.
  EXPECT_EQ(second.cost({2, 3}), first.cost({2, 3}));
}

TEST(EdgeCostOracleTest, AStopIsAnErrorOfItsKind) {
  const DiskCell cell;
  EagerEdgeCosts eager(cell.Context());
  const common::Termination cancelled;
  cancelled.Cancel();
  EXPECT_EQ(eager.AddPairs({{2, 3}}, cancelled, {}).code(), absl::StatusCode::kCancelled);
  // Lazy pairs are only bounded, yet millions take a while: a stopped solve adds none.
  LazyEdgeCosts lazy(cell.Context());
  EXPECT_EQ(lazy.AddPairs({{0, 1}, {2, 3}}, cancelled, {}).code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(lazy.stats().pairs, 0);
  EXPECT_FALSE(lazy.Contains({2, 3}));
}

}  // namespace
}  // namespace taskseq::roadmap
