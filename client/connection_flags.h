#pragma once

/// @file
/// The flags every service command shares (--server, --token-file, --tls-ca, --cache-dir, and
/// the in-process service's per-job limits),
/// and the client they give: a remote server's, or the service in this process.

#include <memory>
#include <string>

#include <CLI/CLI.hpp>
#include "absl/status/statusor.h"

#include "client/local_planner.h"
#include "client/planner_client.h"

namespace taskseq::client {

/// Parsed connection flags.
struct ConnectionFlags {
  std::string server;      ///< HOST:PORT; empty: in-process.
  std::string token_file;  ///< Default: $TASKSEQ_TOKEN.
  std::string tls_ca;
  std::string cache_dir;  ///< In-process cache; default DefaultCacheDir(); "none": memory.
  double max_job_memory_mb = 4096;  ///< In-process: estimated memory a job may use; 0: any.
  double max_job_s = 0;             ///< In-process: seconds a job may run; 0: no limit.
};

/// Adds the flags to `cmd`.
void AddConnectionFlags(CLI::App& cmd, ConnectionFlags& flags);

/// A client and, when in-process, the service it talks to.
struct ServiceHandle {
  std::unique_ptr<LocalPlanner> local;
  std::unique_ptr<PlannerClient> client;
};

/// Connects as the flags say. `model_root`: what an in-process service may read.
absl::StatusOr<ServiceHandle> Connect(const ConnectionFlags& flags);

/// The CLI's exit code for a failed call: 2 for bad input, 1 for the rest.
int ExitCodeOf(const absl::Status& status);

}  // namespace taskseq::client
