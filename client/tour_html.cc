#include "client/tour_html.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "client/drawing_text.h"
#include "client/viewer/viewer_assets.h"
#include "server/job.h"

namespace taskseq::client {

namespace {

using nlohmann::json;

// Typed arrays travel as base64 of their little-endian bytes; the page views them in place.
template <typename T>
std::string Base64Of(const std::vector<T>& values) {
  return absl::Base64Escape(
      absl::string_view(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T)));
}

// A rigid transform as the 12 entries of its top three rows, row by row.
json RowsOf(const Eigen::Isometry3d& X) {
  json rows = json::array();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) rows.push_back(X.matrix()(r, c));
  }
  return rows;
}

void AppendRows(const Eigen::Isometry3d& X, std::vector<float>& out) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) out.push_back(static_cast<float>(X.matrix()(r, c)));
  }
}

// The page's meshes, each once however many geometries share it.
class MeshTable {
 public:
  int IndexOf(const std::shared_ptr<const collision::TriangleMesh>& mesh) {
    const auto [it, added] = index_.try_emplace(mesh.get(), static_cast<int>(meshes_.size()));
    if (added) {
      std::vector<float> positions;
      positions.reserve(mesh->vertices.size() * 3);
      for (const Eigen::Vector3d& v : mesh->vertices) {
        for (int k = 0; k < 3; ++k) positions.push_back(static_cast<float>(v[k]));
      }
      std::vector<uint32_t> indices;
      indices.reserve(mesh->triangles.size() * 3);
      for (const auto& t : mesh->triangles) {
        for (int k : t) indices.push_back(static_cast<uint32_t>(k));
      }
      meshes_.push_back({{"vertices", mesh->vertices.size()},
                         {"triangles", mesh->triangles.size()},
                         {"positions", Base64Of(positions)},
                         {"indices", Base64Of(indices)}});
    }
    return it->second;
  }
  json Take() { return std::move(meshes_); }

 private:
  std::map<const collision::TriangleMesh*, int> index_;
  json meshes_ = json::array();
};

json ShapeOf(const collision::Shape& shape, MeshTable& meshes) {
  switch (shape.kind) {
    case collision::ShapeKind::kBox:
      return {{"kind", "box"},
              {"size", {shape.box_size.x(), shape.box_size.y(), shape.box_size.z()}}};
    case collision::ShapeKind::kSphere:
      return {{"kind", "sphere"}, {"radius", shape.radius}};
    case collision::ShapeKind::kCylinder:
      return {{"kind", "cylinder"}, {"radius", shape.radius}, {"length", shape.length}};
    case collision::ShapeKind::kCapsule:
      return {{"kind", "capsule"}, {"radius", shape.radius}, {"length", shape.length}};
    case collision::ShapeKind::kMesh:
      return {{"kind", "mesh"}, {"mesh", meshes.IndexOf(shape.mesh)}};
  }
  return {{"kind", "none"}};
}

// The configurations a leg passes through, from its dense path (or its two stops); those
// whose size is not the robot's are left out, so a malformed result draws what it can.
std::vector<Eigen::VectorXd> WaypointsOf(const v1::SolveResult& result, const v1::TourLeg& leg,
                                         int dof) {
  std::vector<Eigen::VectorXd> points;
  const auto add = [&](const v1::JointVector& q) {
    if (q.values_size() == dof) points.push_back(ToVector(q));
  };
  for (const auto& q : leg.path()) add(q);
  if (points.empty()) {
    for (int stop : {leg.from(), leg.to()}) {
      if (stop >= 0 && stop < result.stops_size()) add(result.stops(stop).q());
    }
  }
  return points;
}

// The tour as animation frames, evenly spaced along it: no joint moves more than
// kTourFrameStep between frames, or the tour is sampled more coarsely to fit kMaxTourFrames.
// Each frame keeps its leg's index; a leg's frames are [begin, end) (empty for a leg shorter
// than a step).
struct Frames {
  std::vector<Eigen::VectorXd> q;
  std::vector<int> leg;
  std::vector<std::pair<int, int>> leg_range;
};

Frames SampleTour(const v1::SolveResult& result, int dof) {
  // The tour as one polyline: its waypoints, their legs, and the travel to each [rad], the
  // largest joint step summed.
  std::vector<Eigen::VectorXd> points;
  std::vector<int> point_leg;
  std::vector<double> travel;
  for (int l = 0; l < result.legs_size(); ++l) {
    for (Eigen::VectorXd& q : WaypointsOf(result, result.legs(l), dof)) {
      travel.push_back(points.empty() ? 0.0
                                      : travel.back() + (q - points.back()).cwiseAbs().maxCoeff());
      points.push_back(std::move(q));
      point_leg.push_back(l);
    }
  }
  Frames frames;
  if (points.empty()) {  // no legs: the stops themselves (a one-task tour)
    for (const auto& stop : result.stops()) {
      if (stop.q().values_size() == dof) {
        frames.q.push_back(ToVector(stop.q()));
        frames.leg.push_back(-1);
      }
    }
    frames.leg_range.assign(result.legs_size(), {0, 0});
    return frames;
  }
  const double length = travel.back();
  const double step = std::max(kTourFrameStep, length / (kMaxTourFrames - 1));
  const auto count =
      static_cast<int>(std::min<double>(kMaxTourFrames, std::floor(length / step) + 1));
  size_t segment = 0;  // points[segment] .. points[segment + 1] holds the sample
  for (int k = 0; k < count; ++k) {
    const double at = k == count - 1 ? length : k * step;
    while (segment + 1 < points.size() && travel[segment + 1] < at) ++segment;
    if (segment + 1 == points.size()) {
      frames.q.push_back(points.back());
      frames.leg.push_back(point_leg.back());
      continue;
    }
    const double span = travel[segment + 1] - travel[segment];
    const double t = span > 0 ? (at - travel[segment]) / span : 1.0;
    frames.q.emplace_back(points[segment] + t * (points[segment + 1] - points[segment]));
    frames.leg.push_back(point_leg[segment + 1]);
  }
  // Each leg's frames, in order; a leg without one starts and ends where the next begins.
  const int end = static_cast<int>(frames.q.size());
  frames.leg_range.assign(result.legs_size(), {end, end});
  for (int f = static_cast<int>(frames.q.size()) - 1; f >= 0; --f) {
    auto& range = frames.leg_range[frames.leg[f]];
    if (range.first == range.second) range.second = f + 1;
    range.first = f;
  }
  for (int l = result.legs_size() - 2; l >= 0; --l) {
    if (frames.leg_range[l].first == frames.leg_range[l].second) {
      frames.leg_range[l] = {frames.leg_range[l + 1].first, frames.leg_range[l + 1].first};
    }
  }
  return frames;
}

json JointsOf(const kinematics::JointSpace& space) {
  json joints = json::array();
  for (const kinematics::JointLimit& j : space.joints()) {
    const bool continuous = j.type == kinematics::JointType::kContinuous;
    joints.push_back({{"name", j.name},
                      {"continuous", continuous},
                      {"prismatic", j.type == kinematics::JointType::kPrismatic},
                      {"lower", continuous ? json(nullptr) : json(j.lower)},
                      {"upper", continuous ? json(nullptr) : json(j.upper)}});
  }
  return joints;
}

json TasksOf(const server::LoadedJob& job, const v1::SolveResult& result) {
  std::map<std::string, std::string> unreachable;
  for (const auto& u : result.unreachable()) unreachable[u.task_id()] = u.reason();
  json tasks = json::array();
  for (const sequencing::Task& t : job.problem.tasks) {
    const auto it = unreachable.find(t.id);
    tasks.push_back({{"id", t.id},
                     {"X", RowsOf(t.X_WK.ToIsometry())},
                     {"reached", it == unreachable.end()},
                     {"reason", it == unreachable.end() ? "" : it->second}});
  }
  return tasks;
}

// Everything the page draws, posed in the world frame W.
json SceneOf(const server::LoadedJob& job, const v1::SolveResult& result) {
  const collision::FclWorld& world = *job.world;
  const kinematics::SerialChain& chain = world.chain();
  MeshTable meshes;
  json robot = json::array();
  for (const collision::LinkGeometry& g : world.link_geometries()) {
    robot.push_back({{"link", g.link}, {"shape", ShapeOf(g.shape, meshes)}, {"X", RowsOf(g.X_LG)}});
  }
  json obstacles = json::array();
  for (const collision::Obstacle& o : world.obstacles()) {
    obstacles.push_back(
        {{"name", o.name}, {"shape", ShapeOf(o.shape, meshes)}, {"X", RowsOf(o.X_WG)}});
  }

  const Frames frames = SampleTour(result, chain.dof());
  std::vector<float> q;
  std::vector<float> links;
  std::vector<float> tcp;
  std::vector<int32_t> leg;
  std::vector<Eigen::Isometry3d> X_WL;
  for (size_t f = 0; f < frames.q.size(); ++f) {
    for (int j = 0; j < chain.dof(); ++j) q.push_back(static_cast<float>(frames.q[f][j]));
    chain.CalcLinkPoses(frames.q[f], world.X_WB(), X_WL);
    for (const Eigen::Isometry3d& X : X_WL) AppendRows(X, links);
    const Eigen::Vector3d p_WT = job.cell->CalcToolPose(frames.q[f]).translation();
    for (int k = 0; k < 3; ++k) tcp.push_back(static_cast<float>(p_WT[k]));
    leg.push_back(frames.leg[f]);
  }
  json legs = json::array();
  for (int l = 0; l < result.legs_size(); ++l) {
    const auto& r = result.legs(l);
    legs.push_back({{"from", r.from()},
                    {"to", r.to()},
                    {"cost", r.cost()},
                    {"begin", frames.leg_range[l].first},
                    {"end", frames.leg_range[l].second}});
  }
  json stops = json::array();
  for (const auto& s : result.stops()) stops.push_back(s.task_id());

  json scene;
  scene["name"] = result.name();
  scene["method"] = result.method() == v1::METHOD_ROBOTSP ? "robotsp" : "taskseq";
  scene["cost"] = result.cost();
  scene["planar"] = job.planar != nullptr;
  scene["joints"] = JointsOf(job.cell->joint_space());
  scene["links"] = chain.num_links();
  scene["meshes"] = meshes.Take();
  scene["robot"] = std::move(robot);
  scene["obstacles"] = std::move(obstacles);
  scene["tasks"] = TasksOf(job, result);
  scene["stops"] = std::move(stops);
  scene["legs"] = std::move(legs);
  scene["frames"] = {{"count", frames.q.size()},
                     {"q", Base64Of(q)},
                     {"links", Base64Of(links)},
                     {"tcp", Base64Of(tcp)},
                     {"leg", Base64Of(leg)}};
  return scene;
}

// Debian's abseil has its own string_view.
absl::string_view Absl(std::string_view text) { return {text.data(), text.size()}; }

// Text inside <script>: "</" would end the element early (a task id may hold one).
std::string ScriptSafe(absl::string_view text) {
  return absl::StrReplaceAll(text, {{"</", "<\\/"}});
}

// The page with each %%slot%% of `page` replaced by its text. Replacements are not searched
// again, so a task id that spells a slot stays what it is.
absl::StatusOr<std::string> FillSlots(absl::string_view page,
                                      const std::map<absl::string_view, absl::string_view>& slots) {
  std::string out;
  size_t at = 0;
  while (true) {
    const size_t open = page.find("%%", at);
    if (open == absl::string_view::npos) break;
    const size_t close = page.find("%%", open + 2);
    if (close == absl::string_view::npos) break;
    const auto it = slots.find(page.substr(open + 2, close - open - 2));
    if (it == slots.end()) {
      return absl::InternalError(absl::StrCat("tour viewer page: no slot named ",
                                              page.substr(open + 2, close - open - 2)));
    }
    absl::StrAppend(&out, page.substr(at, open - at), it->second);
    at = close + 2;
  }
  absl::StrAppend(&out, page.substr(at));
  return out;
}

}  // namespace

absl::StatusOr<std::string> TourHtml(const server::LoadedJob& job, const v1::SolveResult& result) {
  if (job.world == nullptr) {
    return absl::InternalError("the job's cell has no collision world to draw");
  }
  const std::string data = ScriptSafe(SceneOf(job, result).dump());
  const std::string title = XmlEscaped(absl::StrCat(result.name(), ": taskseq tour"));
  return FillSlots(Absl(viewer::TourViewerHtml()),
                   {{"title", title},
                    {"tour-data", data},
                    {"three-js", Absl(viewer::ThreeJs())},
                    {"orbit-controls-js", Absl(viewer::OrbitControlsJs())},
                    {"tour-viewer-js", Absl(viewer::TourViewerJs())}});
}

}  // namespace taskseq::client
