#include "core/gtsp/gtsplib_io.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

namespace taskseq::gtsp {
namespace {

const std::string kDir = std::string(TASKSEQ_SHARED_DIR) + "/data/gtsplib";

TEST(GtsplibIoTest, EveryReferenceTourCostsItsBestKnownValue) {
  if (!std::filesystem::exists(kDir)) GTEST_SKIP() << "no ../shared/data/gtsplib";
  std::ifstream optima(kDir + "/OPTIMA.tsv");
  std::string line;
  std::getline(optima, line);
  int checked = 0;
  while (std::getline(optima, line)) {
    std::istringstream row(line);
    std::string name;
    int nodes = 0;
    int sets = 0;
    double best = 0;
    row >> name >> nodes >> sets >> best;
    const auto problem = ReadGtsplibFile(kDir + "/" + name + ".gtsp");
    ASSERT_TRUE(problem.ok()) << problem.status();
    EXPECT_EQ(problem->instance.num_vertices(), nodes) << name;
    EXPECT_EQ(problem->instance.num_clusters(), sets) << name;
    std::ostringstream tour_name;
    tour_name << kDir << "/tours/" << name << "." << static_cast<long long>(best) << ".tour";
    const auto tour = ReadGtspTourFile(tour_name.str());
    ASSERT_TRUE(tour.ok()) << tour.status();
    ASSERT_TRUE(problem->instance.ValidateTour(*tour).ok()) << name;
    EXPECT_EQ(problem->instance.TourCost(*tour), best) << name;
    ++checked;
  }
  EXPECT_EQ(checked, 25);
}

TEST(GtsplibIoTest, ReadsTriangularFormatsAndKeysWithoutColon) {
  // The same symmetric 3-vertex instance in three layouts.
  const std::string header =
      "NAME: t\nTYPE GTSP\nDIMENSION : 3\nGTSP_SETS: 2\n"
      "EDGE_WEIGHT_TYPE: EXPLICIT\n";
  const std::string sets = "GTSP_SET_SECTION\n1 1 -1\n2 2 3 -1\nEOF\n";
  const std::string layouts[] = {
      "EDGE_WEIGHT_FORMAT: FULL_MATRIX\nEDGE_WEIGHT_SECTION\n0 4 5\n4 0 6\n5 6 0\n",
      "EDGE_WEIGHT_FORMAT: UPPER_DIAG_ROW\nEDGE_WEIGHT_SECTION\n0 4 5 0 6\n0\n",
      "EDGE_WEIGHT_FORMAT: LOWER_DIAG_ROW\nEDGE_WEIGHT_SECTION\n0\n4 0\n5 6 0\n",
      "EDGE_WEIGHT_FORMAT: UPPER_ROW\nEDGE_WEIGHT_SECTION\n4 5\n6\n",
      "EDGE_WEIGHT_FORMAT: LOWER_ROW\nEDGE_WEIGHT_SECTION\n4\n5 6\n",
  };
  for (const std::string& layout : layouts) {
    std::istringstream in(header + layout + sets);
    const auto p = ReadGtsplib(in);
    ASSERT_TRUE(p.ok()) << p.status() << "\n" << layout;
    EXPECT_EQ(p->instance.Cost(0, 1), 4);
    EXPECT_EQ(p->instance.Cost(2, 0), 5);
    EXPECT_EQ(p->instance.Cost(1, 2), 6);
    EXPECT_EQ(p->instance.cluster(1), (std::vector<int>{1, 2}));
  }
}

TEST(GtsplibIoTest, ErrorsNameTheLine) {
  const auto error = [](const std::string& text) {
    std::istringstream in(text);
    const auto p = ReadGtsplib(in, "bad.gtsp");
    EXPECT_FALSE(p.ok());
    return std::string(p.status().message());
  };
  const std::string head =
      "NAME: t\nTYPE: GTSP\nDIMENSION: 2\nGTSP_SETS: 2\nEDGE_WEIGHT_TYPE: EUC_2D\n"
      "NODE_COORD_SECTION\n1 0 0\n2 3 4\n";
  EXPECT_NE(error(head + "GTSP_SET_SECTION\n1 1 -1\n2 7 -1\nEOF\n")
                .find("bad.gtsp:11: set 2 names vertex 7"),
            std::string::npos);
  EXPECT_NE(error(head + "GTSP_SET_SECTION\n1 1 -1\n2 x -1\n").find("bad.gtsp:11"),
            std::string::npos);
  EXPECT_NE(error("NAME: t\nDIMENSION: -4\n").find("bad.gtsp:2: DIMENSION"), std::string::npos);
  EXPECT_NE(error("FOO: 1\n").find("unknown keyword 'FOO'"), std::string::npos);
  // A keyword given again would resize what an earlier section filled: a second, larger
  // DIMENSION after NODE_COORD_SECTION read past the coordinates (found by fuzz_gtsplib).
  EXPECT_NE(error(head + "DIMENSION: 52\nGTSP_SET_SECTION\n1 1 -1\n2 2 -1\nEOF\n")
                .find("bad.gtsp:9: DIMENSION is given twice"),
            std::string::npos);
  EXPECT_NE(
      error(head + "NODE_COORD_SECTION\n1 0 0\n2 3 4\n").find("NODE_COORD_SECTION is given twice"),
      std::string::npos);
  // Sizes a dense matrix cannot hold are refused before anything is allocated for them (a
  // fuzzed DIMENSION of 100,000 asked for 80 GB); a truncated section costs what it holds.
  EXPECT_NE(error("DIMENSION: 100000\nEDGE_WEIGHT_SECTION\n1 2 3\n").find("bad.gtsp:1: DIMENSION"),
            std::string::npos);
  EXPECT_NE(error("GTSP_SETS: 1000000000000\nDIMENSION: 2\n").find("bad.gtsp:1: GTSP_SETS"),
            std::string::npos);
  EXPECT_NE(error("DIMENSION: 10000\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_SECTION\n0 1 2\n")
                .find("unexpected end of file"),
            std::string::npos);
  EXPECT_NE(error(head + "GTSP_SET_SECTION\n1 1 -1\n").find("unexpected end of file"),
            std::string::npos);
  // A vertex in two sets, or in none, is the instance's error, still named.
  EXPECT_NE(error(head + "GTSP_SET_SECTION\n1 1 -1\n2 1 -1\nEOF\n").find("vertex 0 is in"),
            std::string::npos);
  EXPECT_FALSE(ReadGtsplibFile("/nonexistent.gtsp").ok());
}

TEST(GtsplibIoTest, WriteThenReadGivesTheSameInstanceAndTour) {
  std::istringstream in(
      "NAME: t\nTYPE: AGTSP\nDIMENSION: 3\nGTSP_SETS: 2\nEDGE_WEIGHT_TYPE: EXPLICIT\n"
      "EDGE_WEIGHT_FORMAT: FULL_MATRIX\nEDGE_WEIGHT_SECTION\n0 1.5 2\n3 0 inf\n4 5 0\n"
      "GTSP_SET_SECTION\n1 1 -1\n2 2 3 -1\nEOF\n");
  const auto p = ReadGtsplib(in);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->instance.Cost(1, 2), kNoEdge);
  std::stringstream buffer;
  WriteGtsplib(p->instance, "t", buffer);
  const auto q = ReadGtsplib(buffer);
  ASSERT_TRUE(q.ok()) << q.status();
  for (int u = 0; u < 3; ++u) {
    for (int v = 0; v < 3; ++v) EXPECT_EQ(p->instance.Cost(u, v), q->instance.Cost(u, v));
  }
  std::stringstream tour_text;
  WriteGtspTour("t", {0, 2}, 6, tour_text);
  const auto tour = ReadGtspTour(tour_text);
  ASSERT_TRUE(tour.ok());
  EXPECT_EQ(*tour, (std::vector<int>{0, 2}));
}

}  // namespace
}  // namespace taskseq::gtsp
