#pragma once

/// @file
/// Triangle meshes from STL, DAE (COLLADA), or OBJ bytes, through assimp.

#include <memory>

#include <Eigen/Core>
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

#include "core/collision/shape.h"
#include "core/model/mesh_source.h"

namespace taskseq::model {

/// The mesh formats ParseMesh reads, for messages.
inline constexpr char kSupportedMeshFormats[] = "STL, COLLADA .dae, OBJ";

/// Whether ParseMesh reads files of `extension` ("stl", "DAE"; any case).
bool IsSupportedMeshFormat(absl::string_view extension);

/// Whether `extension` (any case) names a COLLADA file.
bool IsColladaFormat(absl::string_view extension);

/// All triangles of `file`, scaled per axis, in the file's frame (z up: the root node's
/// transform, through which assimp turns z-up COLLADA files y-up, is ignored, as ROS does).
/// InvalidArgument names the file and assimp's reason; empty meshes and formats outside
/// kSupportedMeshFormats are errors.
absl::StatusOr<std::shared_ptr<const collision::TriangleMesh>> ParseMesh(
    const MeshFile& file, const Eigen::Vector3d& scale = Eigen::Vector3d::Ones());

}  // namespace taskseq::model
