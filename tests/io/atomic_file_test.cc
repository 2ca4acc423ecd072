// Files written whole or not at all (io/atomic_file.h).
#include "dltsync/io/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace dltsync {
namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    // One directory per test: ctest runs them in parallel processes.
    dir_ = fs::temp_directory_path() /
           ("dltsync_atomic_file_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  size_t Entries() const { return static_cast<size_t>(std::distance(fs::directory_iterator(dir_), {})); }
  fs::path dir_;
};

TEST_F(AtomicFile, StreamedWriteReplacesTheTargetOnlyOnCommit) {
  const fs::path target = dir_ / "out.csv";
  std::ofstream(target) << "old";
  std::string error;
  {
    AtomicFileWriter writer;
    ASSERT_TRUE(writer.Open(target.string(), &error)) << error;
    ASSERT_TRUE(writer.Write("new,", &error));
    ASSERT_TRUE(writer.Write("content\n", &error));
    EXPECT_EQ(Read(target), "old") << "untouched until Commit";
    EXPECT_EQ(Entries(), 2u) << "the target and one temporary";
    ASSERT_TRUE(writer.Commit(&error)) << error;
  }
  EXPECT_EQ(Read(target), "new,content\n");
  EXPECT_EQ(Entries(), 1u);
}

TEST_F(AtomicFile, AbandonedWriteLeavesNoTemporary) {
  const fs::path target = dir_ / "out.csv";
  std::string error;
  {
    AtomicFileWriter writer;
    ASSERT_TRUE(writer.Open(target.string(), &error));
    ASSERT_TRUE(writer.Write("half a file", &error));
  }  // no Commit: a failure upstream
  EXPECT_EQ(Entries(), 0u);
  EXPECT_FALSE(WriteFileAtomically((dir_ / "no_such_dir" / "x.csv").string(), "x", &error));
  EXPECT_NE(error.find("no_such_dir"), std::string::npos) << error;
}

}  // namespace
}  // namespace dltsync
