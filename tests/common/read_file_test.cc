#include "core/common/read_file.h"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/scratch_dir.h"

namespace taskseq::common {
namespace {

namespace fs = std::filesystem;

class ReadFileTest : public ::testing::Test {
 protected:
  ScratchDir dir_;
};

TEST_F(ReadFileTest, AFileWithinTheBoundIsReadWhole) {
  std::ofstream(dir_ / "a.urdf") << "<robot/>";
  const auto bytes = ReadRegularFile(dir_ / "a.urdf", 8, "robot.urdf.path 'a.urdf'");
  ASSERT_TRUE(bytes.ok()) << bytes.status();
  EXPECT_EQ(*bytes, "<robot/>");
}

TEST_F(ReadFileTest, ALinkIsFollowedUnlessRefused) {
  std::ofstream(dir_ / "a.bin") << "data";
  fs::create_symlink(dir_ / "a.bin", dir_ / "link.bin");
  const auto followed = ReadRegularFile(dir_ / "link.bin", 8, "x");
  ASSERT_TRUE(followed.ok()) << followed.status();
  EXPECT_EQ(*followed, "data");
  const auto refused =
      ReadRegularFile(dir_ / "link.bin", 8, "cache: 'link.bin'", FinalLink::kRefuse);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(refused.status().message(), "cache: 'link.bin': is a link, not a file");
  EXPECT_TRUE(ReadRegularFile(dir_ / "a.bin", 8, "x", FinalLink::kRefuse).ok());
}

TEST_F(ReadFileTest, LargerThanTheBoundIsRefusedBeforeReading) {
  std::ofstream(dir_ / "a.urdf") << "<robot/>";
  const auto bytes = ReadRegularFile(dir_ / "a.urdf", 7, "robot.urdf.path 'a.urdf'");
  EXPECT_EQ(bytes.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(bytes.status().message(),
            "robot.urdf.path 'a.urdf': 8 bytes, more than it may have (7 bytes)");
}

TEST_F(ReadFileTest, AFifoAFolderAndADeviceAreRefusedAtOnce) {
  // Opening a FIFO for reading blocks until a writer comes; it once wedged a solve.
  ASSERT_EQ(mkfifo((dir_ / "fifo").c_str(), 0600), 0);
  EXPECT_EQ(ReadRegularFile(dir_ / "fifo", 1 << 20, "x").status().message(),
            "x: is not a regular file");
  EXPECT_EQ(ReadRegularFile(dir_.path(), 1 << 20, "x").status().message(),
            "x: is a folder, not a file");
  fs::create_symlink("/dev/zero", dir_ / "zero");
  EXPECT_EQ(ReadRegularFile(dir_ / "zero", 1 << 20, "x").status().message(),
            "x: is not a regular file");
}

TEST_F(ReadFileTest, AMissingFileIsNotFoundAndANulInThePathIsRefused) {
  EXPECT_EQ(ReadRegularFile(dir_ / "none", 1, "x").status().code(), absl::StatusCode::kNotFound);
  std::ofstream(dir_ / "arm.urdf") << "<robot/>";
  // "arm.urdf\0.txt" would open arm.urdf.
  const std::string with_nul = (dir_ / "arm.urdf").string() + std::string(1, '\0') + ".txt";
  const auto bytes = ReadRegularFile(fs::path(with_nul), 1 << 20, "x");
  EXPECT_EQ(bytes.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(bytes.status().message(), "x: the path holds a NUL byte");
}

}  // namespace
}  // namespace taskseq::common
