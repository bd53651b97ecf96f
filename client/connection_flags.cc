#include "client/connection_flags.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"

namespace taskseq::client {

void AddConnectionFlags(CLI::App& cmd, ConnectionFlags& flags) {
  cmd.add_option("--server", flags.server,
                 "HOST:PORT of a taskseq-server (default: the service in this process)");
  cmd.add_option("--token-file", flags.token_file,
                 "Bearer token for the server (default: $TASKSEQ_TOKEN)");
  cmd.add_option("--tls-ca", flags.tls_ca, "PEM of the CA to trust: use TLS");
  cmd.add_option("--cache-dir", flags.cache_dir,
                 "In-process cache folder (default ~/.cache/taskseq; 'none': memory only)");
  cmd.add_option("--max-job-memory-mb", flags.max_job_memory_mb,
                 "In-process: estimated memory a job may use (0: no limit)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--max-job-s", flags.max_job_s, "In-process: seconds a job may run (0: no limit)")
      ->check(CLI::NonNegativeNumber);
}

absl::StatusOr<ServiceHandle> Connect(const ConnectionFlags& flags) {
  ServiceHandle handle;
  if (flags.server.empty()) {
    LocalOptions options;
    options.cache_dir = flags.cache_dir == "none" ? std::filesystem::path()
                        : flags.cache_dir.empty() ? DefaultCacheDir()
                                                  : std::filesystem::path(flags.cache_dir);
    options.max_job_memory_bytes = flags.max_job_memory_mb * 1048576.0;
    options.max_job_seconds = flags.max_job_s;
    handle.local = std::make_unique<LocalPlanner>(options);
    handle.client = std::make_unique<PlannerClient>(handle.local->channel());
    return handle;
  }
  std::string token;
  if (!flags.token_file.empty()) {
    std::ifstream in(flags.token_file);
    if (!in) {
      return absl::NotFoundError(absl::StrCat("--token-file ", flags.token_file, ": cannot read"));
    }
    std::getline(in, token);
  } else if (const char* env = std::getenv("TASKSEQ_TOKEN"); env != nullptr) {
    token = env;
  }
  // As the server reads its token: whitespace around it is not part of it.
  token = std::string(absl::StripAsciiWhitespace(token));
  auto channel = MakeChannel({flags.server, token, flags.tls_ca});
  if (!channel.ok()) return channel.status();
  handle.client = std::make_unique<PlannerClient>(*std::move(channel), token);
  return handle;
}

int ExitCodeOf(const absl::Status& status) {
  switch (status.code()) {
    case absl::StatusCode::kInvalidArgument:
    case absl::StatusCode::kNotFound:
    case absl::StatusCode::kResourceExhausted:
    case absl::StatusCode::kOutOfRange:
    case absl::StatusCode::kUnauthenticated:
    case absl::StatusCode::kPermissionDenied:
      return 2;
    default:
      return 1;
  }
}

}  // namespace taskseq::client
