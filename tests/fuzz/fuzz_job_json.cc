// libFuzzer target: a job file's JSON, through everything the service does to a job before it
// needs a robot: parsing, tasks, options, the workspace it names.
#include <cstddef>
#include <cstdint>
#include <string>

#include "api/job_files.h"
#include "api/workspace_spec.h"
#include "server/job.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string json(reinterpret_cast<const char*>(data), size);
  auto job = taskseq::api::ParseJobJson(json);
  if (!job.ok()) return 0;
  (void)taskseq::server::ToTasks(job->tasks(), "tasks");
  (void)taskseq::server::ToOptions(job->options());
  (void)taskseq::api::WorkspaceSpecOf(*job);
  return 0;
}
