// MotionBenchMaker's UR5 problems (shared/data/robots/ur5/problems.tar.bz2): real MoveIt
// scenes whose requests' start and goal states were generated collision-free. Our checker,
// with the UR5's meshes and SRDF, must agree.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "core/collision/fcl_world.h"
#include "core/common/random.h"
#include "core/model/moveit_scene.h"
#include "core/model/urdf_model.h"
#include "tests/scratch_dir.h"

namespace taskseq::model {
namespace {

namespace fs = std::filesystem;

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Unpacks `robot`'s problem archive into `dir`; false if the archive is not here.
bool ExtractProblems(const std::string& robot, const ScratchDir& dir) {
  const fs::path archive =
      fs::path(TASKSEQ_SHARED_DIR) / "data/robots" / robot / "problems.tar.bz2";
  if (!fs::exists(archive)) return false;
  const std::string command = "tar xjf '" + archive.string() + "' -C '" + dir.path().string() + "'";
  return std::system(command.c_str()) == 0;
}

TEST(MotionBenchMakerTest, Ur5StartAndGoalStatesAreCollisionFree) {
  const ScratchDir dir;
  if (!ExtractProblems("ur5", dir)) GTEST_SKIP() << "the UR5's problem archive is not here";

  const fs::path robot = fs::path(TASKSEQ_SOURCE_DIR) / "examples/robots/ur5";
  UrdfOptions options{"base_link", "tool0", ReadText(robot / "ur5.srdf")};
  auto model = LoadUrdfFile(robot / "ur5.urdf", options);
  ASSERT_TRUE(model.ok()) << model.status();
  collision::FclWorldOptions world_options;
  world_options.disabled_pairs = model->disabled_pairs;
  world_options.sphere_prefilter = false;  // the meshes alone; the spheres are tested below

  std::map<std::string, std::pair<int, int>> valid;  // scenario -> (valid states, states)
  std::vector<std::string> invalid;
  for (const auto& scenario : fs::directory_iterator(dir / "problems")) {
    const std::string name = scenario.path().filename().string();
    for (int i = 1; i <= 100; ++i) {
      char id[8];
      std::snprintf(id, sizeof(id), "%04d", i);
      const fs::path scene_path = scenario.path() / ("scene" + std::string(id) + ".yaml");
      const fs::path request_path = scenario.path() / ("request" + std::string(id) + ".yaml");
      if (!fs::exists(scene_path)) continue;
      auto obstacles = ParseMoveItScene(ReadText(scene_path));
      ASSERT_TRUE(obstacles.ok()) << scene_path << ": " << obstacles.status();
      auto request = ParseMoveItRequest(ReadText(request_path));
      ASSERT_TRUE(request.ok()) << request_path << ": " << request.status();
      auto world = collision::FclWorld::Create(model->chain, model->X_WB, model->geometry,
                                               *obstacles, world_options);
      ASSERT_TRUE(world.ok()) << world.status();
      for (const auto* state : {&request->start, &request->goal}) {
        Eigen::VectorXd q(model->chain.dof());
        for (int j = 0; j < q.size(); ++j) {
          auto it = state->find(model->chain.joints()[j].name);
          ASSERT_NE(it, state->end()) << request_path;
          q[j] = it->second;
        }
        const bool free = (*world)->IsFree(q);
        // Control: the same state with a ball at the forearm's middle collides.
        std::vector<Eigen::Isometry3d> X_BL;
        model->chain.CalcLinkPoses(q, X_BL);
        std::vector<collision::Obstacle> with_ball = *obstacles;
        with_ball.push_back(
            {"ball", collision::Shape::Sphere(0.05), Eigen::Isometry3d::Identity()});
        with_ball.back().X_WG.translation() =
            model->X_WB * (0.5 * (X_BL[3].translation() + X_BL[4].translation()));
        auto control = collision::FclWorld::Create(model->chain, model->X_WB, model->geometry,
                                                   with_ball, world_options);
        ASSERT_TRUE(control.ok());
        EXPECT_FALSE((*control)->IsFree(q)) << request_path;
        auto& [ok, total] = valid[name];
        ok += free;
        ++total;
        if (!free) {
          invalid.push_back(name + "/" + id + (state == &request->start ? " start" : " goal"));
        }
      }
    }
  }
  int ok_all = 0;
  int total_all = 0;
  for (const auto& [name, counts] : valid) {
    std::printf("%-24s %3d of %3d states free\n", name.c_str(), counts.first, counts.second);
    ok_all += counts.first;
    total_all += counts.second;
  }
  std::printf("%-24s %3d of %3d states free\n", "all", ok_all, total_all);
  for (const std::string& s : invalid) std::printf("  in collision: %s\n", s.c_str());
  EXPECT_EQ(valid.size(), 7u);
  EXPECT_EQ(total_all, 1400);
  EXPECT_EQ(ok_all, total_all);
}

// The sphere prefilter decides no configuration differently from the meshes alone, in every
// MotionBenchMaker scene of `robot`: uniform configurations within the limits, and
// configurations near each problem's start and goal (which sit close to obstacles).
// `spheres_decide_some`: some configurations are decided by the spheres alone.
void ExpectSpheresKeepMeshVerdicts(const std::string& robot, const std::string& tip,
                                   bool spheres_decide_some) {
  const ScratchDir dir;
  if (!ExtractProblems(robot, dir))
    GTEST_SKIP() << "the " << robot << " problem archive is not here";
  const fs::path files = fs::path(TASKSEQ_SOURCE_DIR) / "examples/robots" / robot;
  auto model =
      LoadUrdfFile(files / (robot + ".urdf"), {"", tip, ReadText(files / (robot + ".srdf"))});
  ASSERT_TRUE(model.ok()) << model.status();
  collision::FclWorldOptions exact_options;
  exact_options.disabled_pairs = model->disabled_pairs;
  exact_options.sphere_prefilter = false;
  collision::FclWorldOptions sphere_options = exact_options;
  sphere_options.sphere_prefilter = true;
  const kinematics::JointSpace& space = model->chain.joint_space();
  common::Rng rng(17);
  long checks = 0;
  long colliding = 0;
  long exact_after_spheres = 0;
  for (const auto& scenario : fs::directory_iterator(dir / "problems")) {
    for (int i = 1; i <= 100; i += 4) {
      char id[8];
      std::snprintf(id, sizeof(id), "%04d", i);
      const fs::path scene_path = scenario.path() / ("scene" + std::string(id) + ".yaml");
      if (!fs::exists(scene_path)) continue;
      auto obstacles = ParseMoveItScene(ReadText(scene_path));
      ASSERT_TRUE(obstacles.ok()) << scene_path;
      auto request =
          ParseMoveItRequest(ReadText(scenario.path() / ("request" + std::string(id) + ".yaml")));
      ASSERT_TRUE(request.ok()) << scene_path;
      auto exact = collision::FclWorld::Create(model->chain, model->X_WB, model->geometry,
                                               *obstacles, exact_options);
      auto spheres = collision::FclWorld::Create(model->chain, model->X_WB, model->geometry,
                                                 *obstacles, sphere_options);
      ASSERT_TRUE(exact.ok() && spheres.ok());
      ASSERT_GT((*spheres)->num_spheres(), 0);
      Eigen::VectorXd start(model->chain.dof());
      for (int j = 0; j < start.size(); ++j) {
        start[j] = request->start.at(model->chain.joints()[j].name);
      }
      for (int k = 0; k < 40; ++k) {
        Eigen::VectorXd q = start;
        for (int j = 0; j < q.size(); ++j) {
          q[j] = k < 20 ? rng.Uniform(space.lower()[j], space.upper()[j])
                        : std::clamp(start[j] + rng.Uniform(-0.3, 0.3), space.lower()[j],
                                     space.upper()[j]);
        }
        const long before = (*spheres)->num_exact_checks();
        const bool free = (*exact)->IsFree(q);
        ASSERT_EQ((*spheres)->IsFree(q), free) << scene_path << " q = " << q.transpose();
        exact_after_spheres += (*spheres)->num_exact_checks() - before;
        colliding += !free;
        ++checks;
      }
    }
  }
  std::printf("%s: %ld configurations, %ld in collision, %ld needed an exact check\n",
              robot.c_str(), checks, colliding, exact_after_spheres);
  EXPECT_GT(checks, 5000);
  EXPECT_GT(colliding, checks / 20);  // the scenes are cluttered enough to mean something
  if (spheres_decide_some) {
    EXPECT_LT(exact_after_spheres, checks);
  }
}

// The UR5's SRDF leaves base_link against upper_arm_link enabled, and those meshes stay
// within millimetres of each other at every configuration, so every UR5 check ends in at least
// that one exact pair; the spheres still spare the others.
TEST(MotionBenchMakerTest, Ur5SpheresKeepTheMeshVerdicts) {
  ExpectSpheresKeepMeshVerdicts("ur5", "tool0", false);
}

TEST(MotionBenchMakerTest, PandaSpheresKeepTheMeshVerdicts) {
  ExpectSpheresKeepMeshVerdicts("panda", "panda_hand", true);
}

}  // namespace
}  // namespace taskseq::model
