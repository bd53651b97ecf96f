#include "core/model/mesh_source.h"

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "core/common/read_file.h"

namespace taskseq::model {

namespace fs = std::filesystem;

namespace {

std::string ExtensionOf(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  return absl::AsciiStrToLower(ext);
}

// A relative path without "." or ".." parts, or an error if it would leave the root.
absl::StatusOr<std::string> NormaliseRelative(absl::string_view uri, absl::string_view path) {
  const fs::path p{std::string(path)};
  if (p.is_absolute() || p.has_root_name() || p.has_root_directory()) {
    return absl::InvalidArgumentError(
        absl::StrCat("mesh '", uri, "': absolute paths are outside the model root"));
  }
  const fs::path normal = p.lexically_normal();
  if (normal.empty() || normal == ".") {
    return absl::InvalidArgumentError(absl::StrCat("mesh '", uri, "': empty path"));
  }
  for (const fs::path& part : normal) {
    if (part == "..") {
      return absl::InvalidArgumentError(
          absl::StrCat("mesh '", uri, "': the path escapes the model root"));
    }
  }
  return normal.generic_string();
}

}  // namespace

absl::StatusOr<std::vector<std::string>> CandidateModelPaths(absl::string_view uri) {
  std::vector<std::string> out;
  absl::string_view rest = uri;
  if (absl::ConsumePrefix(&rest, "package://")) {
    auto all = NormaliseRelative(uri, rest);
    if (!all.ok()) return all.status();
    out.push_back(*all);
    const size_t slash = all->find('/');
    if (slash != std::string::npos) out.push_back(all->substr(slash + 1));
    return out;
  }
  if (absl::ConsumePrefix(&rest, "file://")) {
    return absl::InvalidArgumentError(
        absl::StrCat("mesh '", uri, "': file:// URIs are outside the model root"));
  }
  if (absl::StrContains(rest, "://")) {
    return absl::InvalidArgumentError(absl::StrCat("mesh '", uri, "': unsupported URI scheme"));
  }
  auto path = NormaliseRelative(uri, rest);
  if (!path.ok()) return path.status();
  out.push_back(*path);
  return out;
}

DirectoryMeshSource::DirectoryMeshSource(const fs::path& root) {
  std::error_code ec;
  root_ = fs::weakly_canonical(root, ec);
  if (ec) root_ = root.lexically_normal();
}

absl::StatusOr<MeshFile> DirectoryMeshSource::Read(absl::string_view uri) const {
  auto candidates = CandidateModelPaths(uri);
  if (!candidates.ok()) return candidates.status();
  for (const std::string& relative : *candidates) {
    std::error_code ec;
    const fs::path full = fs::weakly_canonical(root_ / relative, ec);
    if (ec || !fs::is_regular_file(full, ec)) continue;
    // Symbolic links may still point out of the root.
    const fs::path inside = full.lexically_relative(root_);
    if (inside.empty() || *inside.begin() == "..") {
      return absl::InvalidArgumentError(
          absl::StrCat("mesh '", uri, "': resolves outside the model root"));
    }
    auto bytes = common::ReadRegularFile(full, kMaxMeshBytes, absl::StrCat("mesh '", uri, "'"));
    if (!bytes.ok() && bytes.status().code() == absl::StatusCode::kNotFound) continue;
    if (!bytes.ok()) return bytes.status();
    return MeshFile{relative, ExtensionOf(relative), *std::move(bytes)};
  }
  return absl::NotFoundError(absl::StrCat("mesh '", uri, "': no such file in the model root"));
}

InMemoryMeshSource::InMemoryMeshSource(const std::map<std::string, std::string>& files) {
  for (const auto& [key, bytes] : files) {
    auto normal = NormaliseRelative(key, key);
    files_[normal.ok() ? *normal : key] = bytes;
  }
}

absl::StatusOr<MeshFile> InMemoryMeshSource::Read(absl::string_view uri) const {
  auto candidates = CandidateModelPaths(uri);
  if (!candidates.ok()) return candidates.status();
  for (const std::string& relative : *candidates) {
    auto it = files_.find(relative);
    if (it == files_.end()) continue;
    if (it->second.size() > kMaxMeshBytes) {
      return absl::InvalidArgumentError(absl::StrCat("mesh '", uri, "': ", it->second.size(),
                                                     " bytes, more than a mesh may have (",
                                                     kMaxMeshBytes >> 20, " MiB)"));
    }
    return MeshFile{relative, ExtensionOf(relative), it->second};
  }
  return absl::NotFoundError(absl::StrCat("mesh '", uri, "': not among the uploaded files"));
}

}  // namespace taskseq::model
