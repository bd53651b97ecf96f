#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

#include <gtest/gtest.h>

namespace taskseq {

/// A fresh, empty folder for the running test, removed with everything in it when the
/// ScratchDir goes out of scope, also when an assertion returns early. ctest runs each test
/// as a process of its own, side by side, and two test runs can share a machine, so the
/// name carries the test's name and the process id: no two tests ever meet in one folder.
class ScratchDir {
 public:
  /// Makes the running test's folder, empty.
  ScratchDir()
      : path_(std::filesystem::temp_directory_path() /
              ("taskseq_" + TestName() + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  // A destructor must not throw: a folder that cannot be removed is left behind.
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }

  /// The folder.
  const std::filesystem::path& path() const { return path_; }
  /// `name` inside the folder.
  std::filesystem::path operator/(const std::filesystem::path& name) const { return path_ / name; }

 private:
  // "Suite.Test", with the '/' of parameterised names made a plain character.
  static std::string TestName() {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name =
        info == nullptr ? "no_test" : std::string(info->test_suite_name()) + "." + info->name();
    for (char& c : name) {
      if (c == '/') c = '_';
    }
    return name;
  }

  std::filesystem::path path_;
};

}  // namespace taskseq
