// The Planner service on a real loopback server, through our C++ client: solves, task
// batches, updates mid-solve, concurrency, cancellation, the queue, restarts with a cache
// directory, and a table of bad requests with the status each gets.
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <thread>
#include <vector>

#include <pthread.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "api/job_files.h"
#include "api/workspace_spec.h"
#include "client/loopback_server.h"
#include "server/job.h"
#include "tests/scratch_dir.h"

namespace taskseq::server {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using TestServer = client::LoopbackServer;
namespace fs = std::filesystem;

const fs::path kExamples = fs::path(TASKSEQ_SOURCE_DIR) / "examples";

// The planar benchmark at a coarser motion-check resolution: these tests are about the
// service, and its tour is the same at 0.05 rad for a sixth of the collision checks.
v1::SolveJob PlanarJob() {
  auto job = api::ReadJobFile((kExamples / "planar_rr.json").string());
  EXPECT_TRUE(job.ok()) << job.status();
  job->mutable_options()->set_resolution(0.05);
  return *job;
}

// A job that runs for seconds unless stopped: a dense roadmap.
v1::SolveJob SlowJob() {
  v1::SolveJob job = PlanarJob();
  job.mutable_options()->mutable_roadmap()->set_nodes(400000);
  return job;
}

std::vector<std::string> StopIds(const v1::SolveResult& r) {
  std::vector<std::string> ids;
  for (const auto& s : r.stops()) ids.push_back(s.task_id());
  return ids;
}

// Every task a result names: its stops and its unreachable tasks.
std::vector<std::string> TaskIds(const v1::SolveResult& r) {
  std::vector<std::string> ids = StopIds(r);
  for (const auto& u : r.unreachable()) ids.push_back(u.task_id());
  return ids;
}

TEST(PlannerServiceTest, SolvesThePlanarJobLikeTheCoreDoes) {
  TestServer server({});
  auto client = server.Client();
  int progress = 0;
  std::string job_id;
  auto result = client->Solve(PlanarJob(), [&](const v1::SolveEvent& e) {
    if (e.has_progress()) ++progress;
    if (e.has_accepted()) job_id = e.accepted().job_id();
  });
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_FALSE(job_id.empty());
  EXPECT_GT(progress, 3);
  EXPECT_EQ(result->revision(), 1);
  ASSERT_EQ(result->legs_size(), result->stops_size());
  EXPECT_EQ(result->stops_size() + result->unreachable_size(), PlanarJob().tasks_size());
  double sum = 0;
  for (const auto& leg : result->legs()) {
    ASSERT_GE(leg.path_size(), 2);
    sum += leg.cost();
  }
  EXPECT_NEAR(sum, result->cost(), 1e-9);

  // The same job solved by the core directly gives the same tour.
  auto job = LoadJob(PlanarJob());
  ASSERT_TRUE(job.ok());
  auto direct = sequencing::Solve(job->problem, job->options);
  ASSERT_TRUE(direct.ok());
  EXPECT_DOUBLE_EQ(result->cost(), direct->cost);
  ASSERT_EQ(result->stops_size(), static_cast<int>(direct->stops.size()));
  for (int i = 0; i < result->stops_size(); ++i) {
    EXPECT_EQ(result->stops(i).task_id(), direct->stops[i].task_id);
  }

  // Warm: the same server again (cached roadmap and legs) gives the same tour.
  auto again = client->Solve(PlanarJob(), {});
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_TRUE(again->stats().roadmap_cached());
  EXPECT_DOUBLE_EQ(again->cost(), result->cost());
  EXPECT_EQ(StopIds(*again), StopIds(*result));
}

// A cold solve's timings hold what it spent before the method's stages (loading the robot,
// building the cell and the roadmap), so they add up to nearly all of its wall time.
TEST(PlannerServiceTest, ColdTimingsCoverModelAndRoadmap) {
  TestServer server({});
  auto client = server.Client();
  const auto start = std::chrono::steady_clock::now();
  auto result = client->Solve(PlanarJob(), {});
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_GT(result->timings_size(), 2);
  EXPECT_EQ(result->timings(0).stage(), "model");
  double total = 0.0;
  for (const auto& t : result->timings()) total += t.seconds();
  EXPECT_LE(total, wall);
  EXPECT_GE(total, 0.9 * wall) << "timings " << total << " s of a " << wall << " s solve";
}

TEST(PlannerServiceTest, AJobStreamedInBatchesGivesTheSameTour) {
  TestServer server({});
  auto client = server.Client();
  auto whole = client->Solve(PlanarJob(), {}, 0, 1000);
  auto batched = client->Solve(PlanarJob(), {}, 0, 4);
  ASSERT_TRUE(whole.ok()) << whole.status();
  ASSERT_TRUE(batched.ok()) << batched.status();
  EXPECT_DOUBLE_EQ(whole->cost(), batched->cost());
  EXPECT_EQ(StopIds(*whole), StopIds(*batched));
}

TEST(PlannerServiceTest, AnUpdateMidSolveReSolvesWithTheNewTasks) {
  TestServer server({});
  auto client = server.Client();
  auto context = client->NewContext(120);
  auto stream = client->stub().Solve(context.get());
  v1::SolveRequest request;
  *request.mutable_job() = PlanarJob();
  ASSERT_TRUE(stream->Write(request));
  request.Clear();
  request.mutable_start();
  ASSERT_TRUE(stream->Write(request));
  // While the first solve runs: add a task, remove task "0".
  request.Clear();
  v1::Task* added = request.mutable_update()->add_add();
  added->set_id("added");
  added->mutable_pose()->mutable_position()->set_x(-1.0);
  added->mutable_pose()->mutable_position()->set_y(2.5);
  added->set_position_only(true);
  request.mutable_update()->add_remove("0");
  ASSERT_TRUE(stream->Write(request));

  std::vector<v1::SolveResult> results;
  v1::SolveEvent event;
  while (results.size() < 2 && stream->Read(&event)) {
    if (event.has_result()) results.push_back(event.result());
  }
  stream->WritesDone();
  while (stream->Read(&event)) {
    if (event.has_result()) results.push_back(event.result());
  }
  const grpc::Status status = stream->Finish();
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_EQ(results.size(), 2u);
  EXPECT_EQ(results[0].revision(), 1);
  EXPECT_EQ(results[1].revision(), 2);
  const auto first = StopIds(results[0]);
  const auto second = StopIds(results[1]);
  EXPECT_THAT(first, ::testing::Contains("0"));
  EXPECT_THAT(first, ::testing::Not(::testing::Contains("added")));
  EXPECT_THAT(second, ::testing::Contains("added"));
  EXPECT_THAT(second, ::testing::Not(::testing::Contains("0")));
}

TEST(PlannerServiceTest, ConcurrentSolvesAllSucceedAlike) {
  ServiceOptions options;
  options.max_concurrent = 2;
  TestServer server(options);
  std::vector<absl::StatusOr<v1::SolveResult>> results(4, absl::UnknownError("not run"));
  std::vector<std::thread> threads;
  for (int i = 0; i < 4; ++i) {
    threads.emplace_back([&, i] { results[i] = server.Client()->Solve(PlanarJob(), {}); });
  }
  for (auto& t : threads) t.join();
  for (const auto& r : results) {
    ASSERT_TRUE(r.ok()) << r.status();
    EXPECT_DOUBLE_EQ(r->cost(), results[0]->cost());
  }
  auto info = server.Client()->GetServerInfo();
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->solves_completed(), 4);
  EXPECT_EQ(info->running_solves(), 0);
}

// Waits for the first progress event, cancels the call, and returns how long the server
// took to stop the solve's work (until no solve runs).
double CancelMidSolve(TestServer& server, grpc::StatusCode* code) {
  auto client = server.Client();
  auto context = client->NewContext(120);
  auto stream = client->stub().Solve(context.get());
  v1::SolveRequest request;
  *request.mutable_job() = SlowJob();
  stream->Write(request);
  stream->WritesDone();
  v1::SolveEvent event;
  while (stream->Read(&event) && !event.has_progress()) {
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  auto info_client = server.Client();
  EXPECT_TRUE(info_client->GetServerInfo().ok());
  const auto start = std::chrono::steady_clock::now();
  context->TryCancel();
  while (true) {
    auto info = info_client->GetServerInfo();
    if (info.ok() && info->running_solves() == 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  while (stream->Read(&event)) {
  }
  *code = stream->Finish().error_code();
  return seconds;
}

TEST(PlannerServiceTest, CancellingACallStopsItsSolve) {
  TestServer server({});
  grpc::StatusCode code = grpc::StatusCode::OK;
  const double seconds = CancelMidSolve(server, &code);
  EXPECT_EQ(code, grpc::StatusCode::CANCELLED);
  // The benchmark measures the latency; this only proves the work stops.
  EXPECT_LT(seconds, 2.0);
}

TEST(PlannerServiceTest, ACancelMessageStopsTheSolve) {
  TestServer server({});
  auto client = server.Client();
  auto context = client->NewContext(120);
  auto stream = client->stub().Solve(context.get());
  v1::SolveRequest request;
  *request.mutable_job() = SlowJob();
  stream->Write(request);
  request.Clear();
  request.mutable_start();
  stream->Write(request);
  v1::SolveEvent event;
  while (stream->Read(&event) && !event.has_progress()) {
  }
  request.Clear();
  request.mutable_cancel();
  const auto start = std::chrono::steady_clock::now();
  stream->Write(request);
  while (stream->Read(&event)) {
  }
  const grpc::Status status = stream->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::CANCELLED);
  EXPECT_THAT(status.error_message(), HasSubstr("cancelled by the client"));
  auto info_client = server.Client();
  while (info_client->GetServerInfo()->running_solves() != 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
}

TEST(PlannerServiceTest, ADeadlineStopsTheSolve) {
  TestServer server({});
  auto info = server.Client();
  ASSERT_TRUE(info->GetServerInfo().ok());
  const absl::Status status = server.Client()->Solve(SlowJob(), {}, 0.5).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kDeadlineExceeded) << status;
  const auto start = std::chrono::steady_clock::now();
  while (info->GetServerInfo()->running_solves() != 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
}

TEST(PlannerServiceTest, AJobOverTheMemoryLimitIsRefusedAndTheServerGoesOn) {
  ServiceOptions options;
  options.max_job_memory_bytes = 64.0 * (1 << 20);
  TestServer server(options);
  // 400,000 roadmap nodes need some 900 MiB: refused before anything is built.
  const absl::Status big = server.Client()->Solve(SlowJob(), {}, 30).status();
  EXPECT_EQ(big.code(), absl::StatusCode::kResourceExhausted) << big;
  EXPECT_THAT(big.message(), HasSubstr("memory: the roadmap (400000 nodes) would need about"));
  EXPECT_THAT(big.message(), HasSubstr("over this job's limit of 64 MiB"));
  // Within its limit the same server solves, and says what it estimated (no deadline: under
  // the sanitizers this solve alone takes about 30 s).
  auto planar = server.Client()->Solve(PlanarJob(), {});
  ASSERT_TRUE(planar.ok()) << planar.status();
  EXPECT_GT(planar->stats().estimated_peak_memory_mb(), 0.0);
  EXPECT_LT(planar->stats().estimated_peak_memory_mb(), 64.0);
}

TEST(PlannerServiceTest, AJobOverTheTimeLimitIsStoppedWithItsReason) {
  ServiceOptions options;
  options.max_job_seconds = 0.5;
  TestServer server(options);
  const auto start = std::chrono::steady_clock::now();
  // The client would wait 30 s; the server allows 0.5.
  const absl::Status late = server.Client()->Solve(SlowJob(), {}, 30).status();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(late.code(), absl::StatusCode::kDeadlineExceeded) << late;
  EXPECT_THAT(late.message(), HasSubstr("(this server allows 0.5 s per job: --max-job-s)"));
  EXPECT_LT(seconds, 5.0);
  // The client's own deadline keeps its own message.
  const absl::Status client_late = server.Client()->Solve(SlowJob(), {}, 0.2).status();
  EXPECT_EQ(client_late.code(), absl::StatusCode::kDeadlineExceeded) << client_late;
  EXPECT_THAT(client_late.message(), Not(HasSubstr("--max-job-s")));
}

TEST(PlannerServiceTest, AJobTooLargeForItsMemoryAsSentIsRefusedBeforeItQueues) {
  ServiceOptions options;
  options.max_job_memory_bytes = 8.0 * (1 << 20);
  TestServer server(options);
  // 30 tasks with 100,000-byte ids: each id is over the 256-byte bound, but the size of the
  // job as sent is checked first, as it arrives (16 times 2.9 MiB passes 8 MiB).
  v1::SolveJob job = PlanarJob();
  for (v1::Task& t : *job.mutable_tasks()) t.set_id(std::string(100000, 'x') + t.id());
  const absl::Status big = server.Client()->Solve(job, {}, 30).status();
  EXPECT_EQ(big.code(), absl::StatusCode::kResourceExhausted) << big;
  EXPECT_THAT(big.message(), HasSubstr("request: the job is 2.9 MiB as sent"));
  EXPECT_THAT(big.message(), HasSubstr("--max-job-memory-mb"));
  EXPECT_TRUE(server.Client()->GetServerInfo().ok());
}

TEST(PlannerServiceTest, AResultLargerThanTheServerMaySendIsRefusedNamingTheLimit) {
  ServiceOptions options;
  options.max_message_bytes = 1000;  // the planar tour's result is some kilobytes
  TestServer server(options);
  const absl::Status big = server.Client()->Solve(PlanarJob(), {}).status();
  EXPECT_EQ(big.code(), absl::StatusCode::kResourceExhausted) << big;
  EXPECT_THAT(big.message(), HasSubstr("more than this server sends in one message"));
  EXPECT_EQ(server.Client()->GetServerInfo()->solves_completed(), 0);
}

TEST(PlannerServiceTest, JobIdsDoNotRepeatAcrossRestarts) {
  std::set<std::string> ids;
  for (int restart = 0; restart < 8; ++restart) {
    PlannerService service({});
    const std::string first = service.NextRequestId();
    EXPECT_THAT(first, ::testing::MatchesRegex("[0-9a-f]{8}-000001"));
    EXPECT_TRUE(ids.insert(first).second) << first;
  }
}

TEST(PlannerServiceTest, ASolveToldToStopThatRunsOnCountsAsStuckUntilItEnds) {
  PlannerService service({});
  SolveHost& host = service;  // as a session sees it
  const int session = 0;
  const common::Termination stop;
  ASSERT_TRUE(host.SolveStarted(&session, stop, "ipv4:127.0.0.1:1").ok());
  EXPECT_EQ(service.StuckSolves(0.0), 0);
  stop.Cancel();
  EXPECT_EQ(service.StuckSolves(0.05), 0);  // noted as stopping from now
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(service.StuckSolves(0.05), 1);
  EXPECT_EQ(service.StuckSolves(10.0), 0);
  EXPECT_FALSE(service.WaitForSessions(std::chrono::steady_clock::now()));
  host.SolveEnded(&session);
  EXPECT_EQ(service.StuckSolves(0.0), 0);
  EXPECT_TRUE(service.WaitForSessions(std::chrono::steady_clock::now()));
}

// A stack no address space can hold makes every new thread fail as the system's limit on
// threads would (a container's pids limit, RLIMIT_NPROC): the solve is refused, not thrown
// into gRPC, and the service is left as before.
TEST(PlannerServiceTest, ASolveTheSystemHasNoThreadForIsRefusedWithItsReason) {
  PlannerService service({});
  SolveHost& host = service;  // as a session sees it
  const int session = 0;
  const common::Termination stop;
  ASSERT_TRUE(host.SolveStarted(&session, stop, "ipv4:127.0.0.1:1").ok());
  pthread_attr_t usual;
  pthread_attr_t unmappable;
  ASSERT_EQ(pthread_getattr_default_np(&usual), 0);
  ASSERT_EQ(pthread_attr_init(&unmappable), 0);
  ASSERT_EQ(pthread_attr_setstacksize(&unmappable, size_t{1} << 62), 0);
  ASSERT_EQ(pthread_setattr_default_np(&unmappable), 0);
  std::atomic<bool> ran{false};
  const absl::Status refused = host.StartWorker(&session, [&ran] { ran = true; });
  ASSERT_EQ(pthread_setattr_default_np(&usual), 0);
  pthread_attr_destroy(&unmappable);
  pthread_attr_destroy(&usual);
  EXPECT_EQ(refused.code(), absl::StatusCode::kResourceExhausted) << refused;
  EXPECT_THAT(refused.message(), HasSubstr("no thread to give this solve"));
  host.SolveEnded(&session);  // as the refused session does once gRPC is done with it
  EXPECT_TRUE(service.WaitForSessions(std::chrono::steady_clock::now()));
  EXPECT_FALSE(ran);

  // With threads to be had again, the next solve's worker runs and is joined.
  const int next = 1;
  ASSERT_TRUE(host.SolveStarted(&next, stop, "ipv4:127.0.0.1:1").ok());
  ASSERT_TRUE(host.StartWorker(&next,
                               [&] {
                                 ran = true;
                                 host.SolveEnded(&next);
                               })
                  .ok());
  EXPECT_TRUE(service.WaitForSessions(std::chrono::steady_clock::now() + std::chrono::seconds(10)));
  EXPECT_TRUE(ran);
}

TEST(PlannerServiceTest, AFullQueueIsRefused) {
  ServiceOptions options;
  options.max_concurrent = 1;
  options.max_queue = 1;
  TestServer server(options);
  std::vector<std::unique_ptr<grpc::ClientContext>> contexts;
  std::vector<grpc::StatusCode> codes(3, grpc::StatusCode::OK);
  std::vector<std::thread> threads;
  std::vector<std::unique_ptr<client::PlannerClient>> clients;
  for (int i = 0; i < 3; ++i) clients.push_back(server.Client());
  std::atomic<int> exhausted{0};
  for (int i = 0; i < 3; ++i) {
    threads.emplace_back([&, i] {
      auto result = clients[i]->Solve(SlowJob(), {}, 30);
      if (result.status().code() == absl::StatusCode::kResourceExhausted) {
        ++exhausted;
        EXPECT_THAT(result.status().message(), HasSubstr("queued"));
      }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  // The third waits for no slot: it is refused at once; then the others are cancelled.
  while (exhausted.load() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  server.service().CancelAll();
  for (auto& t : threads) t.join();
  EXPECT_EQ(exhausted.load(), 1);
}

TEST(PlannerServiceTest, ARestartKeepsTheCacheAndACorruptFileIsRebuilt) {
  const ScratchDir dir;
  ServiceOptions options;
  options.cache.dir = dir.path();
  v1::CreateWorkspaceRequest spec = api::WorkspaceSpecOf(PlanarJob());
  std::string id;
  int nodes = 0;
  double cost = 0;
  {
    TestServer server(options);
    auto workspace = server.Client()->CreateWorkspace(spec);
    ASSERT_TRUE(workspace.ok()) << workspace.status();
    id = workspace->workspace_id();
    nodes = workspace->roadmap_nodes();
    EXPECT_GT(nodes, 1000);
    EXPECT_FALSE(workspace->from_disk());
    v1::SolveJob job = PlanarJob();
    job.clear_robot();
    job.clear_obstacles();
    job.clear_joint_limits();
    job.set_workspace_id(id);
    auto result = server.Client()->Solve(job, {});
    ASSERT_TRUE(result.ok()) << result.status();
    cost = result->cost();
  }
  {
    TestServer server(options);
    auto workspace = server.Client()->GetWorkspace(id);
    ASSERT_TRUE(workspace.ok()) << workspace.status();
    EXPECT_TRUE(workspace->from_disk());
    EXPECT_EQ(workspace->roadmap_nodes(), nodes);
    EXPECT_GT(workspace->edges_checked(), 0);  // The first server's verdicts came back.
    auto result = server.Client()->Solve(PlanarJob(), {});
    ASSERT_TRUE(result.ok()) << result.status();
    EXPECT_DOUBLE_EQ(result->cost(), cost);
    auto list = server.Client()->ListWorkspaces();
    ASSERT_TRUE(list.ok());
    EXPECT_EQ(list->size(), 1u);
  }
  // Truncate the roadmap file: the next server ignores it and builds the same roadmap.
  const fs::path roadmap = dir / "workspaces" / (id + ".roadmap");
  ASSERT_TRUE(fs::exists(roadmap));
  fs::resize_file(roadmap, fs::file_size(roadmap) / 2);
  {
    TestServer server(options);
    auto workspace = server.Client()->GetWorkspace(id);
    ASSERT_TRUE(workspace.ok()) << workspace.status();
    EXPECT_FALSE(workspace->roadmap_built());  // GetWorkspace never builds one
    ASSERT_TRUE(server.Client()->Solve(PlanarJob(), {}).ok());
    workspace = server.Client()->GetWorkspace(id);
    ASSERT_TRUE(workspace.ok()) << workspace.status();
    EXPECT_TRUE(workspace->roadmap_built());
    EXPECT_FALSE(workspace->from_disk());
    EXPECT_EQ(workspace->roadmap_nodes(), nodes);
    EXPECT_TRUE(server.Client()->DeleteWorkspace(id).ok());
    EXPECT_EQ(server.Client()->GetWorkspace(id).status().code(), absl::StatusCode::kNotFound);
  }
}

// After a restart the listing holds what can be served and says whether its roadmap is
// stored; a damaged spec is not listed, and it and a damaged robot are named as what the
// client must send again.
TEST(PlannerServiceTest, TheCacheListsWhatItCanServeAndNamesWhatMustBeSentAgain) {
  const ScratchDir dir;
  ServiceOptions options;
  options.cache.dir = dir.path();
  std::vector<std::string> ids;
  std::string robot_id;
  auto kr5 = api::ReadJobFile((kExamples / "kr5_panel.json").string());
  ASSERT_TRUE(kr5.ok());
  ASSERT_TRUE(api::InlineJobFiles(*kr5, kExamples).ok());
  const v1::CreateWorkspaceRequest planar = api::WorkspaceSpecOf(PlanarJob());
  {
    TestServer server(options);
    for (const uint64_t seed : {1, 2, 3}) {
      v1::CreateWorkspaceRequest spec = planar;
      spec.set_seed(seed);
      auto workspace = server.Client()->CreateWorkspace(spec);
      ASSERT_TRUE(workspace.ok()) << workspace.status();
      ids.push_back(workspace->workspace_id());
    }
    auto uploaded = server.Client()->UploadRobot(kr5->robot().upload());
    ASSERT_TRUE(uploaded.ok()) << uploaded.status();
    robot_id = uploaded->robot_id();
  }
  const fs::path workspaces = dir / "workspaces";
  fs::remove(workspaces / (ids[1] + ".roadmap"));  // as if the build had been cut off
  fs::resize_file(workspaces / (ids[2] + ".workspace"), 10);
  const fs::path robot_file = dir / "robots" / (robot_id + ".robot");
  {
    std::fstream f(robot_file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(robot_file) / 2));
    f.put('\x5a');
  }
  TestServer server(options);
  auto client = server.Client();
  auto listed = client->ListWorkspaces();
  ASSERT_TRUE(listed.ok()) << listed.status();
  ASSERT_EQ(listed->size(), 2u);  // the damaged spec is not listed
  for (const v1::Workspace& w : *listed) {
    EXPECT_TRUE(w.from_disk());
    EXPECT_EQ(w.roadmap_built(), w.workspace_id() == ids[0]) << w.workspace_id();
    EXPECT_EQ(w.obstacle_count(), planar.obstacles_size());
    EXPECT_EQ(w.obstacles_size(), 0);  // listings leave them out
    EXPECT_EQ(w.seed(), w.workspace_id() == ids[0] ? 1u : 2u);
  }
  auto unbuilt = client->GetWorkspace(ids[1]);
  ASSERT_TRUE(unbuilt.ok()) << unbuilt.status();
  EXPECT_FALSE(unbuilt->roadmap_built());
  EXPECT_EQ(unbuilt->roadmap_nodes(), 0);
  auto built = client->GetWorkspace(ids[0]);
  ASSERT_TRUE(built.ok()) << built.status();
  EXPECT_TRUE(built->roadmap_built());
  EXPECT_GT(built->roadmap_nodes(), 0);
  EXPECT_EQ(built->obstacles_size(), planar.obstacles_size());
  EXPECT_EQ(built->joint_limits_size(), planar.joint_limits_size());

  const absl::Status damaged = client->GetWorkspace(ids[2]).status();
  EXPECT_EQ(damaged.code(), absl::StatusCode::kFailedPrecondition) << damaged;
  EXPECT_THAT(std::string(damaged.message()), HasSubstr("workspace_id: the stored workspace"));
  EXPECT_THAT(std::string(damaged.message()), HasSubstr("create it again"));
  const absl::Status empty = client->GetWorkspace("").status();
  EXPECT_EQ(empty.code(), absl::StatusCode::kInvalidArgument) << empty;
  EXPECT_THAT(std::string(empty.message()), HasSubstr("workspace_id: required"));

  v1::SolveJob job = *kr5;
  job.mutable_robot()->set_robot_id(robot_id);
  while (job.tasks_size() > 2) job.mutable_tasks()->RemoveLast();
  const absl::Status robot = client->Solve(job, {}).status();
  EXPECT_EQ(robot.code(), absl::StatusCode::kFailedPrecondition) << robot;
  EXPECT_THAT(std::string(robot.message()),
              HasSubstr("robot.robot_id: the stored robot '" + robot_id));
  EXPECT_THAT(std::string(robot.message()), HasSubstr("upload it again"));
  ASSERT_TRUE(client->UploadRobot(kr5->robot().upload()).ok());
  const absl::Status again = client->Solve(job, {}).status();
  EXPECT_TRUE(again.ok()) << again;
}

TEST(PlannerServiceTest, OverTheMemoryBudgetTheLeastRecentlyUsedIsEvicted) {
  ServiceOptions options;
  options.cache.memory_budget_bytes = 1;  // Nothing stays once it is not in use.
  TestServer server(options);
  auto client = server.Client();
  v1::SolveJob other = PlanarJob();
  other.mutable_obstacles(0)->mutable_box2d()->set_max(0, 1.4);
  auto first = client->Solve(PlanarJob(), {});
  ASSERT_TRUE(first.ok()) << first.status();
  ASSERT_TRUE(client->Solve(other, {}).ok());
  // The cache trims after each solve's result is sent: wait for it.
  absl::StatusOr<v1::ServerInfo> info;
  for (int i = 0; i < 500; ++i) {
    info = client->GetServerInfo();
    if (info.ok() && info->cache().evictions() >= 1 && info->running_solves() == 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(info.ok());
  EXPECT_GE(info->cache().evictions(), 1);
  EXPECT_LE(info->cache().workspaces(), 1);
  // Evicted is forgotten, not broken: it is rebuilt and gives the same tour.
  auto again = client->Solve(PlanarJob(), {});
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_FALSE(again->stats().roadmap_cached());
  EXPECT_DOUBLE_EQ(again->cost(), first->cost());
}

TEST(PlannerServiceTest, UploadedRobotsAreIdempotentAndSolve) {
  TestServer server({});
  auto client = server.Client();
  auto job = api::ReadJobFile((kExamples / "kr5_panel.json").string());
  ASSERT_TRUE(job.ok());
  ASSERT_TRUE(api::InlineJobFiles(*job, kExamples).ok());
  const v1::RobotUpload upload = job->robot().upload();
  EXPECT_GT(upload.meshes_size(), 3);
  auto first = client->UploadRobot(upload);
  auto second = client->UploadRobot(upload);
  ASSERT_TRUE(first.ok()) << first.status();
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(first->robot_id(), second->robot_id());
  EXPECT_THAT(first->description(), HasSubstr("OPW closed form"));
  job->mutable_robot()->set_robot_id(first->robot_id());
  while (job->tasks_size() > 8) job->mutable_tasks()->RemoveLast();
  auto result = client->Solve(*job, {});
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->stops_size(), 8);
  auto info = client->GetServerInfo();
  ASSERT_TRUE(info.ok());
  EXPECT_EQ(info->cache().robots(), 1);
  EXPECT_GE(info->cache().hits(), 1);

  // Errors name the request's own fields; a mesh the upload lacks is a wrong request.
  v1::RobotUpload malformed = upload;
  malformed.set_urdf_xml("<robot");
  const absl::Status bad_xml = client->UploadRobot(malformed).status();
  EXPECT_EQ(bad_xml.code(), absl::StatusCode::kInvalidArgument) << bad_xml;
  EXPECT_THAT(std::string(bad_xml.message()), ::testing::StartsWith("urdf_xml: urdf: malformed"));
  v1::RobotUpload meshless = upload;
  meshless.clear_meshes();
  const absl::Status no_mesh = client->UploadRobot(meshless).status();
  EXPECT_EQ(no_mesh.code(), absl::StatusCode::kInvalidArgument) << no_mesh;
  // The URDF's element that names the mesh is where the request is wrong.
  EXPECT_THAT(std::string(no_mesh.message()),
              ::testing::StartsWith("urdf_xml: link 'base_link': collision[0]: mesh '"));
  EXPECT_THAT(std::string(no_mesh.message()), HasSubstr("not among the uploaded files"));
  v1::SolveJob inline_job = *job;
  *inline_job.mutable_robot()->mutable_upload() = meshless;
  const absl::Status in_job = client->Solve(inline_job, {}).status();
  EXPECT_EQ(in_job.code(), absl::StatusCode::kInvalidArgument) << in_job;
  EXPECT_THAT(std::string(in_job.message()),
              ::testing::StartsWith("robot.upload.urdf_xml: link 'base_link'"));
}

TEST(PlannerServiceTest, HealthIsServing) {
  TestServer server({});
  auto health = server.Client()->Health();
  ASSERT_TRUE(health.ok()) << health.status();
  EXPECT_EQ(*health, "SERVING");
}

// Runs a solve of `job` and returns its status.
absl::Status SolveStatus(TestServer& server, const v1::SolveJob& job,
                         const std::string& token = "") {
  return server.Client(token)->Solve(job, {}, 60).status();
}

struct BadRequest {
  std::string name;
  std::function<v1::SolveJob()> job;
  absl::StatusCode code;
  std::string message;
};

TEST(PlannerServiceTest, BadRequestsGetTheirStatusAndNameTheField) {
  const ScratchDir root;
  fs::copy(kExamples / "robots" / "kr5", root / "kr5", fs::copy_options::recursive);
  ServiceOptions options;
  options.model_root = root.path();
  TestServer server(options);
  const auto with = [](const std::function<void(v1::SolveJob&)>& edit) {
    return [edit] {
      v1::SolveJob job = PlanarJob();
      edit(job);
      return job;
    };
  };
  const auto kr5 = [](const std::function<void(v1::SolveJob&)>& edit) {
    return [edit] {
      auto job = api::ReadJobFile((kExamples / "kr5_panel.json").string());
      job->mutable_robot()->mutable_urdf()->set_path("kr5/kr5.urdf");
      while (job->tasks_size() > 4) job->mutable_tasks()->RemoveLast();
      edit(*job);
      return *job;
    };
  };
  const std::vector<BadRequest> table = {
      {"no tasks", with([](v1::SolveJob& j) { j.clear_tasks(); }),
       absl::StatusCode::kInvalidArgument, "tasks: the job has no tasks"},
      {"NaN position", with([](v1::SolveJob& j) {
         j.mutable_tasks(2)->mutable_pose()->mutable_position()->set_x(std::nan(""));
       }),
       absl::StatusCode::kInvalidArgument, "tasks[2].pose"},
      {"zero quaternion",
       with([](v1::SolveJob& j) { j.mutable_tasks(1)->mutable_pose()->mutable_orientation(); }),
       absl::StatusCode::kInvalidArgument, "tasks[1].pose.orientation: quaternion norm is 0"},
      {"unnormalised quaternion", with([](v1::SolveJob& j) {
         j.mutable_tasks(1)->mutable_pose()->mutable_orientation()->set_w(2.0);
       }),
       absl::StatusCode::kInvalidArgument, "tasks[1].pose.orientation: quaternion norm is 2"},
      {"duplicate ids", with([](v1::SolveJob& j) { j.mutable_tasks(1)->set_id("0"); }),
       absl::StatusCode::kInvalidArgument, "duplicate"},
      {"lower > upper", with([](v1::SolveJob& j) {
         j.mutable_joint_limits(1)->set_lower(1);
         j.mutable_joint_limits(1)->set_upper(0);
       }),
       absl::StatusCode::kInvalidArgument, "joint_limits[1]: lower 1 > upper 0"},
      {"home outside the limits", with([](v1::SolveJob& j) {
         j.add_home(9.0);
         j.add_home(0.0);
       }),
       absl::StatusCode::kInvalidArgument, "home"},
      {"unknown workspace", with([](v1::SolveJob& j) {
         j.clear_robot();
         j.clear_obstacles();
         j.clear_joint_limits();
         j.set_workspace_id("0123456789abcdef0123456789abcdef");
       }),
       absl::StatusCode::kNotFound, "workspace_id: no workspace '0123456789abcdef"},
      {"unknown robot", with([](v1::SolveJob& j) {
         j.mutable_robot()->set_robot_id("fedcba9876543210fedcba9876543210");
       }),
       absl::StatusCode::kNotFound, "robot.robot_id: no robot 'fedcba98"},
      {"no robot id", with([](v1::SolveJob& j) { j.mutable_robot()->set_robot_id("nope"); }),
       absl::StatusCode::kInvalidArgument,
       "robot.robot_id: 'nope' is not a robot id (32 hex digits)"},
      {"no workspace id", with([](v1::SolveJob& j) {
         j.clear_robot();
         j.clear_obstacles();
         j.clear_joint_limits();
         j.set_workspace_id("../x");
       }),
       absl::StatusCode::kInvalidArgument, "workspace_id: '../x' is not a workspace id"},
      {"no robot", with([](v1::SolveJob& j) { j.clear_robot(); }),
       absl::StatusCode::kInvalidArgument, "robot: no robot model"},
      {"malformed URDF",
       with([](v1::SolveJob& j) { j.mutable_robot()->mutable_upload()->set_urdf_xml("<robot"); }),
       absl::StatusCode::kInvalidArgument, "robot.upload.urdf_xml: urdf: malformed"},
      {"URDF path with ..",
       kr5([](v1::SolveJob& j) { j.mutable_robot()->mutable_urdf()->set_path("../kr5.urdf"); }),
       absl::StatusCode::kInvalidArgument,
       "robot.urdf.path: '../kr5.urdf' is outside the model root"},
      {"absolute URDF path",
       kr5([](v1::SolveJob& j) { j.mutable_robot()->mutable_urdf()->set_path("/etc/passwd"); }),
       absl::StatusCode::kInvalidArgument, "is outside the model root"},
      {"missing URDF",
       kr5([](v1::SolveJob& j) { j.mutable_robot()->mutable_urdf()->set_path("kr5/x.urdf"); }),
       absl::StatusCode::kNotFound, "robot.urdf"},
      {"scene path with ..", kr5([](v1::SolveJob& j) { j.set_scene_path("../../scene.yaml"); }),
       absl::StatusCode::kInvalidArgument,
       "scene_path: '../../scene.yaml' is outside the model root"},
      {"mesh path with .. in an upload", with([](v1::SolveJob& j) {
         v1::RobotUpload* u = j.mutable_robot()->mutable_upload();
         u->set_urdf_xml(
             "<robot name='r'><link name='a'><collision><geometry><mesh "
             "filename='package://r/../../x.stl'/></geometry></collision></link>"
             "<link name='tool0'/><joint name='j' type='revolute'><parent link='a'/>"
             "<child link='tool0'/><axis xyz='0 0 1'/>"
             "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>");
       }),
       absl::StatusCode::kInvalidArgument, "link 'a'"},
      {"bad option", with([](v1::SolveJob& j) { j.mutable_options()->set_resolution(-1); }),
       absl::StatusCode::kInvalidArgument, "options.resolution"},
  };
  for (const BadRequest& bad : table) {
    const absl::Status status = SolveStatus(server, bad.job());
    EXPECT_EQ(status.code(), bad.code) << bad.name << ": " << status;
    EXPECT_THAT(std::string(status.message()), HasSubstr(bad.message)) << bad.name;
  }
  // The server still serves.
  EXPECT_TRUE(SolveStatus(server, PlanarJob()).ok());
}

// A Solve stream held open for updates: writes the job and a start, and reads events.
class UpdatableStream {
 public:
  UpdatableStream(client::PlannerClient& client, const v1::SolveJob& job, double timeout_s = 120)
      : context_(client.NewContext(timeout_s)), stream_(client.stub().Solve(context_.get())) {
    v1::SolveRequest request;
    *request.mutable_job() = job;
    EXPECT_TRUE(stream_->Write(request));
    request.Clear();
    request.mutable_start();
    EXPECT_TRUE(stream_->Write(request));
  }

  bool Write(const v1::SolveRequest& request) { return stream_->Write(request); }

  /// Reads events until one `done` accepts; false when the stream ends first.
  bool ReadUntil(const std::function<bool(const v1::SolveEvent&)>& done) {
    v1::SolveEvent event;
    while (stream_->Read(&event)) {
      events_.push_back(event);
      if (done(event)) return true;
    }
    return false;
  }

  /// Half-closes, reads what is left and returns how the call ended.
  grpc::Status Close() {
    stream_->WritesDone();
    ReadUntil([](const v1::SolveEvent&) { return false; });
    return stream_->Finish();
  }

  /// Reads to the end without half-closing (the server ends the call).
  grpc::Status Drain() {
    ReadUntil([](const v1::SolveEvent&) { return false; });
    return stream_->Finish();
  }

  const std::vector<v1::SolveEvent>& events() const { return events_; }

 private:
  std::unique_ptr<grpc::ClientContext> context_;
  std::unique_ptr<grpc::ClientReaderWriter<v1::SolveRequest, v1::SolveEvent>> stream_;
  std::vector<v1::SolveEvent> events_;
};

bool IsResult(const v1::SolveEvent& e) { return e.has_result(); }

v1::SolveRequest RemoveTask(const std::string& id) {
  v1::SolveRequest request;
  request.mutable_update()->add_remove(id);
  return request;
}

// With one slot, a stream that has its result and stays open for updates holds none: another
// client's solve runs meanwhile, and an update on the open stream takes a slot again.
TEST(PlannerServiceTest, AStreamIdleBetweenUpdatesHoldsNoSlot) {
  ServiceOptions options;
  options.max_concurrent = 1;
  options.max_queue = 4;
  TestServer server(options);
  auto client = server.Client();
  UpdatableStream open(*client, PlanarJob());
  ASSERT_TRUE(open.ReadUntil(IsResult));
  EXPECT_EQ(server.service().admission().running(), 0);

  auto other = server.Client()->Solve(PlanarJob(), {}, 30);
  ASSERT_TRUE(other.ok()) << other.status();

  ASSERT_TRUE(open.Write(RemoveTask("0")));
  ASSERT_TRUE(open.ReadUntil(IsResult));
  EXPECT_EQ(open.events().back().result().revision(), 2);
  EXPECT_THAT(StopIds(open.events().back().result()), Not(::testing::Contains("0")));
  const grpc::Status closed = open.Close();
  EXPECT_TRUE(closed.ok()) << closed.error_message();
}

// An update's tour is the one a fresh solve of the updated job gives (never worse for the
// history behind it): here after removing a task, and after adding it back (at the end).
TEST(PlannerServiceTest, AnUpdateGivesTheTourAFreshSolveOfItsJobGives) {
  TestServer server({});
  auto client = server.Client();
  UpdatableStream open(*client, PlanarJob());
  ASSERT_TRUE(open.ReadUntil(IsResult));
  v1::SolveJob job = PlanarJob();
  const v1::Task removed = job.tasks(0);
  job.mutable_tasks()->erase(job.mutable_tasks()->begin());
  v1::SolveRequest add_back;
  *add_back.mutable_update()->add_add() = removed;
  for (const v1::SolveRequest& update : {RemoveTask(removed.id()), add_back}) {
    if (update.update().add_size() > 0) *job.add_tasks() = removed;
    ASSERT_TRUE(open.Write(update));
    ASSERT_TRUE(open.ReadUntil(IsResult));
    const v1::SolveResult& updated = open.events().back().result();
    auto fresh = client->Solve(job, {});
    ASSERT_TRUE(fresh.ok()) << fresh.status();
    EXPECT_DOUBLE_EQ(updated.cost(), fresh->cost()) << "revision " << updated.revision();
    EXPECT_EQ(StopIds(updated), StopIds(*fresh)) << "revision " << updated.revision();
  }
  const grpc::Status closed = open.Close();
  EXPECT_TRUE(closed.ok()) << closed.error_message();
}

// A solve that must wait is told so at once, with its place in the queue; `started` (with
// the workspace) follows when it gets a slot.
TEST(PlannerServiceTest, AQueuedSolveIsAcceptedAtOnceWithItsPlace) {
  ServiceOptions options;
  options.max_concurrent = 1;
  TestServer server(options);
  Admission& admission = server.service().admission();
  ASSERT_TRUE(admission.Acquire([] { return false; }).ok());  // the one slot, taken

  auto client = server.Client();
  UpdatableStream queued(*client, PlanarJob());
  ASSERT_TRUE(queued.ReadUntil([](const v1::SolveEvent& e) { return e.has_accepted(); }));
  ASSERT_EQ(queued.events().size(), 1u);
  EXPECT_EQ(queued.events()[0].accepted().queue_position(), 1);
  EXPECT_FALSE(queued.events()[0].accepted().job_id().empty());
  EXPECT_EQ(admission.queued(), 1);

  admission.Release();
  ASSERT_TRUE(queued.ReadUntil([](const v1::SolveEvent& e) { return e.has_started(); }));
  EXPECT_FALSE(queued.events().back().started().workspace_id().empty());
  EXPECT_GT(queued.events().back().started().queued_seconds(), 0.0);
  ASSERT_TRUE(queued.ReadUntil(IsResult));

  // An update that must wait says so as progress, stage "queued".
  ASSERT_TRUE(admission.Acquire([] { return false; }).ok());
  ASSERT_TRUE(queued.Write(RemoveTask("0")));
  ASSERT_TRUE(queued.ReadUntil([](const v1::SolveEvent& e) { return e.has_progress(); }));
  EXPECT_EQ(queued.events().back().progress().stage(), "queued");
  EXPECT_THAT(queued.events().back().progress().message(), HasSubstr("place 1"));
  admission.Release();
  ASSERT_TRUE(queued.ReadUntil(IsResult));
  EXPECT_EQ(queued.events().back().result().revision(), 2);
  EXPECT_TRUE(queued.Close().ok());
}

// A bad update is rejected by an event naming the field; the stream stays open, the job as
// it was, and the next good update re-solves.
TEST(PlannerServiceTest, ABadUpdateIsRejectedAndTheStreamGoesOn) {
  TestServer server({});
  auto client = server.Client();
  const v1::SolveJob planar = PlanarJob();
  UpdatableStream open(*client, planar);
  ASSERT_TRUE(open.ReadUntil(IsResult));

  v1::SolveRequest duplicate;
  *duplicate.mutable_update()->add_add() = planar.tasks(1);
  v1::SolveRequest remove_all;
  for (const v1::Task& t : planar.tasks()) remove_all.mutable_update()->add_remove(t.id());
  v1::SolveRequest bad_pose;
  v1::Task* nan = bad_pose.mutable_update()->add_add();
  nan->set_id("nan");
  nan->mutable_pose()->mutable_position()->set_x(std::nan(""));
  bad_pose.mutable_update()->add_remove("0");  // not applied: the update is all or nothing
  const std::vector<std::pair<v1::SolveRequest, std::string>> bad = {
      {duplicate, "update.add[0].id: duplicate id '1'"},
      {remove_all, "update.remove: it would remove every task"},
      {RemoveTask("no-such-task"), "update.remove[0]: no task 'no-such-task'"},
      {bad_pose, "update.add[0].pose.position.x"},
  };
  for (size_t i = 0; i < bad.size(); ++i) {
    ASSERT_TRUE(open.Write(bad[i].first));
    ASSERT_TRUE(open.ReadUntil([](const v1::SolveEvent& e) { return e.has_update_rejected(); }));
    const v1::UpdateRejected& rejected = open.events().back().update_rejected();
    EXPECT_EQ(rejected.update(), static_cast<int>(i) + 1);
    EXPECT_THAT(rejected.message(), HasSubstr(bad[i].second));
  }
  ASSERT_TRUE(open.Write(RemoveTask("0")));
  ASSERT_TRUE(open.ReadUntil(IsResult));
  const v1::SolveResult& second = open.events().back().result();
  EXPECT_EQ(second.revision(), 2);
  EXPECT_EQ(second.stops_size() + second.unreachable_size(), planar.tasks_size() - 1);
  EXPECT_THAT(TaskIds(second), Not(::testing::Contains("0")));
  EXPECT_THAT(TaskIds(second), ::testing::Contains("1"));
  EXPECT_TRUE(open.Close().ok());
}

// A stream idle past the limit is ended naming it: before its job starts, and after its
// result; a solve running is not idle.
TEST(PlannerServiceTest, AnIdleStreamIsEndedNamingTheLimit) {
  ServiceOptions options;
  // Long enough that the job and its start, written one after the other, always come within
  // it, under ThreadSanitizer on a loaded machine too (at 0.3 s they once did not).
  options.idle_stream_seconds = 2.0;
  TestServer server(options);
  auto client = server.Client();
  {
    auto context = client->NewContext(30);
    auto stream = client->stub().Solve(context.get());
    v1::SolveEvent event;
    EXPECT_FALSE(stream->Read(&event));
    const grpc::Status status = stream->Finish();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
    EXPECT_THAT(status.error_message(), HasSubstr("before its solve started (--idle-stream-s)"));
  }
  // A running solve is not idle: this cold one may take longer than the limit.
  UpdatableStream open(*client, PlanarJob());
  ASSERT_TRUE(open.ReadUntil(IsResult));
  const grpc::Status status = open.Drain();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_THAT(status.error_message(), HasSubstr("after its last result (--idle-stream-s)"));
}

TEST(PlannerServiceTest, StreamsBeyondTheBoundsAreRefusedNamingThem) {
  ServiceOptions options;
  options.max_streams_per_client = 1;
  TestServer server(options);
  auto client = server.Client();
  auto context = client->NewContext(30);
  auto held = client->stub().Solve(context.get());  // open, nothing sent
  // The server registers a stream when its call arrives: the first try may come before.
  absl::Status second;
  for (int attempt = 0; attempt < 20 && second.ok(); ++attempt) {
    second = server.Client()->Solve(PlanarJob(), {}, 30).status();
  }
  EXPECT_EQ(second.code(), absl::StatusCode::kResourceExhausted) << second;
  EXPECT_THAT(std::string(second.message()), HasSubstr("(--max-streams-per-client)"));
  context->TryCancel();
  held->Finish();
}

TEST(PlannerServiceTest, BadStreamsGetTheirStatus) {
  TestServer server({});
  auto client = server.Client();
  std::vector<v1::SolveEvent> events;
  const auto run = [&](const std::vector<v1::SolveRequest>& requests) {
    auto context = client->NewContext(30);
    auto stream = client->stub().Solve(context.get());
    for (const auto& r : requests) stream->Write(r);
    stream->WritesDone();
    events.clear();
    v1::SolveEvent event;
    while (stream->Read(&event)) events.push_back(event);
    return stream->Finish();
  };
  v1::SolveRequest job;
  *job.mutable_job() = PlanarJob();
  v1::SolveRequest batch;
  *batch.mutable_tasks()->add_tasks() = PlanarJob().tasks(0);
  v1::SolveRequest remove_unknown;
  remove_unknown.mutable_update()->add_remove("no-such-task");
  v1::SolveRequest empty;

  grpc::Status s = run({});
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("ended before the job"));
  s = run({batch});
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("first message must carry the job"));
  s = run({job, job});
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("the job came twice"));
  s = run({job, empty});
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  // A bad update is rejected by an event; the job solves as it was.
  s = run({job, remove_unknown});
  EXPECT_TRUE(s.ok()) << s.error_message();
  const auto rejected = std::find_if(events.begin(), events.end(),
                                     [](const auto& e) { return e.has_update_rejected(); });
  ASSERT_NE(rejected, events.end());
  EXPECT_EQ(rejected->update_rejected().update(), 1);
  EXPECT_THAT(rejected->update_rejected().message(),
              HasSubstr("update.remove[0]: no task 'no-such-task'"));
  EXPECT_TRUE(events.back().has_result());
  EXPECT_EQ(static_cast<int>(TaskIds(events.back().result()).size()), PlanarJob().tasks_size());

  // 100,001 tasks, streamed in batches: refused as too many, not as too large a message.
  v1::SolveJob huge = PlanarJob();
  while (huge.tasks_size() <= kMaxTasks) *huge.add_tasks() = huge.tasks(0);
  const absl::Status too_many = client->Solve(huge, {}, 60, 5000).status();
  EXPECT_EQ(too_many.code(), absl::StatusCode::kResourceExhausted) << too_many;
  EXPECT_THAT(std::string(too_many.message()),
              HasSubstr("tasks: more than 100000 tasks, at most 100000 per job"));
}

TEST(PlannerServiceTest, ATokenIsRequiredWhenSet) {
  ServiceOptions options;
  options.auth_token = "s3cret";
  TestServer server(options);
  absl::Status none = SolveStatus(server, PlanarJob());
  EXPECT_EQ(none.code(), absl::StatusCode::kUnauthenticated);
  EXPECT_THAT(std::string(none.message()), HasSubstr("a bearer token is required"));
  EXPECT_EQ(SolveStatus(server, PlanarJob(), "wrong").code(), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(server.Client()->ListWorkspaces().status().code(), absl::StatusCode::kUnauthenticated);
  EXPECT_TRUE(SolveStatus(server, PlanarJob(), "s3cret").ok());
  // Health needs no token: probes carry none.
  EXPECT_EQ(*server.Client()->Health(), "SERVING");
}

}  // namespace
}  // namespace taskseq::server
