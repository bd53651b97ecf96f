#include "core/model/mesh_loader.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

#include <array>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "core/model/collada_check.h"

namespace taskseq::model {

namespace {

// The index of each distinct vertex position: the welded mesh's vertices.
using VertexIndex = absl::flat_hash_map<std::array<double, 3>, int>;

// Appends the meshes of `node`, whose frame is X in the file frame, and of its children,
// with each vertex position stored once. assimp's own joining keeps a position apart for
// each normal it carries (an STL file's every corner has its face's), and took four fifths
// of loading the UR5's meshes.
void Collect(const aiScene& scene, const aiNode& node, const aiMatrix4x4& X,
             const Eigen::Vector3d& scale, VertexIndex& index, collision::TriangleMesh& out) {
  std::vector<int> welded;
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    welded.resize(mesh.mNumVertices);
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D p = X * mesh.mVertices[v];
      const Eigen::Vector3d q(p.x * scale.x(), p.y * scale.y(), p.z * scale.z());
      const auto [at, added] =
          index.try_emplace({q.x(), q.y(), q.z()}, static_cast<int>(out.vertices.size()));
      if (added) out.vertices.push_back(q);
      welded[v] = at->second;
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // Points and lines carry no volume.
      out.triangles.push_back(
          {welded[face.mIndices[0]], welded[face.mIndices[1]], welded[face.mIndices[2]]});
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) {
    const aiNode& child = *node.mChildren[c];
    Collect(scene, child, X * child.mTransformation, scale, index, out);
  }
}

}  // namespace

bool IsSupportedMeshFormat(absl::string_view extension) {
  const std::string ext = absl::AsciiStrToLower(extension);
  return ext == "stl" || ext == "obj" || IsColladaFormat(ext);
}

bool IsColladaFormat(absl::string_view extension) {
  return absl::EqualsIgnoreCase(extension, "dae");
}

absl::StatusOr<std::shared_ptr<const collision::TriangleMesh>> ParseMesh(
    const MeshFile& file, const Eigen::Vector3d& scale) {
  if (!scale.allFinite() || (scale.array() == 0).any()) {
    return absl::InvalidArgumentError(
        absl::StrCat("mesh '", file.key, "': scale must be finite and non-zero"));
  }
  // Only the formats robot descriptions use: each importer assimp runs on a client's bytes
  // is code that can fail on them: in fuzz_robot_upload Debian's assimp aborted the process
  // on an OFF file with a face past its vertices, and read a 498-byte PLY file for minutes.
  if (!IsSupportedMeshFormat(file.extension)) {
    return absl::InvalidArgumentError(absl::StrCat("mesh '", file.key, "': format '",
                                                   file.extension, "' is not read (",
                                                   kSupportedMeshFormats, ")"));
  }
  if (IsColladaFormat(file.extension)) {
    const absl::Status numbers =
        CheckColladaNumbers(file.bytes, absl::StrCat("mesh '", file.key, "'"));
    if (!numbers.ok()) return numbers;
  }
  Assimp::Importer importer;
  // Validation first: it refuses what the later steps would assert on (faces that name
  // vertices a mesh does not have), as an error rather than an abort.
  const aiScene* scene = importer.ReadFileFromMemory(
      file.bytes.data(), file.bytes.size(),
      aiProcess_ValidateDataStructure | aiProcess_Triangulate | aiProcess_SortByPType,
      file.extension.c_str());
  if (scene == nullptr || scene->mRootNode == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat("mesh '", file.key, "': cannot read: ", importer.GetErrorString()));
  }
  auto mesh = std::make_shared<collision::TriangleMesh>();
  VertexIndex index;
  // The root's transform is skipped (see the header).
  Collect(*scene, *scene->mRootNode, aiMatrix4x4(), scale, index, *mesh);
  if (mesh->triangles.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("mesh '", file.key, "': no triangles"));
  }
  for (const auto& v : mesh->vertices) {
    if (!v.allFinite()) {
      return absl::InvalidArgumentError(
          absl::StrCat("mesh '", file.key, "': non-finite vertex coordinates"));
    }
  }
  return mesh;
}

}  // namespace taskseq::model
