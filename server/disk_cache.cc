#include "server/disk_cache.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/common/read_file.h"
#include "server/content_hash.h"

namespace taskseq::server {

namespace {

constexpr char kMagic[8] = {'T', 'S', 'Q', 'C', 'A', 'C', 'H', '2'};
constexpr size_t kDigestBytes = 32;  // SHA-256
constexpr size_t kHeader = sizeof(kMagic) + sizeof(uint64_t) + kDigestBytes;

// A name no one else can guess, so that no one can plant a file or link there first.
std::string RandomSuffix() {
  static thread_local std::random_device device;
  return absl::StrFormat("%08x%08x", device(), device());
}

// Writes all of `bytes` to `fd`.
bool WriteAll(int fd, const char* bytes, size_t size) {
  while (size > 0) {
    const ssize_t n = write(fd, bytes, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    bytes += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}

}  // namespace

absl::Status WriteCacheFile(const std::filesystem::path& path, const std::string& bytes) {
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  if (ec) {
    return absl::InternalError(absl::StrCat("cache: cannot create the folder of '",
                                            path.filename().string(), "': ", ec.message()));
  }
  const std::filesystem::path tmp = absl::StrCat(path.string(), ".tmp.", RandomSuffix());
  // O_EXCL | O_NOFOLLOW: a name someone planted (a file, or a link to a file of ours) fails
  // instead of being written through.
  const int fd = open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) {
    return absl::InternalError(absl::StrCat("cache: cannot create a file beside '",
                                            path.filename().string(), "': ", std::strerror(errno)));
  }
  const std::string digest = Sha256(bytes);
  const uint64_t size = bytes.size();
  const bool written = WriteAll(fd, kMagic, sizeof(kMagic)) &&
                       WriteAll(fd, reinterpret_cast<const char*>(&size), sizeof(size)) &&
                       WriteAll(fd, digest.data(), digest.size()) &&
                       WriteAll(fd, bytes.data(), bytes.size());
  const bool closed = close(fd) == 0;
  if (!written || !closed) {
    std::filesystem::remove(tmp, ec);
    return absl::InternalError(
        absl::StrCat("cache: cannot write beside '", path.filename().string(), "'"));
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return absl::InternalError(
        absl::StrCat("cache: cannot rename to '", path.filename().string(), "'"));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> ReadCacheFile(const std::filesystem::path& path, size_t max_bytes) {
  const std::string name = path.filename().string();
  const auto corrupt = [&](absl::string_view why) {
    return absl::DataLossError(absl::StrCat("cache: '", name, "' is ", why));
  };
  // Only what this server wrote: a regular file, not a link to somewhere else (refused by
  // the open itself, so no link can be planted between a check and the read).
  auto read = common::ReadRegularFile(
      path, max_bytes + kHeader, absl::StrCat("cache: '", name, "'"), common::FinalLink::kRefuse);
  if (absl::IsNotFound(read.status())) {
    return absl::NotFoundError(absl::StrCat("cache: no file '", name, "'"));
  }
  if (!read.ok()) return corrupt(read.status().message());
  const std::string& data = *read;
  if (data.size() < kHeader || std::memcmp(data.data(), kMagic, sizeof(kMagic)) != 0) {
    return corrupt("not a cache file (or truncated)");
  }
  uint64_t size = 0;
  std::memcpy(&size, data.data() + sizeof(kMagic), sizeof(size));
  if (size != data.size() - kHeader) return corrupt("truncated");
  std::string bytes = data.substr(kHeader);
  if (Sha256(bytes) != data.substr(sizeof(kMagic) + sizeof(size), kDigestBytes)) {
    return corrupt("corrupt (checksum mismatch)");
  }
  return bytes;
}

}  // namespace taskseq::server
