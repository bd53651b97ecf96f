#include "client/service_commands.h"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "absl/strings/str_cat.h"
#include "api/field_paths.h"
#include "api/job_files.h"
#include "api/workspace_spec.h"
#include "client/connection_flags.h"

namespace taskseq::client {

namespace {

int Fail(const char* command, const absl::Status& status) {
  std::fprintf(stderr, "taskseq %s: %s\n", command, std::string(status.message()).c_str());
  return ExitCodeOf(status);
}

void PrintWorkspace(const v1::Workspace& w) {
  if (w.roadmap_nodes() == 0) {  // not read into memory: what the listing knows of it
    std::printf("%s  %d obstacles  seed %llu  roadmap %s%s\n", w.workspace_id().c_str(),
                w.obstacle_count(), static_cast<unsigned long long>(w.seed()),
                w.roadmap_built() ? "stored, not read yet" : "not built (a solve builds it)",
                w.from_disk() ? "  (cache directory)" : "");
    return;
  }
  std::printf("%s  %d joints  %d nodes  %d edges (%d checked)  %.1f MiB  built in %.2f s%s\n",
              w.workspace_id().c_str(), w.dof(), w.roadmap_nodes(), w.roadmap_edges(),
              w.edges_checked(), static_cast<double>(w.memory_bytes()) / 1048576.0,
              w.build_seconds(), w.from_disk() ? "  (cache directory)" : "");
}

struct WorkspaceArgs {
  std::string job;
  std::string id;
  ConnectionFlags connection;
};

int CreateWorkspace(const WorkspaceArgs& args) {
  auto proto = api::ReadJobFile(args.job);
  if (!proto.ok()) return Fail("workspace create", proto.status());
  v1::SolveJob job = *proto;
  if (auto read = api::InlineJobFiles(job, std::filesystem::path(args.job).parent_path());
      !read.ok()) {
    return Fail("workspace create", read);
  }
  auto service = Connect(args.connection);
  if (!service.ok()) return Fail("workspace create", service.status());
  auto workspace = service->client->CreateWorkspace(api::WorkspaceSpecOf(job));
  if (!workspace.ok()) {
    return Fail("workspace create", proto->robot().has_urdf()
                                        ? api::AsUrdfRobotError(workspace.status())
                                        : workspace.status());
  }
  PrintWorkspace(*workspace);
  return 0;
}

int ListWorkspaces(const WorkspaceArgs& args) {
  auto service = Connect(args.connection);
  if (!service.ok()) return Fail("workspace list", service.status());
  auto list = service->client->ListWorkspaces();
  if (!list.ok()) return Fail("workspace list", list.status());
  for (const v1::Workspace& w : *list) PrintWorkspace(w);
  return 0;
}

int DeleteWorkspace(const WorkspaceArgs& args) {
  auto service = Connect(args.connection);
  if (!service.ok()) return Fail("workspace delete", service.status());
  const absl::Status deleted = service->client->DeleteWorkspace(args.id);
  if (!deleted.ok()) return Fail("workspace delete", deleted);
  std::printf("deleted %s\n", args.id.c_str());
  return 0;
}

int Health(const ConnectionFlags& flags) {
  auto service = Connect(flags);
  if (!service.ok()) return Fail("health", service.status());
  auto status = service->client->Health();
  if (!status.ok()) return Fail("health", status.status());
  std::printf("%s\n", status->c_str());
  return *status == "SERVING" ? 0 : 1;
}

int Info(const ConnectionFlags& flags) {
  auto service = Connect(flags);
  if (!service.ok()) return Fail("info", service.status());
  auto info = service->client->GetServerInfo();
  if (!info.ok()) return Fail("info", info.status());
  const v1::CacheInfo& c = info->cache();
  std::printf("taskseq %s\n", info->version().c_str());
  std::printf("solves: %d running, %d queued (at most %d and %d), %ld completed\n",
              info->running_solves(), info->queued_solves(), info->max_concurrent(),
              info->max_queue(), static_cast<long>(info->solves_completed()));
  std::printf(
      "cache: %d robots, %d workspaces, %.1f of %.1f MiB; %ld hits, %ld misses, "
      "%ld from disk, %ld evicted\n",
      c.robots(), c.workspaces(), static_cast<double>(c.memory_bytes()) / 1048576.0,
      static_cast<double>(c.memory_budget_bytes()) / 1048576.0, static_cast<long>(c.hits()),
      static_cast<long>(c.misses()), static_cast<long>(c.disk_loads()),
      static_cast<long>(c.evictions()));
  return 0;
}

}  // namespace

void AddServiceCommands(CLI::App& app, int& exit_code) {
  CLI::App* workspace = app.add_subcommand("workspace", "Workspaces: a robot, obstacles, roadmap");
  workspace->require_subcommand(1);
  auto create = std::make_shared<WorkspaceArgs>();
  CLI::App* c = workspace->add_subcommand("create", "Build the workspace of a job file");
  c->add_option("job", create->job, "Job file (its robot, obstacles, limits, roadmap)")->required();
  AddConnectionFlags(*c, create->connection);
  c->callback([create, &exit_code] { exit_code = CreateWorkspace(*create); });
  auto list = std::make_shared<WorkspaceArgs>();
  CLI::App* l = workspace->add_subcommand("list", "List workspaces");
  AddConnectionFlags(*l, list->connection);
  l->callback([list, &exit_code] { exit_code = ListWorkspaces(*list); });
  auto del = std::make_shared<WorkspaceArgs>();
  CLI::App* d = workspace->add_subcommand("delete", "Delete a workspace");
  d->add_option("id", del->id, "Workspace id")->required();
  AddConnectionFlags(*d, del->connection);
  d->callback([del, &exit_code] { exit_code = DeleteWorkspace(*del); });

  auto health = std::make_shared<ConnectionFlags>();
  CLI::App* h = app.add_subcommand("health", "gRPC health of a server (exit 0 when serving)");
  AddConnectionFlags(*h, *health);
  h->callback([health, &exit_code] { exit_code = Health(*health); });
  auto info = std::make_shared<ConnectionFlags>();
  CLI::App* i = app.add_subcommand("info", "Server version, caches and solves");
  AddConnectionFlags(*i, *info);
  i->callback([info, &exit_code] { exit_code = Info(*info); });
}

}  // namespace taskseq::client
