// One temporary folder per test, for every test that writes files.
//
//   impactfit::test_support::TempDir dir;           // named after the running test
//   WriteSomething(dir / "out.h5");
//
// The folder is created by mkdtemp(3) under $TMPDIR (the system's temporary
// folder, /tmp, when TMPDIR is unset or empty), named
//   impactfit-<suite>.<test>-<pid>-XXXXXX
// so that tests of one executable, executables run in parallel by
// `ctest -j` and two clones testing at once never share a folder. It is
// removed with everything in it when the TempDir is destroyed, unless the
// environment variable IMPACTFIT_KEEP_TEST_DIRS is set to a non-empty value
// other than "0": then it stays, and its path is printed to stderr, for
// inspecting what a failing test wrote.
//
// TempDirTest is a GoogleTest fixture whose dir_ is such a folder, created
// before the test body and removed after it.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

namespace impactfit::test_support {

inline constexpr const char* kKeepTestDirsVariable = "IMPACTFIT_KEEP_TEST_DIRS";

// Whether IMPACTFIT_KEEP_TEST_DIRS asks to keep the folders.
inline bool KeepTestDirs() {
  const char* v = std::getenv(kKeepTestDirsVariable);
  return v != nullptr && *v != '\0' && std::string_view(v) != "0";
}

// $TMPDIR when set and not empty, else the system's temporary folder.
inline std::filesystem::path TempRoot() {
  const char* t = std::getenv("TMPDIR");
  if (t != nullptr && *t != '\0') return std::filesystem::path(t);
  std::error_code ec;
  const auto p = std::filesystem::temp_directory_path(ec);
  return ec ? std::filesystem::path("/tmp") : p;
}

// "<suite>.<test>" of the running GoogleTest test ("" outside a test), with
// every character other than [A-Za-z0-9_.-] replaced by '_' (parameterised
// tests have '/' in their names) and cut to 80 characters.
inline std::string CurrentTestTag() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string tag;
  if (info != nullptr) tag = std::string(info->test_suite_name()) + "." + info->name();
  for (char& c : tag) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    if (!ok) c = '_';
  }
  if (tag.size() > 80) tag.resize(80);
  return tag;
}

class TempDir {
 public:
  // `tag` names the folder (the running test's "<suite>.<test>" when empty).
  explicit TempDir(std::string tag = {}) {
    if (tag.empty()) tag = CurrentTestTag();
    if (tag.empty()) tag = "test";
    const std::string pattern =
        (TempRoot() / ("impactfit-" + tag + "-" + std::to_string(::getpid()) + "-XXXXXX")).string();
    std::vector<char> buf(pattern.begin(), pattern.end());
    buf.push_back('\0');
    if (::mkdtemp(buf.data()) == nullptr)
      throw std::runtime_error("cannot create a temporary folder " + pattern + ": " +
                               std::strerror(errno));
    path_ = std::filesystem::path(buf.data());
  }
  ~TempDir() {
    if (path_.empty()) return;
    if (KeepTestDirs()) {
      std::fprintf(stderr, "%s: kept %s\n", kKeepTestDirsVariable, path_.c_str());
      return;
    }
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  TempDir(TempDir&& o) noexcept : path_(std::move(o.path_)) { o.path_.clear(); }
  TempDir& operator=(TempDir&&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string string() const { return path_.string(); }
  std::filesystem::path operator/(const std::filesystem::path& p) const { return path_ / p; }
  operator const std::filesystem::path&() const { return path_; }  // NOLINT: a folder is a path

 private:
  std::filesystem::path path_;
};

// A fixture with a fresh folder dir_ for each test.
class TempDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    temp_ = std::make_unique<TempDir>();
    dir_ = temp_->path();
  }
  void TearDown() override { temp_.reset(); }

  std::filesystem::path dir_;

 private:
  std::unique_ptr<TempDir> temp_;
};

}  // namespace impactfit::test_support
