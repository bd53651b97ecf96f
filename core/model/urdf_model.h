#pragma once

/// @file
/// A robot model from URDF: the serial chain from a base link to a tip link, the collision
/// geometry of every link (primitives and meshes) fixed to the chain link that carries it,
/// and the self-collision pairs an SRDF disables. Frames: W the URDF's root link, B the
/// base link, L a chain link, T the tip link.

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include "absl/status/statusor.h"

#include "core/collision/shape.h"
#include "core/kinematics/serial_chain.h"
#include "core/model/mesh_source.h"

namespace taskseq::model {

/// What to take from the URDF.
struct UrdfOptions {
  std::string base_link;  ///< Empty: the root link.
  std::string tip_link;   ///< Empty: "tool0" when the URDF has one.
  std::string srdf_xml;   ///< Empty: no SRDF.
  /// Whether COLLADA (.dae) collision meshes are read. assimp's COLLADA importer is not safe
  /// on hostile bytes (it crashed and ran out of memory on small edited files), so a server
  /// reads them only when told its uploads are trusted.
  bool read_collada = true;
};

/// The loaded model. Links off the chain ride on the chain link above them; movable joints
/// off the chain (fingers) are held at 0, or the nearest limit, with a warning.
struct RobotModel {
  std::string name;
  kinematics::SerialChain chain;
  Eigen::Isometry3d X_WB;               ///< The base in the root frame (fixed joints only).
  std::vector<std::string> link_names;  ///< Chain links: [0] the base, [i] after joint i.
  std::vector<collision::LinkGeometry> geometry;
  std::vector<std::pair<int, int>> disabled_pairs;  ///< Chain-link index pairs.
  std::vector<std::string> warnings;
  int num_meshes = 0;     ///< Distinct mesh files (by URI and scale) read.
  int num_triangles = 0;  ///< Over all mesh geometry.
};

/// Parses `urdf_xml`, reading meshes through `meshes`. InvalidArgument names the element
/// ("link 'forearm': collision[0]: mesh 'package://m/x.stl': no such file ...",
/// "tip_link 'flange' is not below base_link 'base'"); NotFound for a missing mesh;
/// ResourceExhausted over kMaxRobotTriangles.
absl::StatusOr<RobotModel> LoadUrdf(const std::string& urdf_xml, const MeshSource& meshes,
                                    const UrdfOptions& options);

/// The mesh URIs the URDF's collision geometry names, each once, in link order (what must
/// be uploaded with it). InvalidArgument for malformed XML.
absl::StatusOr<std::vector<std::string>> CollisionMeshUris(const std::string& urdf_xml);

/// Most mesh triangles a robot's collision geometry may have, over all its links (a mesh
/// two links share counts twice). One collision check cannot be interrupted, and its time
/// grows with them; the shipped robots have 3,472 (Panda) to 104,185 (UR5 with a gripper).
inline constexpr int kMaxRobotTriangles = 1'000'000;

/// Largest URDF file LoadUrdfFile reads [bytes].
inline constexpr size_t kMaxUrdfBytes = size_t{64} << 20;

/// Reads the URDF file (a regular file of at most kMaxUrdfBytes) and its meshes from the
/// file's folder (the model root).
absl::StatusOr<RobotModel> LoadUrdfFile(const std::filesystem::path& urdf_path,
                                        const UrdfOptions& options);

}  // namespace taskseq::model
