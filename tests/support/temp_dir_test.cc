// support/temp_dir.h: unique folders per test and process, under $TMPDIR,
// removed at the end unless IMPACTFIT_KEEP_TEST_DIRS is set.
#include "support/temp_dir.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

namespace impactfit::test_support {
namespace {
namespace fs = std::filesystem;

// Sets an environment variable for the scope, restoring its former value.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = std::string(old);
    if (value != nullptr)
      ::setenv(name, value, 1);
    else
      ::unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_)
      ::setenv(name_, old_->c_str(), 1);
    else
      ::unsetenv(name_);
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(TempDirHelper, CreatesAnEmptyFolderNamedAfterTheTestAndProcess) {
  const ScopedEnv keep(kKeepTestDirsVariable, nullptr);
  const TempDir d;
  ASSERT_TRUE(fs::is_directory(d.path()));
  EXPECT_TRUE(fs::is_empty(d.path()));
  const std::string name = d.path().filename().string();
  const std::string prefix = "impactfit-TempDirHelper.CreatesAnEmptyFolderNamedAfterTheTestAndProcess-" +
                             std::to_string(::getpid()) + "-";
  EXPECT_EQ(name.rfind(prefix, 0), 0u) << name;
  EXPECT_EQ(name.size(), prefix.size() + 6) << name;  // the six characters mkdtemp chose
  EXPECT_EQ(d.path().parent_path(), TempRoot());
}

TEST(TempDirHelper, TwoFoldersOfOneTestDiffer) {
  const ScopedEnv keep(kKeepTestDirsVariable, nullptr);
  const TempDir a, b;
  EXPECT_NE(a.path(), b.path());
  std::ofstream(a / "x") << "a";
  EXPECT_FALSE(fs::exists(b / "x"));
}

TEST(TempDirHelper, RemovedWithItsContentAtTheEnd) {
  const ScopedEnv keep(kKeepTestDirsVariable, nullptr);
  fs::path p;
  {
    const TempDir d;
    p = d.path();
    fs::create_directories(d / "a" / "b");
    std::ofstream(d / "a" / "b" / "f.txt") << "text";
    fs::create_symlink("a", d / "link");
  }
  EXPECT_FALSE(fs::exists(fs::symlink_status(p)));
}

TEST(TempDirHelper, KeptWhenTheEnvironmentAsks) {
  fs::path p;
  {
    const ScopedEnv keep(kKeepTestDirsVariable, "1");
    const TempDir d;
    p = d.path();
    std::ofstream(d / "f.txt") << "text";
  }
  EXPECT_TRUE(fs::exists(p / "f.txt"));
  fs::remove_all(p);
  {
    const ScopedEnv keep(kKeepTestDirsVariable, "0");  // "0" does not keep
    const TempDir d;
    p = d.path();
  }
  EXPECT_FALSE(fs::exists(p));
}

TEST(TempDirHelper, LivesUnderTmpdir) {
  const ScopedEnv keep(kKeepTestDirsVariable, nullptr);
  const TempDir root("root");
  fs::path p;
  {
    const ScopedEnv tmp("TMPDIR", root.string().c_str());
    EXPECT_EQ(TempRoot(), root.path());
    const TempDir d;
    p = d.path();
    EXPECT_EQ(p.parent_path(), root.path());
  }
  EXPECT_FALSE(fs::exists(p));
  const ScopedEnv empty("TMPDIR", "");  // empty: as if unset
  EXPECT_FALSE(TempRoot().empty());
  EXPECT_NE(TempRoot(), root.path());
}

TEST(TempDirHelper, ExplicitTagNamesTheFolder) {
  const TempDir d("my_tag");
  EXPECT_EQ(d.path().filename().string().rfind("impactfit-my_tag-", 0), 0u) << d.path();
}

class TempDirNames : public ::testing::TestWithParam<int> {};

TEST_P(TempDirNames, ParameterisedTestNamesGiveOneFolderLevel) {
  const TempDir d;
  EXPECT_EQ(d.path().parent_path(), TempRoot());
  const std::string name = d.path().filename().string();
  EXPECT_EQ(name.find('/'), std::string::npos);
  EXPECT_NE(name.find("TempDirNames.ParameterisedTestNamesGiveOneFolderLevel_"), std::string::npos)
      << name;
}

INSTANTIATE_TEST_SUITE_P(Some, TempDirNames, ::testing::Values(1, 2));

class TempDirFixture : public TempDirTest {};

TEST_F(TempDirFixture, GivesAFreshFolderPerTest) {
  ASSERT_TRUE(fs::is_directory(dir_));
  EXPECT_TRUE(fs::is_empty(dir_));
  std::ofstream(dir_ / "left.txt") << "by the first test";
}

TEST_F(TempDirFixture, DoesNotSeeTheOtherTestsFiles) {
  ASSERT_TRUE(fs::is_directory(dir_));
  EXPECT_TRUE(fs::is_empty(dir_));
  std::ofstream(dir_ / "left.txt") << "by the second test";
}

}  // namespace
}  // namespace impactfit::test_support
