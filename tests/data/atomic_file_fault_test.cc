// An injected write failure (IMPACTFIT_FAULT_DISK_FULL_AFTER, read once per
// process by data/atomic_file.cc) leaves no file and no temporary, and an
// existing destination keeps its content. The variable is set before main,
// so the budget holds for this executable however its tests are run.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "impactfit/data/atomic_file.h"
#include "support/temp_dir.h"

namespace impactfit::data {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr long long kBudget = 1000;  // bytes the process may write in all
const bool kFaultSet = ::setenv("IMPACTFIT_FAULT_DISK_FULL_AFTER", "1000", 1) == 0;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string WriteError(const fs::path& p, const std::string& content) {
  try {
    WriteTextFileAtomic(p, content);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "written";
}

TEST(AtomicFileFault, FullDiskLeavesNoFileAndNoTemporary) {
  ASSERT_TRUE(kFaultSet);
  const test_support::TempDir dir;
  // Within the budget: written.
  const std::string first(600, 'a');
  ASSERT_EQ(WriteError(dir / "first.txt", first), "written");
  EXPECT_EQ(Slurp(dir / "first.txt"), first);
  // Past it (400 bytes of room for 600): one error naming the file and the reason.
  const std::string second(kBudget - 400, 'b');
  EXPECT_EQ(WriteError(dir / "second.txt", second),
            "cannot write " + (dir / "second.txt").string() + ": No space left on device");
  // Replacing a file: it keeps its old content.
  EXPECT_THAT(WriteError(dir / "first.txt", "replacement"), HasSubstr("No space left on device"));
  EXPECT_EQ(Slurp(dir / "first.txt"), first);
  // Nothing else in the folder: no second.txt, no temporary.
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir.path())) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"first.txt"});
}

}  // namespace
}  // namespace impactfit::data
