// data/atomic_file.h: a destination gets the whole content or keeps what it
// had; writes go through symbolic links to regular files; folders, devices
// and pipes are refused; temporaries are named beside the target and
// removed on failure; stale temporaries of dead processes are cleaned.
// (The injected write failure is in atomic_file_fault_test.cc.)
#include "impactfit/data/atomic_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "impactfit/core/error.h"
#include "support/temp_dir.h"

namespace impactfit::data {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A pid no process can have (above Linux's PID_MAX_LIMIT, 2^22).
constexpr long kDeadPid = 4194305;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class AtomicFileTest : public test_support::TempDirTest {
 protected:
  // Names in the folder, sorted.
  std::vector<std::string> Listing(const fs::path& where) const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(where)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  std::vector<std::string> Listing() const { return Listing(dir_); }
  std::string InputErrorOf(const fs::path& p) {
    try {
      AtomicFile f(p);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  }
};

TEST_F(AtomicFileTest, WritesTheWholeContent) {
  std::string big(3u << 20, '\0');  // several write chunks of 1 MiB
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<char>(i * 7 % 251);
  AtomicFile f(dir_ / "a.bin");
  f.WriteAndCommit(big.data(), big.size());
  EXPECT_EQ(Slurp(dir_ / "a.bin"), big);
  EXPECT_EQ(Listing(), std::vector<std::string>{"a.bin"});
}

TEST_F(AtomicFileTest, ReplacesAnExistingFileWhole) {
  std::ofstream(dir_ / "a.txt") << "a longer old content, several lines\nline 2\n";
  WriteTextFileAtomic(dir_ / "a.txt", "new");
  EXPECT_EQ(Slurp(dir_ / "a.txt"), "new");  // no tail of the old content
  EXPECT_EQ(Listing(), std::vector<std::string>{"a.txt"});
}

TEST_F(AtomicFileTest, DestinationUntouchedUntilCommit) {
  std::ofstream(dir_ / "a.txt") << "old";
  AtomicFile f(dir_ / "a.txt");
  EXPECT_EQ(f.temp_path().parent_path(), dir_);  // same folder: the rename is atomic
  EXPECT_EQ(f.temp_path().filename().string().rfind(".a.txt.tmp." + std::to_string(::getpid()) + ".", 0),
            0u)
      << f.temp_path();
  const std::string text = "new content";
  f.Write(text.data(), text.size());
  EXPECT_EQ(Slurp(dir_ / "a.txt"), "old");
  EXPECT_EQ(Slurp(f.temp_path()), text);
  f.Commit();
  EXPECT_EQ(Slurp(dir_ / "a.txt"), text);
  EXPECT_FALSE(fs::exists(f.temp_path()));
  EXPECT_EQ(Listing(), std::vector<std::string>{"a.txt"});
}

TEST_F(AtomicFileTest, AbandonedWriteLeavesNothing) {
  std::ofstream(dir_ / "old.txt") << "old";
  {
    AtomicFile f(dir_ / "new.txt");
    const std::string text = "never committed";
    f.Write(text.data(), text.size());
    ASSERT_TRUE(fs::exists(f.temp_path()));
  }
  {
    AtomicFile f(dir_ / "old.txt");
    const std::string text = "never committed";
    f.Write(text.data(), text.size());
  }
  EXPECT_EQ(Listing(), std::vector<std::string>{"old.txt"});
  EXPECT_EQ(Slurp(dir_ / "old.txt"), "old");
}

TEST_F(AtomicFileTest, TemporariesOfOneDestinationDiffer) {
  AtomicFile a(dir_ / "x"), b(dir_ / "x");
  EXPECT_NE(a.temp_path(), b.temp_path());
}

TEST_F(AtomicFileTest, MisuseIsALogicError) {
  AtomicFile f(dir_ / "x");
  EXPECT_THROW(f.Commit(), std::logic_error);  // before Write
  f.WriteAndCommit("1", 1);
  EXPECT_THROW(f.Commit(), std::logic_error);
  EXPECT_THROW(f.Write("2", 1), std::logic_error);
  EXPECT_EQ(Slurp(dir_ / "x"), "1");
}

TEST_F(AtomicFileTest, FollowsSymbolicLinksToRegularFiles) {
  fs::create_directories(dir_ / "real");
  std::ofstream(dir_ / "real" / "t.txt") << "old";
  fs::create_symlink("real/t.txt", dir_ / "l1");  // relative to the link's folder
  fs::create_symlink(dir_ / "l1", dir_ / "l2");   // absolute, to another link
  {
    AtomicFile f(dir_ / "l2");
    EXPECT_EQ(f.destination(), dir_ / "l2");
    EXPECT_EQ(fs::weakly_canonical(f.target()), fs::weakly_canonical(dir_ / "real" / "t.txt"));
    EXPECT_EQ(fs::weakly_canonical(f.temp_path().parent_path()), fs::weakly_canonical(dir_ / "real"));
    f.WriteAndCommit("new", 3);
  }
  EXPECT_TRUE(fs::is_symlink(dir_ / "l1"));
  EXPECT_TRUE(fs::is_symlink(dir_ / "l2"));
  EXPECT_EQ(fs::read_symlink(dir_ / "l1"), fs::path("real/t.txt"));
  EXPECT_EQ(Slurp(dir_ / "real" / "t.txt"), "new");
  EXPECT_EQ(Listing(dir_ / "real"), std::vector<std::string>{"t.txt"});
}

TEST_F(AtomicFileTest, DanglingLinkCreatesItsTarget) {
  fs::create_symlink("made.txt", dir_ / "l");
  WriteTextFileAtomic(dir_ / "l", "text");
  EXPECT_TRUE(fs::is_symlink(dir_ / "l"));
  EXPECT_EQ(Slurp(dir_ / "made.txt"), "text");
}

TEST_F(AtomicFileTest, RefusesTargetsThatAreNotRegularFiles) {
  fs::create_directories(dir_ / "folder");
  EXPECT_THAT(InputErrorOf(dir_ / "folder"), HasSubstr(": is a folder"));
  fs::create_symlink("folder", dir_ / "to_folder");
  EXPECT_THAT(InputErrorOf(dir_ / "to_folder"), HasSubstr(": is a folder"));
  ASSERT_EQ(::mkfifo((dir_ / "pipe").c_str(), 0600), 0);
  EXPECT_THAT(InputErrorOf(dir_ / "pipe"), HasSubstr(": is not a regular file"));
  EXPECT_THAT(InputErrorOf("/dev/null"), HasSubstr("cannot write /dev/null: is not a regular file"));
  EXPECT_THAT(InputErrorOf(dir_ / "no" / "x"), HasSubstr("folder " + (dir_ / "no").string() + " does not exist"));
  // Nothing written beside any of them.
  EXPECT_EQ(Listing(), (std::vector<std::string>{"folder", "pipe", "to_folder"}));
  EXPECT_TRUE(fs::is_empty(dir_ / "folder"));
}

TEST_F(AtomicFileTest, StaleTemporariesOfDeadProcessesAreRemoved) {
  const std::string dead = ".a.txt.tmp." + std::to_string(kDeadPid) + ".0";
  const std::string mine = ".a.txt.tmp." + std::to_string(::getpid()) + ".99";
  const std::string other = ".b.txt.tmp." + std::to_string(kDeadPid) + ".0";  // another destination
  const std::string odd = ".a.txt.tmp.notapid.0";
  for (const auto& n : {dead, mine, other, odd}) std::ofstream(dir_ / n) << "half";
  EXPECT_EQ(RemoveStaleTemps(dir_ / "a.txt"), 1);
  EXPECT_FALSE(fs::exists(dir_ / dead));
  EXPECT_TRUE(fs::exists(dir_ / mine));
  EXPECT_TRUE(fs::exists(dir_ / other));
  EXPECT_TRUE(fs::exists(dir_ / odd));
  // A writer of b.txt removes b's stale temporary.
  std::ofstream(dir_ / dead) << "half";
  WriteTextFileAtomic(dir_ / "b.txt", "b");
  EXPECT_FALSE(fs::exists(dir_ / other));
  EXPECT_TRUE(fs::exists(dir_ / dead));
}

TEST_F(AtomicFileTest, AtomicTextFileWritesOnCommitOnly) {
  {
    AtomicTextFile f(dir_ / "t.txt");
    f.stream() << "line " << 1 << '\n';
    EXPECT_FALSE(fs::exists(dir_ / "t.txt"));
  }
  EXPECT_TRUE(fs::is_empty(dir_));
  AtomicTextFile f(dir_ / "t.txt");
  f.stream() << "line " << 2 << '\n';
  f.Commit();
  EXPECT_EQ(Slurp(dir_ / "t.txt"), "line 2\n");
}

TEST_F(AtomicFileTest, CheckOutputFileRefusesInputsFoldersAndMissingFolders) {
  std::ofstream(dir_ / "in.csv") << "x";
  fs::create_hard_link(dir_ / "in.csv", dir_ / "same.csv");
  fs::create_symlink("in.csv", dir_ / "link.csv");
  fs::create_directories(dir_ / "folder");
  auto why = [&](const fs::path& out) -> std::string {
    try {
      CheckOutputFile("-o", out, {dir_ / "in.csv"});
    } catch (const InputError& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_EQ(why(dir_ / "out.csv"), "accepted");
  EXPECT_THAT(why(dir_ / "in.csv"), HasSubstr("-o = '" + (dir_ / "in.csv").string() + "': is the input"));
  EXPECT_THAT(why(dir_ / "same.csv"), HasSubstr("is the input"));
  EXPECT_THAT(why(dir_ / "link.csv"), HasSubstr("is the input"));
  EXPECT_THAT(why(dir_ / "folder"), HasSubstr("is a folder; must name a file"));
  EXPECT_THAT(why(dir_ / "none" / "out.csv"), HasSubstr("does not exist"));
  EXPECT_THAT(why(""), HasSubstr("-o: empty"));
  EXPECT_TRUE(SameFile(dir_ / "in.csv", dir_ / "same.csv"));
  EXPECT_FALSE(SameFile(dir_ / "in.csv", dir_ / "out.csv"));
}

TEST_F(AtomicFileTest, CheckOutputFolderRefusesAFile) {
  std::ofstream(dir_ / "f") << "x";
  EXPECT_NO_THROW(CheckOutputFolder("-o", dir_ / "new"));
  EXPECT_NO_THROW(CheckOutputFolder("-o", dir_));
  EXPECT_THROW(CheckOutputFolder("-o", dir_ / "f"), InputError);
  EXPECT_THROW(CheckOutputFolder("-o", ""), InputError);
}

TEST_F(AtomicFileTest, OutputSetRemovesUnlessKept) {
  std::ofstream(dir_ / "a") << "a";
  std::ofstream(dir_ / "b") << "b";
  {
    OutputSet s;
    s.Add(dir_ / "a");
  }
  EXPECT_FALSE(fs::exists(dir_ / "a"));
  {
    OutputSet s;
    s.Add(dir_ / "b");
    s.Keep();
  }
  EXPECT_TRUE(fs::exists(dir_ / "b"));
}

}  // namespace
}  // namespace impactfit::data
