#include "server/data_dir.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace pmf::server {
namespace {

using ::testing::HasSubstr;
using ::testing::UnorderedElementsAre;
namespace fs = std::filesystem;

class DataDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("pmf-data-dir-test-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static void WriteFile(const fs::path& file, const std::string& text) {
    fs::create_directories(file.parent_path());
    std::ofstream(file, std::ios::binary) << text;
  }

  fs::path dir_;
};

TEST_F(DataDirTest, IsCreatedPrivate) {
  ASSERT_TRUE(EnsurePrivateDir(dir_ / "pmf").ok());
  struct stat info {};
  ASSERT_EQ(::stat((dir_ / "pmf").c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0700);
}

TEST_F(DataDirTest, OneLockAtATime) {
  ASSERT_TRUE(EnsurePrivateDir(dir_).ok());
  auto first = DataDirLock::Acquire(dir_);
  ASSERT_TRUE(first.ok()) << first.status();
  const auto second = DataDirLock::Acquire(dir_);
  EXPECT_EQ(second.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(second.status().message(), HasSubstr("another pmf-server is using"));
  { const DataDirLock released = *std::move(first); }
  EXPECT_TRUE(DataDirLock::Acquire(dir_).ok()) << "free again once the holder is gone";
}

TEST_F(DataDirTest, WipeErasesTheGalleryAndTargetModelsOnly) {
  ASSERT_TRUE(EnsurePrivateDir(dir_).ok());
  WriteFile(dir_ / "faces.db", "ada-embedding");
  WriteFile(dir_ / "faces.db-wal", "ada-thumbnail");
  WriteFile(dir_ / "targets" / "m1.model", "sift");
  WriteFile(dir_ / "targets" / "m1.info", "name");
  WriteFile(dir_ / "notes.txt", "not ours");
  const auto erased = WipeDataDir(dir_, {});
  ASSERT_TRUE(erased.ok()) << erased.status();
  EXPECT_THAT(*erased,
              UnorderedElementsAre(dir_ / "faces.db", dir_ / "faces.db-wal",
                                   dir_ / "targets" / "m1.model", dir_ / "targets" / "m1.info"));
  EXPECT_FALSE(fs::exists(dir_ / "faces.db"));
  EXPECT_FALSE(fs::exists(dir_ / "faces.db-wal"));
  EXPECT_FALSE(fs::exists(dir_ / "targets"));
  EXPECT_TRUE(fs::exists(dir_ / "notes.txt")) << "files pmf did not write stay";
  const auto again = WipeDataDir(dir_, {});
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->empty());
}

TEST_F(DataDirTest, WipeIsRefusedWhileAServerHoldsTheDir) {
  ASSERT_TRUE(EnsurePrivateDir(dir_).ok());
  WriteFile(dir_ / "faces.db", "ada-embedding");
  const auto lock = DataDirLock::Acquire(dir_);
  ASSERT_TRUE(lock.ok());
  const auto erased = WipeDataDir(dir_, {});
  EXPECT_EQ(erased.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_TRUE(fs::exists(dir_ / "faces.db"));
}

TEST_F(DataDirTest, WipeOfAMissingDirErasesNothing) {
  const auto erased = WipeDataDir(dir_ / "never-made", {});
  ASSERT_TRUE(erased.ok());
  EXPECT_TRUE(erased->empty());
  EXPECT_FALSE(fs::exists(dir_ / "never-made"));
}

}  // namespace
}  // namespace pmf::server
