// libFuzzer target: a cache file as the server reads it back (server::ReadCacheFile), whose
// bytes anyone who can write a shared cache folder controls: its magic, length and SHA-256
// framing. Each input is written to one file in a private folder and read back. When its
// first byte is odd it is written by WriteCacheFile instead, and must read back as it was.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "server/disk_cache.h"

namespace {

const std::filesystem::path& Folder() {
  static const auto* folder = [] {
    std::string name = (std::filesystem::temp_directory_path() / "fuzz_cache_file.XXXXXX").string();
    if (mkdtemp(name.data()) == nullptr) std::abort();
    return new std::filesystem::path(name);
  }();
  return *folder;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::filesystem::path file = Folder() / "x.robot";
  const std::string input(reinterpret_cast<const char*>(data), size);
  if (size > 0 && (data[0] & 1) == 1) {
    if (!taskseq::server::WriteCacheFile(file, input).ok()) std::abort();
    const auto back = taskseq::server::ReadCacheFile(file, 1 << 20);
    if (!back.ok() || *back != input) std::abort();
    return 0;
  } else {
    std::FILE* f = std::fopen(file.c_str(), "wb");
    if (f == nullptr) return 0;
    std::fwrite(input.data(), 1, input.size(), f);
    std::fclose(f);
  }
  (void)taskseq::server::ReadCacheFile(file, 1 << 20);
  return 0;
}
