#include "core/model/urdf_model.h"

#include <algorithm>
#include <map>
#include <mutex>
#include <numbers>
#include <set>

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/common/read_file.h"
#include "core/common/status_macros.h"
#include "core/model/mesh_loader.h"
#include "core/model/srdf.h"
#include "core/model/xml_nesting.h"

namespace taskseq::model {

namespace {

using kinematics::ChainJoint;
using kinematics::JointType;

// urdfdom reports why a parse failed only through console_bridge; this keeps the errors.
class ErrorCollector final : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) errors.push_back(text);
  }
  std::vector<std::string> errors;
};

// Why the joints of `xml` do not form a tree ("" when they do, or when the XML is too broken
// to tell: urdfdom then reports it). Read as urdfdom reads them: <robot>'s <joint> elements,
// their <parent link> and <child link>.
std::string WhyNotATree(const std::string& xml) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (doc.Error() || robot == nullptr) return "";
  std::map<std::string, std::pair<std::string, std::string>> parent_of;  // child: link, joint
  for (const TiXmlElement* joint = robot->FirstChildElement("joint"); joint != nullptr;
       joint = joint->NextSiblingElement("joint")) {
    const TiXmlElement* parent = joint->FirstChildElement("parent");
    const TiXmlElement* child = joint->FirstChildElement("child");
    const char* name = joint->Attribute("name");
    const char* parent_link = parent == nullptr ? nullptr : parent->Attribute("link");
    const char* child_link = child == nullptr ? nullptr : child->Attribute("link");
    if (parent_link == nullptr || child_link == nullptr) continue;
    const auto [it, first] =
        parent_of.emplace(child_link, std::make_pair(parent_link, name == nullptr ? "" : name));
    if (!first) {
      return absl::StrCat("urdf: link '", child_link, "' is the child of joints '",
                          it->second.second, "' and '", name == nullptr ? "" : name,
                          "' (a URDF is a tree)");
    }
  }
  // One parent each: a cycle is a walk up that never reaches a root.
  for (const auto& [start, unused] : parent_of) {
    std::string link = start;
    for (size_t steps = 0; parent_of.count(link) > 0; ++steps) {
      if (steps > parent_of.size()) {
        return absl::StrCat("urdf: link '", start, "' is in a loop of joints (a URDF is a tree)");
      }
      link = parent_of.at(link).first;
    }
  }
  return "";
}

// How many <collision> elements each <link> of `xml` has (empty when the XML is too broken
// to tell: urdfdom then reports it).
std::map<std::string, size_t> CollisionElements(const std::string& xml) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  std::map<std::string, size_t> count;
  if (doc.Error() || robot == nullptr) return count;
  for (const TiXmlElement* link = robot->FirstChildElement("link"); link != nullptr;
       link = link->NextSiblingElement("link")) {
    const char* name = link->Attribute("name");
    if (name == nullptr) continue;
    for (const TiXmlElement* c = link->FirstChildElement("collision"); c != nullptr;
         c = c->NextSiblingElement("collision")) {
      ++count[name];
    }
  }
  return count;
}

absl::StatusOr<urdf::ModelInterfaceSharedPtr> ParseUrdf(const std::string& xml) {
  TASKSEQ_RETURN_IF_ERROR(CheckXmlNesting(xml, "urdf"));
  // urdfdom links each link to its children before it checks the tree, and when they form a
  // cycle it leaks them, even as it rejects the file; a walk up from a link in a loop would
  // never end. Such files never reach it.
  if (const std::string why = WhyNotATree(xml); !why.empty()) {
    return absl::InvalidArgumentError(why);
  }
  static std::mutex mutex;  // console_bridge's handler is process-wide.
  const std::lock_guard<std::mutex> lock(mutex);
  ErrorCollector collector;
  console_bridge::useOutputHandler(&collector);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    collector.errors.emplace_back(e.what());
  }
  console_bridge::restorePreviousOutputHandler();
  if (model == nullptr) {
    return absl::InvalidArgumentError(absl::StrCat(
        "urdf: malformed: ", collector.errors.empty() ? "the parser rejected it"
                                                      : absl::StrJoin(collector.errors, "; ")));
  }
  return model;
}

bool Finite(const urdf::Vector3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

absl::StatusOr<Eigen::Isometry3d> ToIsometry(const urdf::Pose& pose, const std::string& field) {
  const auto& r = pose.rotation;
  const Eigen::Quaterniond q(r.w, r.x, r.y, r.z);
  if (!Finite(pose.position) || !q.coeffs().allFinite() || q.norm() < 0.5) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": origin is not a finite pose"));
  }
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = q.normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

// The transform across a joint at `value` (0 for fixed joints).
Eigen::Isometry3d JointMotion(const urdf::Joint& j, double value) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
  if (j.type == urdf::Joint::PRISMATIC) {
    X.translation() = value * axis.normalized();
  } else if (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS) {
    X.linear() = Eigen::AngleAxisd(value, axis.normalized()).toRotationMatrix();
  }
  return X;
}

bool Movable(const urdf::Joint& j) { return j.type != urdf::Joint::FIXED; }

std::string JointField(const urdf::Joint& j) { return absl::StrCat("joint '", j.name, "'"); }

absl::StatusOr<collision::Shape> ToShape(
    const urdf::Geometry& g, const std::string& field, const MeshSource& meshes,
    std::map<std::string, std::shared_ptr<const collision::TriangleMesh>>& cache,
    const UrdfOptions& options, RobotModel& model) {
  switch (g.type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(g);
      if (!Finite(b.dim) || b.dim.x <= 0 || b.dim.y <= 0 || b.dim.z <= 0) {
        return absl::InvalidArgumentError(absl::StrCat(field, ": box size must be > 0"));
      }
      return collision::Shape::Box({b.dim.x, b.dim.y, b.dim.z});
    }
    case urdf::Geometry::SPHERE: {
      const auto& s = static_cast<const urdf::Sphere&>(g);
      if (!(s.radius > 0) || !std::isfinite(s.radius)) {
        return absl::InvalidArgumentError(absl::StrCat(field, ": sphere radius must be > 0"));
      }
      return collision::Shape::Sphere(s.radius);
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(g);
      if (!(c.radius > 0) || !(c.length > 0) || !std::isfinite(c.radius) ||
          !std::isfinite(c.length)) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ": cylinder radius and length must be > 0"));
      }
      return collision::Shape::Cylinder(c.radius, c.length);
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(g);
      const Eigen::Vector3d scale(m.scale.x, m.scale.y, m.scale.z);
      // Links often share a mesh (left and right fingers): read and parse it once.
      const std::string key =
          absl::StrCat(m.filename, "@", scale.x(), ",", scale.y(), ",", scale.z());
      auto it = cache.find(key);
      if (it == cache.end()) {
        auto file = meshes.Read(m.filename);
        if (!file.ok()) {
          return absl::Status(file.status().code(),
                              absl::StrCat(field, ": ", file.status().message()));
        }
        if (!options.read_collada && IsColladaFormat(file->extension)) {
          return absl::InvalidArgumentError(absl::StrCat(
              field, ": mesh '", file->key,
              "': COLLADA collision meshes are not read here (convert it to STL or OBJ; a "
              "server reads them with --read-collada, for trusted uploads only)"));
        }
        auto mesh = ParseMesh(*file, scale);
        if (!mesh.ok()) {
          return absl::InvalidArgumentError(absl::StrCat(field, ": ", mesh.status().message()));
        }
        it = cache.emplace(key, *std::move(mesh)).first;
        ++model.num_meshes;
      }
      const size_t triangles = it->second->triangles.size();
      if (triangles > static_cast<size_t>(kMaxRobotTriangles - model.num_triangles)) {
        return absl::ResourceExhaustedError(absl::StrCat(
            field, ": the robot's meshes would have more than ", kMaxRobotTriangles,
            " triangles (this one has ", triangles, "); simplify its collision meshes"));
      }
      model.num_triangles += static_cast<int>(triangles);
      return collision::Shape::Mesh(it->second);
    }
  }
  return absl::InvalidArgumentError(absl::StrCat(field, ": unknown geometry type"));
}

}  // namespace

absl::StatusOr<RobotModel> LoadUrdf(const std::string& urdf_xml, const MeshSource& meshes,
                                    const UrdfOptions& options) {
  auto parsed = ParseUrdf(urdf_xml);
  if (!parsed.ok()) return parsed.status();
  const urdf::ModelInterface& urdf = **parsed;
  const urdf::LinkConstSharedPtr root = urdf.getRoot();
  if (root == nullptr) return absl::InvalidArgumentError("urdf: no root link");
  const std::string base_name = options.base_link.empty() ? root->name : options.base_link;
  std::string tip_name = options.tip_link;
  if (tip_name.empty()) {
    if (urdf.getLink("tool0") == nullptr) {
      return absl::InvalidArgumentError("tip_link: not given, and the URDF has no link 'tool0'");
    }
    tip_name = "tool0";
  }
  const urdf::LinkConstSharedPtr base = urdf.getLink(base_name);
  if (base == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat("base_link: '", base_name, "' is not a link of robot '", urdf.getName(), "'"));
  }
  const urdf::LinkConstSharedPtr tip = urdf.getLink(tip_name);
  if (tip == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat("tip_link: '", tip_name, "' is not a link of robot '", urdf.getName(), "'"));
  }

  // The joints from the base down to the tip.
  std::vector<urdf::JointConstSharedPtr> path;
  for (urdf::LinkConstSharedPtr l = tip; l != base; l = l->getParent()) {
    if (l->parent_joint == nullptr) {
      return absl::InvalidArgumentError(
          absl::StrCat("tip_link: '", tip_name, "' is not below base_link '", base_name, "'"));
    }
    path.push_back(l->parent_joint);
  }
  std::reverse(path.begin(), path.end());

  // X_WB through the joints above the base, which must be fixed.
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  for (urdf::LinkConstSharedPtr l = base; l->parent_joint != nullptr; l = l->getParent()) {
    const urdf::Joint& j = *l->parent_joint;
    if (Movable(j)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "base_link: ", JointField(j), " above the base moves; choose a base below it"));
    }
    auto X = ToIsometry(j.parent_to_joint_origin_transform, JointField(j));
    if (!X.ok()) return X.status();
    X_WB = *X * X_WB;
  }

  // The chain: fixed joints fold into the next movable joint's origin, or the tool frame.
  std::vector<ChainJoint> joints;
  std::vector<std::string> link_names = {base_name};
  std::map<std::string, int> chain_index = {{base_name, 0}};
  Eigen::Isometry3d X_pending = Eigen::Isometry3d::Identity();  // Last chain link -> here.
  for (const auto& jp : path) {
    const urdf::Joint& j = *jp;
    auto X_PJ = ToIsometry(j.parent_to_joint_origin_transform, JointField(j));
    if (!X_PJ.ok()) return X_PJ.status();
    if (!Movable(j)) {
      X_pending = X_pending * *X_PJ;
      continue;
    }
    if (j.mimic != nullptr) {
      return absl::InvalidArgumentError(absl::StrCat(
          JointField(j), ": mimics joint '", j.mimic->joint_name,
          "'; mimic joints on the arm are not supported (the plan would not move it)"));
    }
    ChainJoint c;
    c.name = j.name;
    c.X_PJ = X_pending * *X_PJ;
    c.axis_J = Eigen::Vector3d(j.axis.x, j.axis.y, j.axis.z);
    if (!Finite(j.axis) || c.axis_J.norm() < 1e-9) {
      return absl::InvalidArgumentError(absl::StrCat(JointField(j), ": axis must be non-zero"));
    }
    switch (j.type) {
      case urdf::Joint::REVOLUTE:
        c.type = JointType::kRevolute;
        break;
      case urdf::Joint::CONTINUOUS:
        c.type = JointType::kContinuous;
        break;
      case urdf::Joint::PRISMATIC:
        c.type = JointType::kPrismatic;
        break;
      default:
        return absl::InvalidArgumentError(
            absl::StrCat(JointField(j), ": floating and planar joints cannot be on the chain"));
    }
    if (c.type != JointType::kContinuous) {
      if (j.limits == nullptr) {
        return absl::InvalidArgumentError(absl::StrCat(JointField(j), ": <limit> is missing"));
      }
      c.lower = j.limits->lower;
      c.upper = j.limits->upper;
      if (!std::isfinite(c.lower) || !std::isfinite(c.upper) || c.lower > c.upper) {
        return absl::InvalidArgumentError(absl::StrCat(JointField(j), ": limits [", c.lower, ", ",
                                                       c.upper, "] are not an interval"));
      }
    } else {
      c.lower = -std::numbers::pi;
      c.upper = std::numbers::pi;
    }
    joints.push_back(std::move(c));
    chain_index[j.child_link_name] = static_cast<int>(link_names.size());
    link_names.push_back(j.child_link_name);
    X_pending = Eigen::Isometry3d::Identity();
  }
  if (joints.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("tip_link: no movable joint between '", base_name, "' and '", tip_name, "'"));
  }
  auto chain = kinematics::SerialChain::Create(std::move(joints), X_pending);
  if (!chain.ok())
    return absl::InvalidArgumentError(absl::StrCat("urdf: ", chain.status().message()));

  RobotModel model{urdf.getName(), *std::move(chain), X_WB, link_names, {}, {}, {}, 0, 0};

  // Every link rides on the first chain link above it (or on the base, for links elsewhere
  // in the tree: the root, fixtures, other branches).
  std::map<std::string, std::pair<int, Eigen::Isometry3d>> anchor;  // link -> (index, X_LA)
  std::set<std::string> held;
  const Eigen::Isometry3d X_BW = X_WB.inverse();
  for (const auto& [name, link] : urdf.links_) {
    Eigen::Isometry3d X_up = Eigen::Isometry3d::Identity();  // Ancestor -> this link.
    urdf::LinkConstSharedPtr l = link;
    int index = -1;
    while (true) {
      auto it = chain_index.find(l->name);
      if (it != chain_index.end()) {
        index = it->second;
        break;
      }
      if (l->parent_joint == nullptr) break;  // The root, not below the base.
      const urdf::Joint& j = *l->parent_joint;
      auto X_PJ = ToIsometry(j.parent_to_joint_origin_transform, JointField(j));
      if (!X_PJ.ok()) return X_PJ.status();
      double value = 0.0;
      if (Movable(j)) {
        if (j.limits != nullptr && j.type != urdf::Joint::CONTINUOUS) {
          value = std::clamp(0.0, j.limits->lower, j.limits->upper);
        }
        held.insert(j.name);
      }
      X_up = *X_PJ * JointMotion(j, value) * X_up;
      l = l->getParent();
    }
    if (index < 0) {
      // X_up is root -> link; express it in the base.
      anchor[name] = {0, X_BW * X_up};
    } else {
      anchor[name] = {index, X_up};
    }
  }
  for (const std::string& j : held) {
    model.warnings.push_back(absl::StrCat("joint '", j, "' is off the chain: held at 0"));
  }

  std::map<std::string, std::shared_ptr<const collision::TriangleMesh>> mesh_cache;
  std::map<std::string, int> geometry_count;
  // urdfdom drops a <collision> it cannot read (a radius of "inf", say) without failing:
  // planning without it would be planning through it.
  const std::map<std::string, size_t> collision_elements = CollisionElements(urdf_xml);
  for (const auto& [name, link] : urdf.links_) {
    const auto given = collision_elements.find(name);
    if (given != collision_elements.end() && given->second != link->collision_array.size()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "link '", name,
          "': ", static_cast<long>(given->second) - static_cast<long>(link->collision_array.size()),
          " of its ", given->second,
          " <collision> elements could not be read (is every size, radius and "
          "length a positive number?)"));
    }
    for (size_t c = 0; c < link->collision_array.size(); ++c) {
      const auto& collision = link->collision_array[c];
      const std::string field = absl::StrCat("link '", name, "': collision[", c, "]");
      if (collision == nullptr || collision->geometry == nullptr) {
        return absl::InvalidArgumentError(absl::StrCat(field, ": no geometry"));
      }
      auto X_LG = ToIsometry(collision->origin, field);
      if (!X_LG.ok()) return X_LG.status();
      auto shape = ToShape(*collision->geometry, field, meshes, mesh_cache, options, model);
      if (!shape.ok()) return shape.status();
      const auto& [index, X_AL] = anchor.at(name);
      model.geometry.push_back({index, *std::move(shape), X_AL * *X_LG});
      ++geometry_count[name];
    }
  }

  if (!options.srdf_xml.empty()) {
    auto pairs = ParseSrdfDisabledPairs(options.srdf_xml);
    if (!pairs.ok()) return pairs.status();
    std::set<std::pair<std::string, std::string>> disabled;
    for (const auto& [a, b] : *pairs) {
      if (urdf.getLink(a) == nullptr || urdf.getLink(b) == nullptr) {
        model.warnings.push_back(absl::StrCat("srdf: disable_collisions ", a, " / ", b,
                                              ": not a link of this URDF; ignored"));
        continue;
      }
      disabled.insert({a, b});
      disabled.insert({b, a});
    }
    // A chain-link pair is skipped only if the SRDF disables every pair of links with
    // geometry that ride on them: merging links must never hide a collision.
    std::map<std::pair<int, int>, std::pair<int, int>> counts;  // (i, j) -> (pairs, disabled)
    for (const auto& [a, na] : geometry_count) {
      for (const auto& [b, nb] : geometry_count) {
        const int ia = anchor.at(a).first;
        const int ib = anchor.at(b).first;
        if (ia >= ib) continue;
        auto& [total, off] = counts[{ia, ib}];
        ++total;
        if (disabled.count({a, b}) > 0) ++off;
      }
    }
    for (const auto& [pair, tally] : counts) {
      if (tally.first == tally.second) model.disabled_pairs.push_back(pair);
    }
  }
  return model;
}

absl::StatusOr<std::vector<std::string>> CollisionMeshUris(const std::string& urdf_xml) {
  TASKSEQ_ASSIGN_OR_RETURN(const urdf::ModelInterfaceSharedPtr model, ParseUrdf(urdf_xml));
  std::vector<std::string> uris;
  std::set<std::string> seen;
  std::vector<urdf::LinkSharedPtr> links;
  model->getLinks(links);
  for (const urdf::LinkSharedPtr& link : links) {
    for (const urdf::CollisionSharedPtr& c : link->collision_array) {
      if (c == nullptr || c->geometry == nullptr || c->geometry->type != urdf::Geometry::MESH) {
        continue;
      }
      const std::string& uri = static_cast<const urdf::Mesh&>(*c->geometry).filename;
      if (seen.insert(uri).second) uris.push_back(uri);
    }
  }
  return uris;
}

absl::StatusOr<RobotModel> LoadUrdfFile(const std::filesystem::path& urdf_path,
                                        const UrdfOptions& options) {
  TASKSEQ_ASSIGN_OR_RETURN(
      const std::string text,
      common::ReadRegularFile(urdf_path, kMaxUrdfBytes,
                              absl::StrCat("urdf '", urdf_path.string(), "'")));
  const DirectoryMeshSource meshes(urdf_path.parent_path().empty() ? "." : urdf_path.parent_path());
  return LoadUrdf(text, meshes, options);
}

}  // namespace taskseq::model
