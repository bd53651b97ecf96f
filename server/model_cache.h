#pragma once

/// @file
/// The server's caches of robots and workspaces. A robot is a checked URDF model; a
/// workspace is a robot among obstacles, with its joint limits, its robot cell and its
/// roadmap. Both are named by content hashes, kept in memory under a budget with LRU
/// eviction, and written to a cache directory (atomically, with checksums) so that a restart,
/// or another replica given the same directory, finds them again. A cache file that is
/// corrupt or truncated is ignored and rebuilt.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

#include "core/common/progress.h"
#include "core/common/termination.h"
#include "core/roadmap/roadmap.h"
#include "core/sequencing/leg_cache.h"
#include "core/sequencing/problem.h"
#include "server/robot_loading.h"
#include "taskseq/v1/planner_service.pb.h"

namespace taskseq::server {

/// A robot in its cell, with the roadmap its solves share.
class Workspace {
 public:
  /// The content hash of the spec.
  const std::string& id() const { return id_; }
  /// What it was made from; the robot is named by robot_id (or is planar).
  const v1::CreateWorkspaceRequest& spec() const { return spec_; }
  const sequencing::RobotCell& cell() const { return *cell_; }
  /// The roadmap, or null until ModelCache::EnsureRoadmap has built or loaded it.
  const roadmap::Roadmap* roadmap() const { return ready_.load() ? roadmap_.get() : nullptr; }
  /// Legs earlier solves here estimated and refined (memory only).
  sequencing::LegCache& legs() const { return legs_; }
  /// Memory held [bytes] (roadmap and legs; the robot's meshes count with the robot).
  size_t memory_bytes() const;
  /// Its description in the API; its obstacles and scene only `with_obstacles`.
  v1::Workspace Describe(bool with_obstacles = false) const;

 private:
  friend class ModelCache;
  std::string id_;
  v1::CreateWorkspaceRequest spec_;
  std::shared_ptr<const LoadedRobot> robot_;
  std::unique_ptr<sequencing::RobotCell> cell_;
  mutable sequencing::LegCache legs_;
  roadmap::RoadmapOptions roadmap_options_;
  std::mutex build_mutex_;
  std::unique_ptr<roadmap::Roadmap> roadmap_;
  std::atomic<bool> ready_{false};
  std::atomic<double> build_seconds_{0.0};
  std::atomic<bool> from_disk_{false};
  bool persisted_ = false;  // written to the cache directory
  int persisted_verdicts_ = 0;
};

/// Counts of cache use.
struct CacheCounts {
  long hits = 0;        ///< Robots and workspaces found in memory.
  long misses = 0;      ///< Built anew.
  long disk_loads = 0;  ///< Read back from the cache directory.
  long evictions = 0;
};

/// Thread-safe.
class ModelCache {
 public:
  struct Options {
    std::filesystem::path dir;  ///< Empty: memory only.
    size_t memory_budget_bytes = size_t{4} << 30;
    /// A roadmap whose build is estimated to need more [bytes] is refused
    /// (ResourceExhausted) rather than built. 0: no limit.
    double max_build_bytes = 0.0;
    /// Read COLLADA collision meshes in uploads (model::UrdfOptions::read_collada).
    bool read_collada = false;
  };

  explicit ModelCache(Options options);
  ~ModelCache();

  /// Checks and stores a robot; returns its id (the content hash of the upload). Errors
  /// name the upload's fields as sent in `robot_field` (api::RobotUploadField).
  absl::StatusOr<std::string> PutRobot(const v1::RobotUpload& upload,
                                       const std::string& robot_field = "");

  /// A stored robot (from memory or the cache directory): InvalidArgument for what is no id,
  /// NotFound for an unknown one, FailedPrecondition when its stored file is damaged.
  absl::StatusOr<std::shared_ptr<const LoadedRobot>> GetRobot(const std::string& id);

  /// The workspace of `spec` (robot as planar, upload or robot_id), made if new. Its
  /// roadmap is not built yet.
  /// An inline robot's errors name its fields as sent in `robot_field`.
  absl::StatusOr<std::shared_ptr<Workspace>> OpenWorkspace(
      const v1::CreateWorkspaceRequest& spec, const std::string& robot_field = "robot.upload");

  /// A workspace by id, from memory or the cache directory: InvalidArgument for what is no
  /// id, NotFound for an unknown one, FailedPrecondition for one whose stored spec is
  /// damaged (or whose robot's is: it must be created, or uploaded, again).
  absl::StatusOr<std::shared_ptr<Workspace>> FindWorkspace(const std::string& id);

  /// Reads the workspace's roadmap from the cache directory if it is stored there and not
  /// yet in memory; never builds one.
  void LoadStoredRoadmap(Workspace& workspace);

  /// Builds the workspace's roadmap, or reads it from the cache directory, once; concurrent
  /// callers wait for the first. `from_cache` tells whether it existed before this call.
  /// A build that `stop` interrupts is discarded (Cancelled / DeadlineExceeded).
  absl::Status EnsureRoadmap(Workspace& workspace, const common::Termination& stop,
                             const common::ProgressSink& progress, bool* from_cache = nullptr);

  /// Forgets a workspace, in memory and on disk. NotFound for an unknown id.
  absl::Status DeleteWorkspace(const std::string& id);

  /// Workspaces in memory, then those only on disk (by id) whose spec reads back.
  std::vector<v1::Workspace> ListWorkspaces();

  /// Writes roadmaps whose edge verdicts grew since they were last written.
  void Persist();

  /// Evicts least recently used robots and workspaces not in use while over the budget
  /// (solves call it when they end, as their legs and verdicts grow the cache).
  void Trim();

  /// Sizes and counts.
  v1::CacheInfo Info() const;

 private:
  struct RobotSlot {
    std::mutex mutex;
    std::shared_ptr<const LoadedRobot> robot;
    size_t bytes = 0;
  };
  struct WorkspaceSlot {
    std::mutex mutex;
    std::shared_ptr<Workspace> workspace;
  };

  std::filesystem::path RobotPath(const std::string& id) const;
  std::filesystem::path SpecPath(const std::string& id) const;
  std::filesystem::path RoadmapPath(const std::string& id) const;
  absl::StatusOr<std::shared_ptr<Workspace>> MakeWorkspace(const std::string& id,
                                                           v1::CreateWorkspaceRequest spec);
  void PersistRoadmap(Workspace& workspace);
  // A stored workspace spec, checked against its id.
  absl::StatusOr<v1::CreateWorkspaceRequest> ReadSpec(const std::string& id) const;
  // Reads a stored roadmap (workspace.build_mutex_ held); true when the roadmap is ready.
  bool LoadStoredRoadmapLocked(Workspace& workspace);
  void Touch(const std::string& key);

  const Options options_;
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<RobotSlot>> robots_;
  std::map<std::string, std::shared_ptr<WorkspaceSlot>> workspaces_;
  std::list<std::string> lru_;  // "r:<id>" / "w:<id>", most recent first
  CacheCounts counts_;
};

}  // namespace taskseq::server
