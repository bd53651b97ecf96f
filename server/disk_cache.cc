#include "server/disk_cache.h"

#include <unistd.h>

#include <atomic>
#include <cstring>
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "server/content_hash.h"

namespace taskseq::server {

namespace {

constexpr char kMagic[8] = {'T', 'S', 'Q', 'C', 'A', 'C', 'H', '1'};

}  // namespace

absl::Status WriteCacheFile(const std::filesystem::path& path, const std::string& bytes) {
  static std::atomic<uint64_t> counter{0};
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  if (ec) {
    return absl::InternalError(
        absl::StrCat("cache: cannot create '", path.parent_path().string(), "': ", ec.message()));
  }
  const std::filesystem::path tmp =
      absl::StrCat(path.string(), ".tmp.", getpid(), ".", counter.fetch_add(1));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    const uint64_t sum = Fnv1a64(bytes);
    const uint64_t size = bytes.size();
    out.write(kMagic, sizeof(kMagic));
    out.write(reinterpret_cast<const char*>(&size), sizeof(size));
    out.write(reinterpret_cast<const char*>(&sum), sizeof(sum));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      std::filesystem::remove(tmp, ec);
      return absl::InternalError(absl::StrCat("cache: cannot write '", tmp.string(), "'"));
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return absl::InternalError(absl::StrCat("cache: cannot rename to '", path.string(), "'"));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> ReadCacheFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cache: no file '", path.string(), "'"));
  std::stringstream text;
  text << in.rdbuf();
  const std::string data = text.str();
  constexpr size_t kHeader = sizeof(kMagic) + 2 * sizeof(uint64_t);
  const auto corrupt = [&](const char* why) {
    return absl::DataLossError(absl::StrCat("cache: '", path.string(), "' is ", why));
  };
  if (data.size() < kHeader || std::memcmp(data.data(), kMagic, sizeof(kMagic)) != 0) {
    return corrupt("not a cache file (or truncated)");
  }
  uint64_t size = 0;
  uint64_t sum = 0;
  std::memcpy(&size, data.data() + sizeof(kMagic), sizeof(size));
  std::memcpy(&sum, data.data() + sizeof(kMagic) + sizeof(size), sizeof(sum));
  if (size != data.size() - kHeader) return corrupt("truncated");
  std::string bytes = data.substr(kHeader);
  if (Fnv1a64(bytes) != sum) return corrupt("corrupt (checksum mismatch)");
  return bytes;
}

}  // namespace taskseq::server
