#include "core/sequencing/correlation.h"

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"

#include "core/common/random.h"

namespace taskseq::sequencing {
namespace {

std::vector<CorrelationTask> RandomTasks(int n, uint64_t seed, bool with_rotation,
                                         bool mixed_position_only = false) {
  common::Rng rng(seed);
  std::vector<CorrelationTask> tasks;
  for (int i = 0; i < n; ++i) {
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    if (with_rotation)
      q = Eigen::Quaterniond(rng.Normal(), rng.Normal(), rng.Normal(), rng.Normal()).normalized();
    tasks.push_back(
        {geometry::Pose(Eigen::Vector3d(rng.Uniform(0, 1), rng.Uniform(0, 1), rng.Uniform(0, 0.3)),
                        q),
         mixed_position_only && rng.Uniform() < 0.3});
  }
  return tasks;
}

void ExpectSymmetricWithoutSelf(const TaskCorrelation& c) {
  for (int i = 0; i < static_cast<int>(c.neighbours.size()); ++i) {
    for (int j : c.neighbours[i]) {
      EXPECT_NE(i, j);
      EXPECT_TRUE(std::binary_search(c.neighbours[j].begin(), c.neighbours[j].end(), i));
    }
  }
}

struct Case {
  int n;
  int k;
  double radius;
  double lambda;
  bool rotation;
  bool mixed;
};

class CorrelationEqualsBruteForce : public ::testing::TestWithParam<Case> {};

TEST_P(CorrelationEqualsBruteForce, OnRandomSets) {
  const Case c = GetParam();
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const auto tasks = RandomTasks(c.n, seed, c.rotation, c.mixed);
    const CorrelationOptions options{c.k, c.radius, c.lambda};
    const auto fast = CorrelateTasks(tasks, options);
    const auto brute = CorrelateTasksBruteForce(tasks, options);
    ASSERT_TRUE(fast.ok() && brute.ok());
    EXPECT_EQ(fast->neighbours, brute->neighbours) << "seed " << seed;
    ExpectSymmetricWithoutSelf(*fast);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CorrelationEqualsBruteForce,
    ::testing::Values(Case{300, 5, 0.0, 0.0, false, false}, Case{300, 0, 0.1, 0.0, false, false},
                      Case{300, 4, 0.08, 0.0, false, false}, Case{300, 6, 0.15, 0.02, true, false},
                      Case{300, 3, 0.0, 1.0, true, false}, Case{200, 6, 0.2, 0.05, true, true},
                      Case{50, 49, 0.0, 0.1, true, false}, Case{1, 5, 1.0, 0.0, false, false}),
    [](const ::testing::TestParamInfo<Case>& info) {
      return absl::StrCat("n", info.param.n, "_k", info.param.k, "_case", info.index);
    });

TEST(CorrelationTest, KAtLeastNMinusOneCorrelatesAllPairs) {
  const auto tasks = RandomTasks(40, 9, true);
  const auto c = CorrelateTasks(tasks, {39, 0.0, 0.5});
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->num_pairs(), 40u * 39u / 2u);
  EXPECT_EQ(c->Pairs().size(), c->num_pairs());
}

TEST(CorrelationTest, KNearestFindsAnOutlierANeighbour) {
  auto tasks = RandomTasks(30, 3, false);
  tasks.push_back({geometry::Pose::FromTranslation(Eigen::Vector3d(50, 50, 50)), false});
  const auto c = CorrelateTasks(tasks, {1, 0.2, 0.0});
  ASSERT_TRUE(c.ok());
  EXPECT_GE(c->neighbours.back().size(), 1u);
}

// Three tight groups far apart: kNN within a group leaves the relation in three pieces, and
// k wide enough to reach across joins them.
TEST(CorrelationTest, GroupsFarApartAreSeparateComponents) {
  std::vector<CorrelationTask> tasks;
  for (int group = 0; group < 3; ++group) {
    for (const CorrelationTask& t : RandomTasks(10, 20 + group, false)) {
      tasks.push_back({geometry::Pose::FromTranslation(t.X_WK.translation() +
                                                       Eigen::Vector3d(10.0 * group, 0, 0)),
                       false});
    }
  }
  const auto apart = CorrelateTasks(tasks, {4, 0.0, 0.0});
  ASSERT_TRUE(apart.ok());
  EXPECT_EQ(apart->NumComponents(), 3);
  const auto joined = CorrelateTasks(tasks, {10, 0.0, 0.0});
  ASSERT_TRUE(joined.ok());
  EXPECT_EQ(joined->NumComponents(), 1);
  EXPECT_EQ(TaskCorrelation{}.NumComponents(), 0);
}

// A bound on the pairs holds for the k-d tree and the all-pairs path alike, and a bound the
// pairs fit within changes nothing.
TEST(CorrelationTest, MorePairsThanTheBoundAreRefused) {
  const auto tasks = RandomTasks(200, 4, false);
  const auto all = CorrelateTasks(tasks, {8, 10.0, 0.0});
  ASSERT_TRUE(all.ok());
  const long pairs = static_cast<long>(all->num_pairs());
  EXPECT_EQ(pairs, 200L * 199 / 2);
  for (const int k : {8, 199}) {
    CorrelationOptions options{k, 10.0, 0.0, pairs - 1};
    const auto refused = CorrelateTasks(tasks, options);
    EXPECT_EQ(refused.status().code(), absl::StatusCode::kResourceExhausted) << k;
    options.max_pairs = pairs;
    const auto fits = CorrelateTasks(tasks, options);
    ASSERT_TRUE(fits.ok()) << k;
    EXPECT_EQ(static_cast<long>(fits->num_pairs()), pairs);
  }
}

TEST(CorrelationTest, RejectsBadOptions) {
  const auto tasks = RandomTasks(5, 1, false);
  EXPECT_FALSE(CorrelateTasks(tasks, {-1, 0.0, 0.0}).ok());
  EXPECT_FALSE(CorrelateTasks(tasks, {1, NAN, 0.0}).ok());
  const auto bad = CorrelateTasks(tasks, {1, 0.0, -2.0});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("correlation.lambda"), std::string::npos);
  EXPECT_TRUE(CorrelateTasks({}, {3, 0.0, 0.0}).ok());
}

}  // namespace
}  // namespace taskseq::sequencing
