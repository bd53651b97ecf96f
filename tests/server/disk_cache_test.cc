#include "server/disk_cache.h"

#include <fstream>

#include <gtest/gtest.h>

#include "server/content_hash.h"

namespace taskseq::server {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  fs::path dir = fs::temp_directory_path() / ("taskseq_disk_cache_test_" + name);
  fs::remove_all(dir);
  return dir;
}

TEST(DiskCacheTest, WhatIsWrittenIsReadBackAndAbsenceIsNotFound) {
  const fs::path dir = FreshDir("roundtrip");
  const std::string bytes("roadmap\0bytes", 13);
  ASSERT_TRUE(WriteCacheFile(dir / "a" / "x.bin", bytes).ok());
  const auto read = ReadCacheFile(dir / "a" / "x.bin");
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(*read, bytes);
  EXPECT_EQ(ReadCacheFile(dir / "missing.bin").status().code(), absl::StatusCode::kNotFound);
  fs::remove_all(dir);
}

TEST(DiskCacheTest, ATruncatedOrCorruptFileIsDataLossNeverTrusted) {
  const fs::path dir = FreshDir("corrupt");
  const fs::path path = dir / "x.bin";
  ASSERT_TRUE(WriteCacheFile(path, std::string(1000, 'r')).ok());
  const auto size = fs::file_size(path);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(size / 2));
    f.put('X');
  }
  EXPECT_EQ(ReadCacheFile(path).status().code(), absl::StatusCode::kDataLoss);
  fs::resize_file(path, size / 3);
  EXPECT_EQ(ReadCacheFile(path).status().code(), absl::StatusCode::kDataLoss);
  fs::remove_all(dir);
}

TEST(ContentHashTest, SameBytesSameIdOtherBytesOtherId) {
  EXPECT_EQ(ContentHash("urdf"), ContentHash("urdf"));
  EXPECT_NE(ContentHash("urdf"), ContentHash("urdg"));
  EXPECT_EQ(ContentHash("").size(), 32u);
  EXPECT_EQ(ContentHash("x").find_first_not_of("0123456789abcdef"), std::string::npos);
  // FNV-1a's published test value for "a".
  EXPECT_EQ(Fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
}

}  // namespace
}  // namespace taskseq::server
