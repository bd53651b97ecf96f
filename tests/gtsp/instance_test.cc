#include "core/gtsp/instance.h"

#include <map>
#include <random>
#include <utility>

#include <gtest/gtest.h>

namespace taskseq::gtsp {
namespace {

// Sparse costs read back exactly as given, whatever the clusters' layout: interleaved
// vertex ids, rows that reach only part of a cluster, and rows that reach all of it.
TEST(GtspInstanceTest, SparseCostsAreTheEdgesGivenWithInterleavedAndPartialClusters) {
  constexpr int kClusters = 7;
  constexpr int kVertices = 42;
  std::vector<std::vector<int>> clusters(kClusters);
  for (int v = 0; v < kVertices; ++v) clusters[(v * 5) % kClusters].push_back(v);  // interleaved
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> cost(0.5, 9.0);
  std::map<std::pair<int, int>, double> expected;
  std::vector<GtspEdge> edges;
  for (int u = 0; u < kVertices; ++u) {
    for (int v = 0; v < kVertices; ++v) {
      const bool whole_cluster = (u + (v * 5) % kClusters) % 3 == 0;  // every v of a cluster
      if (u == v || (!whole_cluster && rng() % 2 == 0)) continue;
      const double c = cost(rng);
      edges.push_back({u, v, c});
      expected[{u, v}] = c;
    }
  }
  // A duplicate keeps the cheaper cost.
  edges.push_back({1, 2, 0.25});
  expected[{1, 2}] = 0.25;
  const auto inst = GtspInstance::FromEdges(clusters, edges, /*symmetric=*/false);
  ASSERT_TRUE(inst.ok()) << inst.status();
  int absent = 0;
  for (int u = 0; u < kVertices; ++u) {
    for (int v = 0; v < kVertices; ++v) {
      const auto it = expected.find({u, v});
      if (u == v) {
        EXPECT_EQ(inst->Cost(u, v), 0.0);
      } else if (it == expected.end()) {
        EXPECT_EQ(inst->Cost(u, v), kNoEdge) << u << " -> " << v;
        ++absent;
      } else {
        EXPECT_EQ(inst->Cost(u, v), it->second) << u << " -> " << v;
      }
    }
    const auto [begin, end] = inst->OutNeighbours(u);
    long listed = end - begin;
    long finite = 0;
    for (int v = 0; v < kVertices; ++v) finite += v != u && expected.count({u, v}) ? 1 : 0;
    EXPECT_EQ(listed, finite);
  }
  EXPECT_GT(absent, 100);  // the partial rows are really partial
}

}  // namespace
}  // namespace taskseq::gtsp
