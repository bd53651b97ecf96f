#pragma once

/// @file
/// Where a robot model's mesh files come from: a directory on disk (the model root), or
/// files uploaded with the model. Either way a URI resolves only inside the model: paths
/// that escape it are errors, never reads.

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace taskseq::model {

/// The largest mesh file a model may name [bytes]; robots' collision meshes are a few MiB.
inline constexpr size_t kMaxMeshBytes = size_t{64} << 20;

/// A mesh file's bytes and the extension that tells its format ("stl", "dae", "obj").
struct MeshFile {
  std::string key;  ///< The resolved path, relative to the model root; identifies the file.
  std::string extension;
  std::string bytes;
};

/// Resolves the URIs a URDF names ("package://NAME/meshes/a.stl", "package://meshes/a.stl",
/// "file:///...", "meshes/a.stl") to file contents. Thread-safe.
class MeshSource {
 public:
  virtual ~MeshSource() = default;
  /// NotFound for a missing file, InvalidArgument for a URI that escapes the model.
  virtual absl::StatusOr<MeshFile> Read(absl::string_view uri) const = 0;
};

/// The candidate model-relative paths of a URI, most likely first: "package://NAME/x" gives
/// "NAME/x" then "x"; "package://x" gives "x"; "file://p" and plain paths give "p". Paths
/// are lexically normalised; InvalidArgument if one is absolute or climbs out with "..".
absl::StatusOr<std::vector<std::string>> CandidateModelPaths(absl::string_view uri);

/// Mesh files under a root directory (by default the URDF's folder).
class DirectoryMeshSource final : public MeshSource {
 public:
  explicit DirectoryMeshSource(const std::filesystem::path& root);
  absl::StatusOr<MeshFile> Read(absl::string_view uri) const override;

 private:
  std::filesystem::path root_;  // Canonical.
};

/// Mesh files uploaded with a model, keyed by their model-relative path.
class InMemoryMeshSource final : public MeshSource {
 public:
  explicit InMemoryMeshSource(const std::map<std::string, std::string>& files);
  absl::StatusOr<MeshFile> Read(absl::string_view uri) const override;

 private:
  std::map<std::string, std::string> files_;  // Normalised key -> bytes.
};

}  // namespace taskseq::model
