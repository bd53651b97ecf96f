#include "server/disk_cache.h"

#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "server/content_hash.h"
#include "tests/scratch_dir.h"

namespace taskseq::server {
namespace {

namespace fs = std::filesystem;

constexpr size_t kMaxBytes = 1 << 20;

TEST(DiskCacheTest, WhatIsWrittenIsReadBackAndAbsenceIsNotFound) {
  const ScratchDir dir;
  const std::string bytes("roadmap\0bytes", 13);
  ASSERT_TRUE(WriteCacheFile(dir / "a" / "x.bin", bytes).ok());
  const auto read = ReadCacheFile(dir / "a" / "x.bin", kMaxBytes);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(*read, bytes);
  EXPECT_EQ(ReadCacheFile(dir / "missing.bin", kMaxBytes).status().code(),
            absl::StatusCode::kNotFound);
}

TEST(DiskCacheTest, ATruncatedOrCorruptFileIsDataLossNeverTrusted) {
  const ScratchDir dir;
  const fs::path path = dir / "x.bin";
  ASSERT_TRUE(WriteCacheFile(path, std::string(1000, 'r')).ok());
  const auto size = fs::file_size(path);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(size / 2));
    f.put('X');
  }
  EXPECT_EQ(ReadCacheFile(path, kMaxBytes).status().code(), absl::StatusCode::kDataLoss);
  fs::resize_file(path, size / 3);
  EXPECT_EQ(ReadCacheFile(path, kMaxBytes).status().code(), absl::StatusCode::kDataLoss);
}

TEST(ContentHashTest, SameBytesSameIdOtherBytesOtherId) {
  EXPECT_EQ(ContentHash("urdf"), ContentHash("urdf"));
  EXPECT_NE(ContentHash("urdf"), ContentHash("urdg"));
  EXPECT_EQ(ContentHash("").size(), 32u);
  EXPECT_EQ(ContentHash("x").find_first_not_of("0123456789abcdef"), std::string::npos);
  // FIPS 180-2's example "abc": SHA-256 ba7816bf 8f01cfea ...
  EXPECT_EQ(ContentHash("abc"), "ba7816bf8f01cfea414140de5dae2223");
  EXPECT_EQ(Sha256("abc").size(), 32u);
}

TEST(DiskCacheTest, ALinkOrSomethingElseThanAFileIsNeverRead) {
  const ScratchDir dir;
  ASSERT_TRUE(WriteCacheFile(dir / "real.bin", "roadmap").ok());
  fs::create_symlink(dir / "real.bin", dir / "link.bin");
  const auto link = ReadCacheFile(dir / "link.bin", kMaxBytes);
  EXPECT_EQ(link.status().code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(std::string(link.status().message()), ::testing::HasSubstr("is a link"));
  fs::create_symlink(dir / "gone.bin", dir / "dangling.bin");
  EXPECT_EQ(ReadCacheFile(dir / "dangling.bin", kMaxBytes).status().code(),
            absl::StatusCode::kDataLoss);
  fs::create_symlink("/dev/zero", dir / "zero.bin");
  EXPECT_EQ(ReadCacheFile(dir / "zero.bin", kMaxBytes).status().code(),
            absl::StatusCode::kDataLoss);
  fs::create_directory(dir / "folder.bin");
  EXPECT_EQ(ReadCacheFile(dir / "folder.bin", kMaxBytes).status().code(),
            absl::StatusCode::kDataLoss);
}

TEST(DiskCacheTest, AFileLargerThanTheBoundIsDataLoss) {
  const ScratchDir dir;
  ASSERT_TRUE(WriteCacheFile(dir / "x.bin", std::string(kMaxBytes + 1, 'r')).ok());
  const auto read = ReadCacheFile(dir / "x.bin", kMaxBytes);
  EXPECT_EQ(read.status().code(), absl::StatusCode::kDataLoss) << read.status();
  EXPECT_TRUE(ReadCacheFile(dir / "x.bin", kMaxBytes + 1).ok());
}

TEST(DiskCacheTest, WritingOverAPlantedLinkReplacesTheLinkNotItsTarget) {
  const ScratchDir dir;
  const fs::path victim = dir / "victim.txt";
  std::ofstream(victim) << "precious";
  fs::create_symlink(victim, dir / "x.bin");
  ASSERT_TRUE(WriteCacheFile(dir / "x.bin", "roadmap").ok());
  std::ifstream in(victim);
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "precious");
  EXPECT_FALSE(fs::is_symlink(dir / "x.bin"));
  EXPECT_EQ(*ReadCacheFile(dir / "x.bin", kMaxBytes), "roadmap");
}

}  // namespace
}  // namespace taskseq::server
