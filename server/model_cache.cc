#include "server/model_cache.h"

#include <algorithm>
#include <chrono>
#include <set>
#include <utility>

#include <spdlog/spdlog.h>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/common/memory_budget.h"
#include "core/common/random.h"
#include "core/common/status_macros.h"
#include "core/common/stop_status.h"
#include "server/cell_assembly.h"
#include "server/content_hash.h"
#include "server/disk_cache.h"
#include "server/job.h"

namespace taskseq::server {

namespace {

// A model's memory, roughly: meshes dominate (vertices, triangles and their BVH).
size_t RobotBytes(const LoadedRobot& robot) {
  return (size_t{64} << 10) + static_cast<size_t>(robot.model.num_triangles) * 200;
}

bool ValidId(const std::string& id) {
  return id.size() == 32 && std::all_of(id.begin(), id.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

// Why `id`, given as `field`, names no stored `what`: InvalidArgument when it is no id at
// all (the request is wrong), NotFound when it is one this cache does not hold.
absl::Status NoSuch(const char* field, const char* what, const std::string& id) {
  if (id.empty()) return absl::InvalidArgumentError(absl::StrCat(field, ": required"));
  if (!ValidId(id)) {
    constexpr size_t kShown = 64;
    return absl::InvalidArgumentError(absl::StrCat(field, ": '", id.substr(0, kShown),
                                                   id.size() > kShown ? "..." : "", "' is not a ",
                                                   what, " id (32 hex digits)"));
  }
  return absl::NotFoundError(absl::StrCat(field, ": no ", what, " '", id, "'"));
}

// A stored file that is there but cannot be used: the client must send it again.
absl::Status Damaged(const char* field, const char* what, const std::string& id,
                     const std::string& why, const char* remedy) {
  return absl::FailedPreconditionError(absl::StrCat(field, ": the stored ", what, " '", id,
                                                    "' cannot be read (", why, "); ", remedy));
}

// What a workspace was made from, as the API describes it (without its obstacles).
v1::Workspace DescribeSpec(const std::string& id, const v1::CreateWorkspaceRequest& spec) {
  v1::Workspace out;
  out.set_workspace_id(id);
  out.set_robot_id(spec.robot().robot_id());
  *out.mutable_joint_limits() = spec.joint_limits();
  *out.mutable_roadmap() = spec.roadmap();
  out.set_seed(spec.seed());
  out.set_obstacle_count(spec.obstacles_size());
  return out;
}

}  // namespace

size_t Workspace::memory_bytes() const {
  const roadmap::Roadmap* map = roadmap();
  return (size_t{16} << 10) + (map != nullptr ? map->memory_bytes() : 0) + legs_.memory_bytes();
}

v1::Workspace Workspace::Describe(bool with_obstacles) const {
  v1::Workspace out = DescribeSpec(id_, spec_);
  if (with_obstacles) {
    *out.mutable_obstacles() = spec_.obstacles();
    out.set_scene_yaml(spec_.scene_yaml());
  }
  out.set_dof(cell_->joint_space().dof());
  out.set_roadmap_built(ready_.load());
  if (const roadmap::Roadmap* map = roadmap()) {
    out.set_roadmap_nodes(map->num_nodes());
    out.set_roadmap_edges(map->num_edges());
    out.set_edges_checked(map->num_edges() - map->CountEdges(roadmap::EdgeState::kUnknown));
  }
  out.set_memory_bytes(static_cast<int64_t>(memory_bytes()));
  out.set_build_seconds(build_seconds_);
  out.set_from_disk(from_disk_);
  return out;
}

ModelCache::ModelCache(Options options) : options_(std::move(options)) {}

ModelCache::~ModelCache() = default;

std::filesystem::path ModelCache::RobotPath(const std::string& id) const {
  return options_.dir / "robots" / (id + ".robot");
}

std::filesystem::path ModelCache::SpecPath(const std::string& id) const {
  return options_.dir / "workspaces" / (id + ".workspace");
}

std::filesystem::path ModelCache::RoadmapPath(const std::string& id) const {
  return options_.dir / "workspaces" / (id + ".roadmap");
}

void ModelCache::Touch(const std::string& key) {
  lru_.remove(key);
  lru_.push_front(key);
}

absl::StatusOr<std::string> ModelCache::PutRobot(const v1::RobotUpload& upload,
                                                 const std::string& robot_field) {
  const std::string id = MessageHash(upload);
  std::shared_ptr<RobotSlot> slot;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    auto& s = robots_[id];
    if (s == nullptr) s = std::make_shared<RobotSlot>();
    slot = s;
  }
  const std::lock_guard<std::mutex> slot_lock(slot->mutex);
  if (slot->robot != nullptr) {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++counts_.hits;
    Touch("r:" + id);
    return id;
  }
  auto robot = LoadRobot(upload, options_.read_collada, robot_field);
  if (!robot.ok()) {
    const std::lock_guard<std::mutex> lock(mutex_);
    robots_.erase(id);
    return robot.status();
  }
  if (!options_.dir.empty()) {
    const absl::Status written = WriteCacheFile(RobotPath(id), upload.SerializeAsString());
    if (!written.ok()) spdlog::warn("{}", std::string(written.message()));
  }
  {
    // Slots change under both locks, so either one is enough to read them.
    const std::lock_guard<std::mutex> lock(mutex_);
    slot->bytes = RobotBytes(**robot);
    slot->robot = *std::move(robot);
    ++counts_.misses;
    Touch("r:" + id);
  }
  Trim();
  return id;
}

absl::StatusOr<std::shared_ptr<const LoadedRobot>> ModelCache::GetRobot(const std::string& id) {
  std::shared_ptr<RobotSlot> slot;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto it = robots_.find(id);
    if (it != robots_.end()) slot = it->second;
  }
  if (slot != nullptr) {
    const std::lock_guard<std::mutex> slot_lock(slot->mutex);
    if (slot->robot != nullptr) {
      const std::lock_guard<std::mutex> lock(mutex_);
      ++counts_.hits;
      Touch("r:" + id);
      return slot->robot;
    }
  }
  if (options_.dir.empty() || !ValidId(id)) return NoSuch("robot.robot_id", "robot", id);
  auto bytes = ReadCacheFile(RobotPath(id), options_.memory_budget_bytes);
  if (!bytes.ok()) {
    if (bytes.status().code() == absl::StatusCode::kNotFound) {
      return NoSuch("robot.robot_id", "robot", id);
    }
    spdlog::warn("{}", std::string(bytes.status().message()));
    return Damaged("robot.robot_id", "robot", id, std::string(bytes.status().message()),
                   "upload it again");
  }
  v1::RobotUpload upload;
  if (!upload.ParseFromString(*bytes) || MessageHash(upload) != id) {
    spdlog::warn("cache: robot file for '{}' does not match its id", id);
    return Damaged("robot.robot_id", "robot", id, "its content does not match its id",
                   "upload it again");
  }
  TASKSEQ_RETURN_IF_ERROR(PutRobot(upload, "robot.robot_id").status());
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++counts_.disk_loads;
  }
  return GetRobot(id);
}

absl::StatusOr<std::shared_ptr<Workspace>> ModelCache::MakeWorkspace(
    const std::string& id, v1::CreateWorkspaceRequest spec) {
  auto ws = std::make_shared<Workspace>();
  ws->id_ = id;
  if (spec.robot().has_robot_id()) {
    TASKSEQ_ASSIGN_OR_RETURN(ws->robot_, GetRobot(spec.robot().robot_id()));
  }
  TASKSEQ_ASSIGN_OR_RETURN(ws->cell_, BuildCell(spec, ws->robot_.get()));
  v1::SolveOptions solve_options;
  *solve_options.mutable_roadmap() = spec.roadmap();
  solve_options.set_seed(spec.seed());
  TASKSEQ_ASSIGN_OR_RETURN(const sequencing::SequencingOptions options, ToOptions(solve_options));
  ws->roadmap_options_ = options.roadmap;
  // The seed a solve of the same job would use, so a cached roadmap gives the same tour.
  ws->roadmap_options_.sampling.seed = common::DeriveSeed(options.seed, 1);
  ws->spec_ = std::move(spec);
  return ws;
}

absl::StatusOr<std::shared_ptr<Workspace>> ModelCache::OpenWorkspace(
    const v1::CreateWorkspaceRequest& given, const std::string& robot_field) {
  v1::CreateWorkspaceRequest spec = given;
  if (spec.robot().has_upload()) {
    TASKSEQ_ASSIGN_OR_RETURN(const std::string robot_id,
                             PutRobot(spec.robot().upload(), robot_field));
    spec.mutable_robot()->set_robot_id(robot_id);
  } else if (spec.robot().has_urdf()) {
    return absl::InvalidArgumentError("robot.urdf: must be read into robot.upload first");
  } else if (!spec.robot().has_planar() && !spec.robot().has_robot_id()) {
    return absl::InvalidArgumentError("robot: no robot model (robot.planar or robot.urdf)");
  }
  if (spec.seed() == 0) spec.set_seed(1);
  const std::string id = MessageHash(spec);
  std::shared_ptr<WorkspaceSlot> slot;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    auto& s = workspaces_[id];
    if (s == nullptr) s = std::make_shared<WorkspaceSlot>();
    slot = s;
  }
  const std::lock_guard<std::mutex> slot_lock(slot->mutex);
  if (slot->workspace != nullptr) {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++counts_.hits;
    Touch("w:" + id);
    return slot->workspace;
  }
  auto ws = MakeWorkspace(id, spec);
  if (!ws.ok()) {
    const std::lock_guard<std::mutex> lock(mutex_);
    workspaces_.erase(id);
    return ws.status();
  }
  if (!options_.dir.empty()) {
    const absl::Status written = WriteCacheFile(SpecPath(id), spec.SerializeAsString());
    if (!written.ok()) spdlog::warn("{}", std::string(written.message()));
  }
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    slot->workspace = *ws;
    Touch("w:" + id);
  }
  return *ws;
}

absl::StatusOr<std::shared_ptr<Workspace>> ModelCache::FindWorkspace(const std::string& id) {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto it = workspaces_.find(id);
    if (it != workspaces_.end()) {
      if (it->second->workspace != nullptr) {
        ++counts_.hits;
        Touch("w:" + id);
        return it->second->workspace;
      }
    }
  }
  if (options_.dir.empty() || !ValidId(id)) return NoSuch("workspace_id", "workspace", id);
  TASKSEQ_ASSIGN_OR_RETURN(const v1::CreateWorkspaceRequest spec, ReadSpec(id));
  return OpenWorkspace(spec);
}

absl::StatusOr<v1::CreateWorkspaceRequest> ModelCache::ReadSpec(const std::string& id) const {
  auto bytes = ReadCacheFile(SpecPath(id), options_.memory_budget_bytes);
  if (!bytes.ok()) {
    if (bytes.status().code() == absl::StatusCode::kNotFound) {
      return NoSuch("workspace_id", "workspace", id);
    }
    spdlog::warn("{}", std::string(bytes.status().message()));
    return Damaged("workspace_id", "workspace", id, std::string(bytes.status().message()),
                   "create it again");
  }
  v1::CreateWorkspaceRequest spec;
  if (!spec.ParseFromString(*bytes) || MessageHash(spec) != id) {
    spdlog::warn("cache: workspace file for '{}' does not match its id", id);
    return Damaged("workspace_id", "workspace", id, "its content does not match its id",
                   "create it again");
  }
  return spec;
}

bool ModelCache::LoadStoredRoadmapLocked(Workspace& ws) {
  if (ws.ready_.load()) return true;
  if (options_.dir.empty()) return false;
  auto bytes = ReadCacheFile(RoadmapPath(ws.id_), options_.memory_budget_bytes);
  if (!bytes.ok()) {
    if (bytes.status().code() != absl::StatusCode::kNotFound) {
      spdlog::warn("{}; rebuilding it", std::string(bytes.status().message()));
    }
    return false;
  }
  auto map = roadmap::Roadmap::Deserialize(*bytes, ws.cell_->joint_space());
  if (!map.ok()) {
    spdlog::warn("cache: roadmap of workspace {}: {}; rebuilding it", ws.id_,
                 std::string(map.status().message()));
    return false;
  }
  ws.roadmap_ = std::make_unique<roadmap::Roadmap>(*std::move(map));
  ws.from_disk_ = true;
  ws.persisted_ = true;
  ws.persisted_verdicts_ =
      ws.roadmap_->num_edges() - ws.roadmap_->CountEdges(roadmap::EdgeState::kUnknown);
  ws.ready_ = true;
  const std::lock_guard<std::mutex> lock(mutex_);
  ++counts_.disk_loads;
  return true;
}

void ModelCache::LoadStoredRoadmap(Workspace& ws) {
  const std::lock_guard<std::mutex> build_lock(ws.build_mutex_);
  LoadStoredRoadmapLocked(ws);
}

absl::Status ModelCache::EnsureRoadmap(Workspace& ws, const common::Termination& stop,
                                       const common::ProgressSink& progress, bool* from_cache) {
  const std::lock_guard<std::mutex> build_lock(ws.build_mutex_);
  if (from_cache != nullptr) *from_cache = ws.ready_.load();
  if (ws.ready_.load()) return absl::OkStatus();
  if (LoadStoredRoadmapLocked(ws)) {
    if (from_cache != nullptr) *from_cache = true;
    return absl::OkStatus();
  }
  const kinematics::JointSpace& space = ws.cell_->joint_space();
  common::MemoryBudget memory(options_.max_build_bytes);
  const auto start = std::chrono::steady_clock::now();
  auto built = roadmap::Roadmap::Build(space, ws.cell_->checker(), ws.roadmap_options_, stop,
                                       progress, &memory);
  if (!built.ok()) return built.status();
  TASKSEQ_RETURN_IF_ERROR(common::StopStatus(stop, "roadmap"));
  ws.roadmap_ = std::make_unique<roadmap::Roadmap>(*std::move(built));
  ws.build_seconds_ =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ws.ready_ = true;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++counts_.misses;
  }
  PersistRoadmap(ws);
  Trim();
  return absl::OkStatus();
}

void ModelCache::PersistRoadmap(Workspace& ws) {
  if (options_.dir.empty() || !ws.ready_.load()) return;
  const int verdicts =
      ws.roadmap_->num_edges() - ws.roadmap_->CountEdges(roadmap::EdgeState::kUnknown);
  if (ws.persisted_ && verdicts == ws.persisted_verdicts_) return;
  const absl::Status written = WriteCacheFile(RoadmapPath(ws.id_), ws.roadmap_->Serialize());
  if (!written.ok()) {
    spdlog::warn("{}", std::string(written.message()));
    return;
  }
  ws.persisted_verdicts_ = verdicts;
  ws.persisted_ = true;
}

absl::Status ModelCache::DeleteWorkspace(const std::string& id) {
  bool known = false;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    known = workspaces_.erase(id) > 0;
    lru_.remove("w:" + id);
  }
  if (!options_.dir.empty() && ValidId(id)) {
    std::error_code ec;
    known = std::filesystem::remove(SpecPath(id), ec) || known;
    std::filesystem::remove(RoadmapPath(id), ec);
  }
  return known ? absl::OkStatus() : NoSuch("workspace_id", "workspace", id);
}

std::vector<v1::Workspace> ModelCache::ListWorkspaces() {
  std::vector<v1::Workspace> out;
  std::set<std::string> listed;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [id, slot] : workspaces_) {
      if (slot->workspace == nullptr) continue;
      out.push_back(slot->workspace->Describe());
      listed.insert(id);
    }
  }
  std::error_code ec;
  if (options_.dir.empty() || !std::filesystem::is_directory(options_.dir / "workspaces", ec)) {
    return out;
  }
  for (const auto& entry : std::filesystem::directory_iterator(options_.dir / "workspaces", ec)) {
    if (entry.path().extension() != ".workspace") continue;
    const std::string id = entry.path().stem().string();
    if (listed.count(id) > 0 || !ValidId(id)) continue;
    // Listed only when it can be served: its spec reads back and matches its id.
    const absl::StatusOr<v1::CreateWorkspaceRequest> spec = ReadSpec(id);
    if (!spec.ok()) continue;
    v1::Workspace w = DescribeSpec(id, *spec);
    w.set_from_disk(true);
    std::error_code exists_ec;
    w.set_roadmap_built(std::filesystem::is_regular_file(RoadmapPath(id), exists_ec));
    out.push_back(std::move(w));
  }
  return out;
}

void ModelCache::Persist() {
  std::vector<std::shared_ptr<Workspace>> all;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [id, slot] : workspaces_) {
      if (slot->workspace != nullptr) all.push_back(slot->workspace);
    }
  }
  for (const auto& ws : all) {
    const std::lock_guard<std::mutex> build_lock(ws->build_mutex_);
    PersistRoadmap(*ws);
  }
}

void ModelCache::Trim() {
  std::vector<std::shared_ptr<Workspace>> evicted;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    size_t total = 0;
    for (const auto& [id, slot] : robots_) total += slot->bytes;
    for (const auto& [id, slot] : workspaces_) {
      if (slot->workspace != nullptr) total += slot->workspace->memory_bytes();
    }
    // Least recently used first; entries in use (held by a solve) stay.
    for (auto it = lru_.rbegin(); it != lru_.rend() && total > options_.memory_budget_bytes;) {
      const std::string key = *it;
      const std::string id = key.substr(2);
      bool removed = false;
      if (absl::StartsWith(key, "w:")) {
        const auto w = workspaces_.find(id);
        if (w != workspaces_.end() && w->second->workspace != nullptr &&
            w->second->workspace.use_count() == 1) {
          total -= std::min(total, w->second->workspace->memory_bytes());
          evicted.push_back(w->second->workspace);
          workspaces_.erase(w);
          removed = true;
        }
      } else {
        const auto r = robots_.find(id);
        if (r != robots_.end() && r->second->robot != nullptr &&
            r->second->robot.use_count() == 1) {
          total -= std::min(total, r->second->bytes);
          robots_.erase(r);
          removed = true;
        }
      }
      if (removed) {
        ++counts_.evictions;
        it = std::make_reverse_iterator(lru_.erase(std::next(it).base()));
      } else {
        ++it;
      }
    }
  }
  for (const auto& ws : evicted) {
    const std::lock_guard<std::mutex> build_lock(ws->build_mutex_);
    PersistRoadmap(*ws);
  }
}

v1::CacheInfo ModelCache::Info() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  v1::CacheInfo info;
  size_t total = 0;
  for (const auto& [id, slot] : robots_) total += slot->bytes;
  int workspaces = 0;
  for (const auto& [id, slot] : workspaces_) {
    if (slot->workspace == nullptr) continue;
    ++workspaces;
    total += slot->workspace->memory_bytes();
  }
  info.set_robots(static_cast<int>(robots_.size()));
  info.set_workspaces(workspaces);
  info.set_memory_bytes(static_cast<int64_t>(total));
  info.set_memory_budget_bytes(static_cast<int64_t>(options_.memory_budget_bytes));
  info.set_hits(counts_.hits);
  info.set_misses(counts_.misses);
  info.set_disk_loads(counts_.disk_loads);
  info.set_evictions(counts_.evictions);
  return info;
}

}  // namespace taskseq::server
