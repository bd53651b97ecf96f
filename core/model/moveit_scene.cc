#include "core/model/moveit_scene.h"

#include <cmath>

#include <yaml-cpp/yaml.h>

#include "absl/strings/str_cat.h"
#include "core/geometry/pose.h"

namespace taskseq::model {

namespace {

// Reads [x, y, z] or {x:, y:, z:} (and w for quaternions).
absl::StatusOr<std::vector<double>> ReadVector(const YAML::Node& node, int n,
                                               const std::string& field) {
  static const char* kNames[] = {"x", "y", "z", "w"};
  std::vector<double> out;
  if (node.IsSequence() && static_cast<int>(node.size()) == n) {
    for (int i = 0; i < n; ++i) out.push_back(node[i].as<double>());
  } else if (node.IsMap()) {
    for (int i = 0; i < n; ++i) {
      if (!node[kNames[i]]) {
        return absl::InvalidArgumentError(absl::StrCat(field, ": missing ", kNames[i]));
      }
      out.push_back(node[kNames[i]].as<double>());
    }
  } else {
    return absl::InvalidArgumentError(absl::StrCat(field, ": expected ", n, " numbers"));
  }
  for (double v : out) {
    if (!std::isfinite(v)) return absl::InvalidArgumentError(absl::StrCat(field, ": not finite"));
  }
  return out;
}

absl::StatusOr<Eigen::Isometry3d> ReadPose(const YAML::Node& node, const std::string& field) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (node["position"]) {
    auto p = ReadVector(node["position"], 3, field + ".position");
    if (!p.ok()) return p.status();
    X.translation() = Eigen::Vector3d((*p)[0], (*p)[1], (*p)[2]);
  }
  if (node["orientation"]) {
    auto q = ReadVector(node["orientation"], 4, field + ".orientation");
    if (!q.ok()) return q.status();
    auto pose = geometry::Pose::FromQuaternion(0, 0, 0, (*q)[0], (*q)[1], (*q)[2], (*q)[3],
                                               field + ".orientation");
    if (!pose.ok()) return pose.status();
    X.linear() = pose->rotation().toRotationMatrix();
  }
  return X;
}

absl::StatusOr<collision::Shape> ReadPrimitive(const YAML::Node& node, const std::string& field) {
  std::string type;
  const YAML::Node t = node["type"];
  if (!t) return absl::InvalidArgumentError(absl::StrCat(field, ".type: missing"));
  if (t.as<std::string>() == "1" || t.as<std::string>() == "box")
    type = "box";
  else if (t.as<std::string>() == "2" || t.as<std::string>() == "sphere")
    type = "sphere";
  else if (t.as<std::string>() == "3" || t.as<std::string>() == "cylinder")
    type = "cylinder";
  else {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ".type: '", t.as<std::string>(), "' is not box, sphere or cylinder"));
  }
  const YAML::Node d = node["dimensions"];
  const std::string dfield = field + ".dimensions";
  const size_t want = type == "box" ? 3 : type == "sphere" ? 1 : 2;
  if (!d || !d.IsSequence() || d.size() != want) {
    return absl::InvalidArgumentError(
        absl::StrCat(dfield, ": a ", type, " needs ", want, " value", want > 1 ? "s" : ""));
  }
  std::vector<double> v;
  for (size_t i = 0; i < want; ++i) {
    v.push_back(d[i].as<double>());
    if (!(v.back() > 0) || !std::isfinite(v.back())) {
      return absl::InvalidArgumentError(absl::StrCat(dfield, "[", i, "]: must be > 0"));
    }
  }
  if (type == "box") return collision::Shape::Box({v[0], v[1], v[2]});
  if (type == "sphere") return collision::Shape::Sphere(v[0]);
  return collision::Shape::Cylinder(v[1], v[0]);  // shape_msgs: [height, radius].
}

absl::StatusOr<std::vector<collision::Obstacle>> ParseScene(const YAML::Node& root) {
  std::vector<collision::Obstacle> out;
  const YAML::Node objects = root["world"]["collision_objects"];
  if (!objects) return out;
  if (!objects.IsSequence()) {
    return absl::InvalidArgumentError("world.collision_objects: expected a list");
  }
  for (size_t i = 0; i < objects.size(); ++i) {
    const YAML::Node& o = objects[i];
    const std::string field = absl::StrCat("world.collision_objects[", i, "]");
    const std::string id = o["id"] ? o["id"].as<std::string>() : absl::StrCat("object", i);
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
    if (o["pose"]) {
      auto X = ReadPose(o["pose"], field + ".pose");
      if (!X.ok()) return X.status();
      X_WO = *X;
    }
    if (o["meshes"] && o["meshes"].size() > 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".meshes: mesh objects are not supported"));
    }
    const YAML::Node prims = o["primitives"];
    const YAML::Node poses = o["primitive_poses"];
    if (!prims) continue;
    if (!poses || poses.size() != prims.size()) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".primitive_poses: one pose per primitive is needed"));
    }
    for (size_t k = 0; k < prims.size(); ++k) {
      auto shape = ReadPrimitive(prims[k], absl::StrCat(field, ".primitives[", k, "]"));
      if (!shape.ok()) return shape.status();
      auto X = ReadPose(poses[k], absl::StrCat(field, ".primitive_poses[", k, "]"));
      if (!X.ok()) return X.status();
      out.push_back(
          {prims.size() == 1 ? id : absl::StrCat(id, "/", k), *std::move(shape), X_WO * *X});
    }
  }
  return out;
}

absl::Status ReadJointValues(const YAML::Node& names, const YAML::Node& values,
                             const std::string& field, std::map<std::string, double>& out) {
  if (!names || !values || names.size() != values.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": names and positions differ in length"));
  }
  for (size_t i = 0; i < names.size(); ++i)
    out[names[i].as<std::string>()] = values[i].as<double>();
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::vector<collision::Obstacle>> ParseMoveItScene(absl::string_view yaml) {
  try {
    return ParseScene(YAML::Load(std::string(yaml)));
  } catch (const YAML::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("scene: line ", e.mark.line + 1, ": ", e.msg));
  }
}

absl::StatusOr<MoveItRequest> ParseMoveItRequest(absl::string_view yaml) {
  try {
    const YAML::Node root = YAML::Load(std::string(yaml));
    MoveItRequest out;
    const YAML::Node js = root["start_state"]["joint_state"];
    auto status = ReadJointValues(js["name"], js["position"], "start_state.joint_state", out.start);
    if (!status.ok()) return status;
    const YAML::Node goals = root["goal_constraints"];
    if (goals && goals.IsSequence() && goals.size() > 0) {
      for (const YAML::Node& c : goals[0]["joint_constraints"]) {
        out.goal[c["joint_name"].as<std::string>()] = c["position"].as<double>();
      }
    }
    return out;
  } catch (const YAML::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat("request: line ", e.mark.line + 1, ": ", e.msg));
  }
}

}  // namespace taskseq::model
