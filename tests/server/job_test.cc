#include "server/job.h"
#include "api/job_files.h"

#include <gtest/gtest.h>

namespace taskseq::server {
namespace {

const char* kJob = R"({
  "name": "t",
  "robot": {"planar": {"linkLengths": [2, 2]}},
  "obstacles": [{"box2d": {"min": [2, -2], "max": [6, -1]}}],
  "tasks": [{"id": "a", "pose": {"position": {"x": 1, "y": 1}}, "positionOnly": true},
            {"id": "b", "pose": {"position": {"x": -1, "y": 2}}, "positionOnly": true}],
  "jointLimits": [{"lower": -6.28, "upper": 6.28}, {"lower": -6.28, "upper": 6.28}]
})";

std::string Error(const std::string& json) {
  auto proto = api::ParseJobJson(json);
  if (!proto.ok()) return std::string(proto.status().message());
  auto job = LoadJob(*proto);
  return job.ok() ? "" : std::string(job.status().message());
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

TEST(JobTest, AGoodJobLoads) {
  auto proto = api::ParseJobJson(kJob);
  ASSERT_TRUE(proto.ok()) << proto.status();
  auto job = LoadJob(*proto);
  ASSERT_TRUE(job.ok()) << job.status();
  EXPECT_EQ(job->problem.tasks.size(), 2u);
  EXPECT_TRUE(job->problem.tasks[0].position_only);
  EXPECT_DOUBLE_EQ(job->cell->joint_space().upper()[1], 6.28);
  auto result = sequencing::Solve(job->problem, job->options);
  ASSERT_TRUE(result.ok()) << result.status();
  const v1::SolveResult out = ToProtoResult("t", job->options.method, *result);
  EXPECT_DOUBLE_EQ(out.cost(), result->cost);
  ASSERT_EQ(out.stops_size(), static_cast<int>(result->stops.size()));
  ASSERT_EQ(out.legs_size(), static_cast<int>(result->legs.size()));
  EXPECT_EQ(out.legs(0).path_size(), static_cast<int>(result->legs[0].path.size()));
  EXPECT_EQ(out.stops(0).q().values_size(), 2);
}

TEST(JobTest, BadJobsGetErrorsNamingTheField) {
  const std::string job = kJob;
  EXPECT_NE(Error("{not json").find("job:"), std::string::npos);
  EXPECT_NE(Error(Replace(job, "\"name\"", "\"nmae\"")).find("nmae"), std::string::npos);
  EXPECT_NE(Error(Replace(job, "\"x\": 1,", "\"x\": \"NaN\",")).find("tasks[0].pose.position.x"),
            std::string::npos);
  EXPECT_NE(Error(Replace(job, "\"position\": {\"x\": 1, \"y\": 1}}",
                          "\"position\": {\"x\": 1, \"y\": 1}, \"orientation\": {\"w\": 0}}"))
                .find("tasks[0].pose.orientation: quaternion norm is 0"),
            std::string::npos);
  EXPECT_NE(
      Error(Replace(job, "\"lower\": -6.28, \"upper\": 6.28}]", "\"lower\": 1, \"upper\": 0}]"))
          .find("joint_limits[1]: lower 1 > upper 0"),
      std::string::npos);
  EXPECT_NE(Error(Replace(job, ", {\"lower\": -6.28, \"upper\": 6.28}]", "]"))
                .find("joint_limits: 1 given, the arm has 2 joints"),
            std::string::npos);
  EXPECT_NE(Error(Replace(job, "\"linkLengths\": [2, 2]", "\"linkLengths\": [2, -2]"))
                .find("link_lengths[1]"),
            std::string::npos);
  EXPECT_NE(Error(Replace(job, "\"min\": [2, -2]", "\"min\": [7, -2]")).find("obstacles[0]"),
            std::string::npos);
  const size_t tasks = job.find("\"tasks\"");
  const size_t limits = job.find("\"jointLimits\"");
  EXPECT_NE(Error(job.substr(0, tasks) + "\"tasks\": [],\n  " + job.substr(limits))
                .find("tasks: the job has no tasks"),
            std::string::npos);
  EXPECT_NE(Error(Replace(job, "\"jointLimits\"", "\"home\": [1, 2, 3], \"jointLimits\""))
                .find("home: 3 values, the arm has 2 joints"),
            std::string::npos);
}

TEST(JobTest, HomeOutsideTheLimitsIsRejectedBeforeTheSolve) {
  auto proto =
      api::ParseJobJson(Replace(kJob, "\"jointLimits\"", "\"home\": [9, 0], \"jointLimits\""));
  ASSERT_TRUE(proto.ok());
  const auto job = LoadJob(*proto);
  ASSERT_FALSE(job.ok());
  EXPECT_EQ(job.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(job.status().message().find("home: q[0] = 9"), std::string::npos);
}

}  // namespace
}  // namespace taskseq::server
