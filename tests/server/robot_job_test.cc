// The robot examples end to end: URDF with meshes and SRDF, the closed-form IK, the lazy
// pipeline, and every returned leg re-validated with the meshes at a fine resolution.
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "api/job_files.h"
#include "core/collision/motion_checker.h"
#include "core/sequencing/chain_cell.h"
#include "server/job.h"
#include "tests/scratch_dir.h"

namespace taskseq::server {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

const fs::path kExamples = fs::path(TASKSEQ_SOURCE_DIR) / "examples";

v1::SolveJob ReadExample(const std::string& name, int max_tasks) {
  auto job = api::ReadJobFile((kExamples / name).string());
  EXPECT_TRUE(job.ok()) << job.status();
  while (job->tasks_size() > max_tasks) job->mutable_tasks()->RemoveLast();
  return *job;
}

// Each leg is collision-free at 1 mrad and inside the limits; each stop reaches its task
// (up to the turn about the tool axis the task allows).
void ExpectValidTour(const LoadedJob& job, const sequencing::SequencingResult& result) {
  const auto& space = job.cell->joint_space();
  const collision::MotionChecker fine(space, job.cell->checker(), 0.001);
  ASSERT_EQ(result.legs.size(), result.stops.size());
  for (const auto& leg : result.legs) {
    ASSERT_GE(leg.path.size(), 2u);
    for (size_t i = 0; i + 1 < leg.path.size(); ++i) {
      ASSERT_TRUE(space.Contains(leg.path[i]));
      ASSERT_TRUE(fine.IsFree(leg.path[i], leg.path[i + 1])) << "leg " << leg.from;
    }
  }
  for (const auto& stop : result.stops) {
    if (stop.task_index < 0) continue;
    const sequencing::Task& task = job.problem.tasks[stop.task_index];
    const Eigen::Isometry3d X_WT = job.cell->CalcToolPose(stop.q).ToIsometry();
    const Eigen::Isometry3d X_WK = task.X_WK.ToIsometry();
    EXPECT_LE((X_WT.translation() - X_WK.translation()).norm(), 1e-9) << task.id;
    EXPECT_NEAR(X_WT.linear().col(2).dot(X_WK.linear().col(2)), 1.0, 1e-9) << task.id;
  }
}

// At the UR5's real +-2pi limits the solve runs on the torus and lifts its tour: every leg
// valid inside the limits, every stop on its task, and never dearer than at +-pi. The
// baseline answers too.
TEST(RobotJobTest, Ur5ShelfAtPlusMinusTwoPiLiftsATourNoDearerThanAtPlusMinusPi) {
  v1::SolveJob narrow = ReadExample("ur5_shelf.json", 16);
  v1::SolveJob wide = narrow;
  for (int i = 0; i < 6; ++i) {
    v1::JointLimit* l = wide.add_joint_limits();
    l->set_lower(-2 * std::numbers::pi);
    l->set_upper(2 * std::numbers::pi);
  }
  auto narrow_job = LoadJob(narrow, kExamples);
  auto wide_job = LoadJob(wide, kExamples);
  ASSERT_TRUE(narrow_job.ok() && wide_job.ok());
  auto at_pi = sequencing::Solve(narrow_job->problem, narrow_job->options);
  auto at_two_pi = sequencing::Solve(wide_job->problem, wide_job->options);
  ASSERT_TRUE(at_pi.ok()) << at_pi.status();
  ASSERT_TRUE(at_two_pi.ok()) << at_two_pi.status();
  EXPECT_EQ(at_two_pi->stops.size(), 16u);
  ExpectValidTour(*wide_job, *at_two_pi);
  EXPECT_LE(at_two_pi->cost, at_pi->cost * (1 + 1e-9));
  wide_job->options.method = sequencing::Method::kRoboTsp;
  auto baseline = sequencing::Solve(wide_job->problem, wide_job->options);
  ASSERT_TRUE(baseline.ok()) << baseline.status();
  ExpectValidTour(*wide_job, *baseline);
}

TEST(RobotJobTest, Ur5TableSolvesWithValidLegs) {
  const v1::SolveJob proto = ReadExample("ur5_table.json", 16);
  auto job = LoadJob(proto, kExamples);
  ASSERT_TRUE(job.ok()) << job.status();
  auto* cell = dynamic_cast<const sequencing::ChainCell*>(job->cell.get());
  ASSERT_NE(cell, nullptr);
  EXPECT_EQ(cell->ik().description(), "UR closed form");
  auto result = sequencing::Solve(job->problem, job->options);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->stops.size(), 17u);  // Home and 16 tasks.
  EXPECT_TRUE(result->unreachable.empty());
  ExpectValidTour(*job, *result);
  // Same job, same seed: the same tour.
  auto again = sequencing::Solve(job->problem, job->options);
  ASSERT_TRUE(again.ok());
  ASSERT_EQ(again->stops.size(), result->stops.size());
  for (size_t i = 0; i < result->stops.size(); ++i) {
    EXPECT_EQ(again->stops[i].task_id, result->stops[i].task_id);
    EXPECT_TRUE(again->stops[i].q.isApprox(result->stops[i].q, 0.0));
  }
}

TEST(RobotJobTest, Kr5AndPandaSolve) {
  for (const char* name : {"kr5_panel.json", "panda_table.json"}) {
    auto job = LoadJob(ReadExample(name, 10), kExamples);
    ASSERT_TRUE(job.ok()) << name << ": " << job.status();
    auto result = sequencing::Solve(job->problem, job->options);
    ASSERT_TRUE(result.ok()) << name << ": " << result.status();
    EXPECT_EQ(result->stops.size(), 10u) << name;
    ExpectValidTour(*job, *result);
  }
}

TEST(RobotJobTest, UnreachableTasksAreReportedNotFatal) {
  v1::SolveJob proto = ReadExample("ur5_table.json", 6);
  auto* far = proto.add_tasks();
  far->set_id("far");
  far->mutable_pose()->mutable_position()->set_x(3.0);
  far->mutable_pose()->mutable_position()->set_z(1.0);
  auto* inside = proto.add_tasks();
  inside->set_id("in_the_table");
  inside->mutable_pose()->mutable_position()->set_x(0.55);
  inside->mutable_pose()->mutable_position()->set_z(0.70);
  auto job = LoadJob(proto, kExamples);
  ASSERT_TRUE(job.ok()) << job.status();
  auto result = sequencing::Solve(job->problem, job->options);
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_EQ(result->unreachable.size(), 2u);
  EXPECT_EQ(result->unreachable[0].task_id, "far");
  EXPECT_THAT(result->unreachable[0].reason, HasSubstr("out of reach"));
  EXPECT_EQ(result->unreachable[1].task_id, "in_the_table");
  EXPECT_THAT(result->unreachable[1].reason, HasSubstr("in collision"));
  ExpectValidTour(*job, *result);
}

TEST(RobotJobTest, BadRobotJobsNameTheField) {
  const auto error = [](const v1::SolveJob& proto) {
    auto job = LoadJob(proto, kExamples);
    return job.ok() ? std::string() : std::string(job.status().message());
  };
  v1::SolveJob base = ReadExample("ur5_table.json", 3);
  v1::SolveJob j = base;
  j.mutable_robot()->mutable_urdf()->set_path("robots/ur5/missing.urdf");
  EXPECT_THAT(error(j), HasSubstr("robot.urdf.path 'robots/ur5/missing.urdf': no such file"));
  j = base;
  j.mutable_robot()->mutable_urdf()->set_tip_link("flange");
  EXPECT_THAT(error(j), HasSubstr("tip_link: 'flange' is not a link"));
  j = base;
  j.mutable_robot()->mutable_urdf()->mutable_ik()->set_solver(v1::IK_SOLVER_OPW);
  EXPECT_THAT(error(j), HasSubstr("robot.urdf.ik: not an OPW arm"));
  j = base;
  j.mutable_obstacles(0)->mutable_box()->mutable_size()->set_x(-1);
  EXPECT_THAT(error(j), HasSubstr("obstacles[0].box.size: must be > 0"));
  j = base;
  j.mutable_obstacles(1)->mutable_pose()->mutable_orientation()->set_w(3);
  EXPECT_THAT(error(j), HasSubstr("obstacles[1].pose"));
  j = base;
  j.mutable_tasks(0)->set_free_axis_step(-1);
  EXPECT_THAT(error(j), HasSubstr("tasks[0].free_axis_step"));
  j = base;
  j.set_scene_path("no_such_scene.yaml");
  EXPECT_THAT(error(j), HasSubstr("scene_path 'no_such_scene.yaml': no such file"));
  j = base;
  j.add_home(0.0);
  EXPECT_THAT(error(j), HasSubstr("home: 7 values, the arm has 6 joints"));
  j = base;
  j.mutable_robot()->mutable_urdf()->mutable_ik()->mutable_opw()->add_signs(2);
  EXPECT_THAT(error(j), HasSubstr("robot.urdf.ik.opw.signs: 6 values or none"));
}

TEST(RobotJobTest, MoveItScenesJoinTheObstacles) {
  const ScratchDir dir;
  {
    std::ofstream scene(dir / "scene.yaml");
    scene << "world:\n  collision_objects:\n    - id: wall\n      primitives:\n"
             "        - {type: box, dimensions: [0.05, 2, 2]}\n"
             "      primitive_poses:\n        - {position: [0.55, 0, 1.5]}\n";
  }
  v1::SolveJob proto = ReadExample("ur5_table.json", 3);
  proto.set_scene_path((dir / "scene.yaml").string());
  auto job = LoadJob(proto, kExamples);
  ASSERT_TRUE(job.ok()) << job.status();
  auto* cell = dynamic_cast<const sequencing::ChainCell*>(job->cell.get());
  EXPECT_EQ(cell->world().num_obstacles(), proto.obstacles_size() + 1);
}

}  // namespace
}  // namespace taskseq::server
