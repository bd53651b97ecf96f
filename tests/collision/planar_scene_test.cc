#include "core/collision/planar_scene.h"

#include <filesystem>
#include <fstream>
#include <numbers>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/kinematics/planar_arm.h"
#include "core/kinematics/torus_copies.h"

namespace taskseq::collision {
namespace {

// The scenario README: with +-2pi limits, tasks 1 3 12 15 17 19 21 25 26 have both IK
// solutions in collision; the other 21 give 144 configurations.
TEST(PlanarSceneTest, SeedScenarioHasExactlyTheReachableTasksItsReadmeLists) {
  const std::string path = std::string(TASKSEQ_SHARED_DIR) + "/scenarios/planar_rr_seed.json";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  std::ifstream in(path);
  const nlohmann::json scenario = nlohmann::json::parse(in);
  std::vector<PlanarBox> boxes;
  for (const auto& o : scenario["obstacles"]) {
    boxes.push_back(
        {Eigen::Vector2d(o["min"][0], o["min"][1]), Eigen::Vector2d(o["max"][0], o["max"][1])});
  }
  const std::vector<double> lengths = scenario["robot"]["link_lengths"];
  const double limit = 2 * std::numbers::pi;
  auto world = MakePlanarFclWorld(lengths, -limit, limit, boxes);
  ASSERT_TRUE(world.ok()) << world.status();
  const auto arm = kinematics::PlanarArm::Create(lengths);
  const kinematics::JointSpace space = kinematics::JointSpace::Symmetric(2, limit);
  std::vector<int> unreachable;
  int configurations = 0;
  for (const auto& task : scenario["tasks"]) {
    const auto ik = arm->SolvePosition(Eigen::Vector2d(task["position"][0], task["position"][1]));
    int free = 0;
    for (const auto& q : ik.solutions) {
      for (const auto& copy : kinematics::TorusCopies(space, q)) free += (*world)->IsFree(copy);
    }
    if (free == 0) unreachable.push_back(task["id"]);
    configurations += free;
  }
  EXPECT_EQ(unreachable, (std::vector<int>{1, 3, 12, 15, 17, 19, 21, 25, 26}));
  EXPECT_EQ(configurations, 144);
}

}  // namespace
}  // namespace taskseq::collision
