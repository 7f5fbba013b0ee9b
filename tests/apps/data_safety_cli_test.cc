// No command destroys, misplaces or mixes a user's data: outputs never
// replace an input, a folder, a device or a link; case ids are names; a
// campaign folder has one writer and --resume refuses runs made with other
// options; a full disk is one clean error; bad tables, constants and inputs
// are refused with exit 2 and leave no file. One test per defect found by a
// probe of the command line (small quick runs: a few seconds in all).
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_fixture.h"
#include "impactfit/data/paths.h"

namespace impactfit::testing_cli {
namespace {

// A pid no process can have (above Linux's PID_MAX_LIMIT, 2^22).
constexpr long kDeadPid = 4194305;

int Lines(const std::string& s) {
  int n = 0;
  std::istringstream in(s);
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

bool Has(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

// Sets an environment variable for the commands run while it lives.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) { ::setenv(name, value.c_str(), 1); }
  ~ScopedEnv() { ::unsetenv(name_); }

 private:
  const char* name_;
};

class DataSafety : public CliFixture {
 protected:
  std::string P(const std::string& name) const { return (dir_ / name).string(); }
  // A small quick run (517 grains, 0.3 s simulated: well under a second).
  static std::string Inputs() { return "--h0 2 --alpha0 90 --u0 4 --n0 0.45 --L 4 --preset quick --t-end 0.3"; }
  void MakeBase() {
    const Result r = Run("simulate " + Inputs() + " --threads 1 --quiet -o " + P("base.h5"));
    ASSERT_EQ(r.code, 0) << r.err;
  }
  void MakeFeatures(const std::string& name = "s.csv") {
    const Result r = Run("synthesize -o " + P(name));
    ASSERT_EQ(r.code, 0) << r.err;
  }
  void WriteText(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }
  // A two-case campaign of small quick runs.
  void MakeCampaign() {
    WriteText("c2.csv", "id,group,h0_m,alpha0_deg,L_m,n0,u0_m_per_s,tag\n"
                        "X01,A,2,90,4,0.45,4,\nX02,A,2,60,4,0.45,4,\n");
  }
  std::string Campaign(const std::string& extra) {
    return "campaign " + P("c2.csv") + " --preset quick --t-end 0.3 --um 150 --jobs 1 --threads 1 -o " +
           P("runs") + " " + extra;
  }
  static void ExpectRefused(const Result& r, const std::string& fragment) {
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_TRUE(Has(r.err, fragment)) << fragment << "\n" << r.err;
    std::istringstream lines(r.err);
    for (std::string line; std::getline(lines, line);) EXPECT_EQ(line.rfind("error: ", 0), 0u) << line;
  }
  // No temporary or snapshot file anywhere under the folder.
  void ExpectNoLeftovers(const fs::path& where) const {
    for (const auto& e : fs::recursive_directory_iterator(where)) {
      const std::string name = e.path().filename().string();
      EXPECT_FALSE(Has(name, ".tmp.")) << e.path();
      EXPECT_FALSE(Has(name, "_snap_")) << e.path();
    }
  }
};

// 1. -o through a symbolic link writes the link's target; a device is refused.
TEST_F(DataSafety, OutputThroughSymlinkWritesItsTargetAndDevicesAreRefused) {
  fs::create_symlink("t.csv", dir_ / "l.csv");
  const Result r = Run("predict --h0 2 --alpha0 90 --u0 4 --n0 0.45 -o " + P("l.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir_ / "l.csv"));
  ASSERT_TRUE(fs::is_regular_file(fs::symlink_status(dir_ / "t.csv")));
  EXPECT_EQ(Slurp(dir_ / "t.csv").rfind("t_s,force_kN_per_m,", 0), 0u);
  MakeBase();
  ExpectRefused(Run("export " + P("base.h5") + " -o /dev/null"), "is not a regular file");
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
}

// 2. An -o that is an input of the same command (also through a hard link).
TEST_F(DataSafety, OutputThatIsAnInputIsRefused) {
  MakeBase();
  MakeFeatures();
  fs::copy_file(data::PublishedCoefficientsPath(), dir_ / "c.json");
  fs::create_hard_link(dir_ / "base.h5", dir_ / "same.h5");
  const std::string base = Slurp(dir_ / "base.h5"), features = Slurp(dir_ / "s.csv"),
                    coeffs = Slurp(dir_ / "c.json");
  ExpectRefused(Run("export " + P("base.h5") + " -o " + P("base.h5")), "is the input");
  ExpectRefused(Run("export " + P("base.h5") + " -o " + P("same.h5")), "is the input");
  ExpectRefused(Run("extract " + P("base.h5") + " -o " + P("base.h5")), "is the input");
  ExpectRefused(Run("validate " + P("base.h5") + " -o " + P("base.h5")), "is the input");
  ExpectRefused(Run("fit " + P("s.csv") + " -o " + P("s.csv")), "is the input");
  ExpectRefused(Run("fit " + P("s.csv") + " --coeffs " + P("c.json") + " -o " + P("c.json")), "is the input");
  ExpectRefused(Run("predict --case T01 --coeffs " + P("c.json") + " -o " + P("c.json")), "is the input");
  ExpectRefused(Run("synthesize --coeffs " + P("c.json") + " -o " + P("c.json")), "is the input");
  EXPECT_EQ(Slurp(dir_ / "base.h5"), base);
  EXPECT_EQ(Slurp(dir_ / "s.csv"), features);
  EXPECT_EQ(Slurp(dir_ / "c.json"), coeffs);
}

// 3. A case id is a name, never a path.
TEST_F(DataSafety, CaseIdsThatAreNotNamesAreRefusedBeforeAnyRun) {
  fs::create_directories(dir_ / "a" / "b");
  for (const std::string id : {"../../evil", "a/b", "..", ".hidden"}) {
    WriteText("bad.csv", "id,group,h0_m,alpha0_deg,L_m,n0,u0_m_per_s,tag\n" + id + ",A,2,90,4,0.45,4,\n");
    ExpectRefused(Run("campaign " + P("bad.csv") + " --um 150 -o " + P("a/b/runs")), "column id");
    ExpectRefused(Run("recalibrate --campaign " + P("bad.csv") + " --um 150 -o " + P("a/b/recal")),
                  "column id");
  }
  EXPECT_FALSE(fs::exists(dir_ / "evil.h5"));
  EXPECT_FALSE(fs::exists(dir_ / "a" / "evil.h5"));
  EXPECT_FALSE(fs::exists(dir_ / "a" / "b" / "runs"));
  EXPECT_FALSE(fs::exists(dir_ / "a" / "b" / "recal"));
}

// 4. A full disk: one error line, exit 1, no HDF5 diagnostics, no crash, no
// leftovers (injected write failure; and a real 2 MB tmpfs when mountable).
TEST_F(DataSafety, FullDiskGivesOneErrorAndLeavesNothing) {
  {
    const ScopedEnv full("IMPACTFIT_FAULT_DISK_FULL_AFTER", "1000");
    const Result r = Run("simulate " + Inputs() + " --threads 1 --quiet -o " + P("x.h5"));
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_EQ(Lines(r.err), 1) << r.err;
    EXPECT_TRUE(Has(r.err, "error: cannot write " + P("x.h5") + ": No space left on device")) << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "x.h5"));
    MakeCampaign();
    const Result c = Run(Campaign(""));
    EXPECT_EQ(c.code, 1) << c.err;
    EXPECT_FALSE(Has(c.err, "HDF5-DIAG")) << c.err;
    EXPECT_TRUE(Has(c.err, "No space left on device")) << c.err;
    std::istringstream lines(c.err);
    for (std::string line; std::getline(lines, line);) EXPECT_EQ(line.rfind("error: ", 0), 0u) << line;
    const Result rc = Run("recalibrate --campaign " + P("c2.csv") +
                          " --um 150 --t-end 0.3 --bootstrap 0 --jobs 2 --threads 1 -o " + P("recal"));
    EXPECT_EQ(rc.code, 1) << rc.err;
    EXPECT_FALSE(Has(rc.err, "HDF5")) << rc.err;
    std::istringstream rlines(rc.err);
    for (std::string line; std::getline(rlines, line);) EXPECT_EQ(line.rfind("error: ", 0), 0u) << line;
  }
  ExpectNoLeftovers(dir_);
  // A real full file system (needs root; CI runs as root).
  const fs::path mnt = dir_ / "small";
  fs::create_directories(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=2m") != 0) {
    std::cout << "tmpfs not mountable here (not root?): injected failure only\n";
    return;
  }
  {
    std::ofstream fill(mnt / "f", std::ios::binary);
    const std::string block(1024, '\0');
    for (int i = 0; i < 2100 && fill; ++i) fill << block;
  }
  const Result r = Run("simulate " + Inputs() + " --threads 1 --quiet -o " + (mnt / "x.h5").string());
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_FALSE(Has(r.err, "HDF5-DIAG")) << r.err;
  EXPECT_FALSE(fs::exists(mnt / "x.h5"));
  ExpectNoLeftovers(mnt);
  ::umount(mnt.c_str());
}

// 5a. One campaign per folder: a held lock is refused naming its holder; a
// stale lock file (no live holder) is taken over.
TEST_F(DataSafety, CampaignFolderIsLockedAgainstASecondWriter) {
  MakeCampaign();
  fs::create_directories(dir_ / "runs");
  const int fd = ::open((dir_ / "runs" / ".lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const std::string holder = "pid " + std::to_string(::getpid()) + " on host test";
  ASSERT_EQ(::write(fd, holder.data(), holder.size()), static_cast<ssize_t>(holder.size()));
  ExpectRefused(Run(Campaign("")), "in use by another command (" + holder);
  ::close(fd);  // the holder is gone; its lock file stays behind, stale
  EXPECT_FALSE(fs::exists(dir_ / "runs" / "X01.h5"));
  const Result r = Run(Campaign(""));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(Has(r.out, "took over the stale lock of " + holder)) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "runs" / ".lock"));  // released
}

// 5b. --resume compares the options of the finished runs.
TEST_F(DataSafety, ResumeRefusesRunsMadeWithOtherOptions) {
  MakeCampaign();
  ASSERT_EQ(Run(Campaign("--seed 1 --cases X01")).code, 0);
  const std::string x01 = Slurp(dir_ / "runs" / "X01.h5");
  ExpectRefused(Run(Campaign("--seed 2 --resume")), "--seed = 1 in X01.h5, this run gives 2");
  ExpectRefused(Run(Campaign("--resume --time-step-safety 0.25")), "--time-step-safety");
  ExpectRefused(Run(Campaign("--resume --um 160")), "--um");
  EXPECT_EQ(Slurp(dir_ / "runs" / "X01.h5"), x01);
  EXPECT_FALSE(fs::exists(dir_ / "runs" / "X02.h5"));
  const Result same = Run(Campaign("--seed 1 --resume"));
  ASSERT_EQ(same.code, 0) << same.err;
  EXPECT_EQ(Slurp(dir_ / "runs" / "X01.h5"), x01);
  const Result forced = Run(Campaign("--seed 2 --force-resume"));
  ASSERT_EQ(forced.code, 0) << forced.err;
  EXPECT_EQ(Slurp(dir_ / "runs" / "X01.h5"), x01);
}

// 5c. Only stale temporaries (of processes no longer running) are removed.
TEST_F(DataSafety, ResumeRemovesOnlyTheTemporariesOfDeadProcesses) {
  MakeCampaign();
  fs::create_directories(dir_ / "runs");
  const fs::path live = dir_ / "runs" / (".X01.h5.tmp." + std::to_string(::getpid()) + ".0");
  const fs::path dead = dir_ / "runs" / (".X01.h5.tmp." + std::to_string(kDeadPid) + ".0");
  WriteText("runs/" + live.filename().string(), "another process is writing this");
  WriteText("runs/" + dead.filename().string(), "left by a killed run");
  const Result r = Run(Campaign("--resume"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(live));
  EXPECT_FALSE(fs::exists(dead));
}

// 6. A u0 that would carry grains through the wall in one step.
TEST_F(DataSafety, GrainsThatWouldCrossTheWallInOneStepAreRefused) {
  const Result r = Run("simulate --h0 2 --alpha0 90 --u0 1e6 --n0 0.45 --L 4 --preset quick --t-end 0.3 -o " +
                       P("x.h5"));
  ExpectRefused(r, "u0 = 1e+06; must be in (0, ");
  EXPECT_TRUE(Has(r.err, "pass through the wall")) << r.err;
  EXPECT_EQ(FileCount(), 0u);
}

// 7. Exit 2 leaves no output: -o is written after everything that can refuse.
TEST_F(DataSafety, ExitTwoLeavesNoOutputFile) {
  MakeFeatures();
  ExpectRefused(Run("fit " + P("s.csv") + " --cross-validation -o " + P("c.json")), "needs datasets");
  ExpectRefused(Run("fit " + P("s.csv") + " --global -o " + P("c.json")), "needs datasets");
  EXPECT_FALSE(fs::exists(dir_ / "c.json"));
}

// 8. Feature tables the fits cannot trust.
TEST_F(DataSafety, FeatureTablesThatCannotBeTrustedAreRefused) {
  MakeFeatures();
  const std::string table = Slurp(dir_ / "s.csv");
  const std::string header = table.substr(0, table.find('\n') + 1);
  const std::string rows = table.substr(header.size());
  const std::string first = rows.substr(0, rows.find('\n') + 1);
  auto refused = [&](const std::string& text, const std::string& fragment) {
    WriteText("bad.csv", text);
    ExpectRefused(Run("fit " + P("bad.csv") + " -o " + P("c.json")), fragment);
    EXPECT_FALSE(fs::exists(dir_ / "c.json"));
  };
  refused(table + rows, "duplicate id \"C01\"");
  refused(header + first.substr(0, first.size() / 2) + "\n", "a truncated row");
  refused(header + first.substr(0, first.size() - 1) + ",7\n", "extra cells");
  {
    std::vector<std::string> cells;
    std::stringstream ss(first.substr(0, first.size() - 1));
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    cells[13] = "0";  // columns: 12 case columns, then f_p_kN_per_m, f_p_kN_per_m_se, ...
    std::string line;
    for (const auto& c : cells) line += (line.empty() ? "" : ",") + c;
    refused(header + line + "\n", "f_p_kN_per_m_se = 0: a standard error must be > 0");
  }
  fs::copy_file(data::DefaultCampaignPath(), dir_ / "campaign.csv");
  ExpectRefused(Run("fit " + P("campaign.csv") + " -o " + P("c.json")), "a campaign file, not a feature table");
  ExpectRefused(Run("fit " + P("s.csv") + " " + P("s.csv") + " -o " + P("c.json")), "given twice");
  EXPECT_FALSE(fs::exists(dir_ / "c.json"));
}

// 9. One validation of the material constants, in every command.
TEST_F(DataSafety, MaterialConstantsAreCheckedByEveryCommand) {
  MakeFeatures();
  for (const auto& [name, value, fragment] :
       {std::tuple{"u_m", -160.0, "u_m = -160; must be in (0, 10000]"},
        std::tuple{"n_cr", 2.0, "n_cr = 2; must be in (0, 1)"}}) {
    nlohmann::json doc = nlohmann::json::parse(Slurp(data::PublishedCoefficientsPath()));
    for (auto& c : doc["constants"])
      if (c["name"] == name) c["value"] = value;
    WriteText("bad.json", doc.dump(2));
    ExpectRefused(Run("fit " + P("s.csv") + " --coeffs " + P("bad.json") + " -o " + P("c.json")), fragment);
    ExpectRefused(Run("synthesize --coeffs " + P("bad.json") + " -o " + P("syn.csv")), fragment);
    ExpectRefused(Run("predict --case T01 --coeffs " + P("bad.json")), fragment);
    ExpectRefused(Run("check --case T01 --coeffs " + P("bad.json")), fragment);
  }
  EXPECT_FALSE(fs::exists(dir_ / "c.json"));
  EXPECT_FALSE(fs::exists(dir_ / "syn.csv"));
}

// 10. predict refuses curves it cannot resolve and absurd inputs.
TEST_F(DataSafety, PredictRefusesEmptyOrAbsurdCurves) {
  ExpectRefused(Run("predict --h0 2 --alpha0 90 --u0 4 --n0 0.45 --dt 100 --json"), "--dt = 100; must be in (0, ");
  ExpectRefused(Run("predict --h0 2 --alpha0 90 --u0 1e-6 --n0 0.45 --json"), "--dt = 1e-3; must be in (0, ");
  ExpectRefused(Run("predict --h0 2 --alpha0 90 --u0 1e12 --n0 0.45 --json"), "u0 = 1e+12");
  const Result ok = Run("predict --h0 2 --alpha0 90 --u0 4 --n0 0.45 --json");
  ASSERT_EQ(ok.code, 0) << ok.err;
  const auto j = nlohmann::json::parse(ok.out);
  EXPECT_GT(j["impulse_kNs_per_m"].get<double>(), 0);
  EXPECT_LE(j["f_res_kN_per_m"].get<double>(), j["f_p_kN_per_m"].get<double>());
}

// 11. An output that cannot be written is found before any work.
TEST_F(DataSafety, OutputFolderIsRefusedBeforeTheRun) {
  fs::create_directories(dir_ / "d");
  const auto start = std::chrono::steady_clock::now();
  const Result r = Run("simulate " + Inputs() + " --quiet -o " + P("d"));
  ExpectRefused(r, "-o = '" + P("d") + "': is a folder");
  EXPECT_FALSE(Has(r.err, ".tmp")) << r.err;
  EXPECT_FALSE(Has(r.out, "particles")) << r.out;  // no run
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
  ExpectRefused(Run("simulate " + Inputs() + " --quiet -o " + P("none/x.h5")), "does not exist");
  MakeFeatures();
  ExpectRefused(Run("fit " + P("s.csv") + " -o " + P("d")), "is a folder");
  WriteText("plain", "x");
  MakeCampaign();
  ExpectRefused(Run("campaign " + P("c2.csv") + " --um 150 -o " + P("plain")), "is not a folder");
}

// 12. One upper bound on threads and jobs.
TEST_F(DataSafety, ThreadsAndJobsHaveOneUpperBound) {
  MakeCampaign();
  ExpectRefused(Run("simulate " + Inputs() + " --threads 10000 -o " + P("x.h5")), "--threads = '10000'; must be an integer in [0, 1024]");
  ExpectRefused(Run("campaign " + P("c2.csv") + " --um 150 --threads 10000 -o " + P("runs")), "[0, 1024]");
  ExpectRefused(Run("campaign " + P("c2.csv") + " --um 150 --jobs 10000 -o " + P("runs")), "[1, 1024]");
  ExpectRefused(Run("recalibrate --campaign " + P("c2.csv") + " --um 150 --jobs 10000 -o " + P("r")), "[1, 1024]");
  ExpectRefused(Run("recalibrate --campaign " + P("c2.csv") + " --um 150 --threads 10000 -o " + P("r")), "[0, 1024]");
  ExpectRefused(Run("wave-speed --n0 0.45 --threads 10000"), "[0, 1024]");
  EXPECT_EQ(FileCount(), 1u);  // c2.csv only
}

// 13. Messages name what the user gave, nothing internal.
TEST_F(DataSafety, MessagesNameOnlyWhatTheUserGave) {
  Result r = Run("simulate --h0 -2 --alpha0 90 --u0 4 --n0 0.45 --L 4 -o " + P("x.h5"));
  ExpectRefused(r, "h0 = -2");
  EXPECT_FALSE(Has(r.err, "D = ")) << r.err;
  r = Run("wave-speed --n0 0.45 --L 1e-3");
  ExpectRefused(r, "--L = 1e-3; must be > ");
  EXPECT_FALSE(Has(r.err, "first_station")) << r.err;
  EXPECT_FALSE(Has(r.err, "n0")) << r.err;
  MakeFeatures();
  r = Run("fit " + P("s.csv") + " --loss-scale nan");
  ExpectRefused(r, "--loss-scale = 'nan'");
  EXPECT_FALSE(Has(r.err, "loss_scale")) << r.err;
  r = Run("fit " + P("s.csv") + " --bootstrap -1");
  ExpectRefused(r, "--bootstrap = '-1'");
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  MakeCampaign();
  r = Run("campaign " + P("c2.csv") + " --cases X99 --um 150 -o " + P("runs"));
  ExpectRefused(r, "--cases = X99: no such case");
  EXPECT_FALSE(Has(r.err, "T01")) << r.err;
  for (const std::string& cmd : {"simulate " + Inputs() + " -o " + P("x.h5"),
                                "campaign " + P("c2.csv") + " --um 150 -o " + P("runs"),
                                "recalibrate --campaign " + P("c2.csv") + " --um 150 -o " + P("r"),
                                std::string("wave-speed --n0 0.45")}) {
    r = Run(cmd + " --threads -1");
    ExpectRefused(r, "--threads");
    EXPECT_FALSE(Has(r.err, "At Most")) << r.err;
  }
  // A huge finite feature: one error line, no solver log.
  std::string table = Slurp(dir_ / "s.csv");
  const std::size_t row = table.find('\n') + 1;
  const std::size_t cell = table.find(',', table.find(',', row) + 1) + 1;  // h0_m of the first row
  table.replace(cell, table.find(',', cell) - cell, "1e300");
  WriteText("huge.csv", table);
  r = Run("fit " + P("huge.csv"));
  ExpectRefused(r, "h0_m = 1e+300; must be within +-1e12");
  EXPECT_EQ(Lines(r.err), 1) << r.err;
}

// 14. Nothing accepted silently.
TEST_F(DataSafety, NothingIsAcceptedSilently) {
  ExpectRefused(Run("predict --h0 2 --alpha0 90 --u0 4 --n0 0.45 -o \"\""), "-o: empty");
  MakeFeatures();
  ExpectRefused(Run("fit " + P("s.csv") + " --weight flume=-1"), "WEIGHT must be > 0");
  WriteText("extra.csv", "id,group,h0_m,alpha0_deg,L_m,n0,u0_m_per_s,tag\nX01,A,2,90,4,0.45,4,,9\n");
  ExpectRefused(Run("campaign " + P("extra.csv") + " --um 150 -o " + P("runs")), "extra cells");
  WriteText("twice.csv", "id,group,h0_m,alpha0_deg,L_m,n0,u0_m_per_s,tag,h0_m\nX01,A,2,90,4,0.45,4,,3\n");
  ExpectRefused(Run("campaign " + P("twice.csv") + " --um 150 -o " + P("runs")), "column \"h0_m\" appears twice");
  EXPECT_FALSE(fs::exists(dir_ / "runs"));
  // Snapshots of a run whose dataset cannot be written are removed.
  ASSERT_EQ(Run("simulate " + Inputs() + " --threads 1 --quiet --snapshots 0.1 -o " + P("probe.h5")).code, 0);
  std::uintmax_t snapshot_bytes = 0;
  for (const auto& e : fs::directory_iterator(dir_))
    if (Has(e.path().filename().string(), "probe_snap_")) snapshot_bytes += fs::file_size(e.path());
  ASSERT_GT(snapshot_bytes, 0u);
  {
    const ScopedEnv full("IMPACTFIT_FAULT_DISK_FULL_AFTER", std::to_string(snapshot_bytes + 100));
    const Result r = Run("simulate " + Inputs() + " --threads 1 --quiet --snapshots 0.1 -o " + P("x.h5"));
    EXPECT_EQ(r.code, 1) << r.err;
  }
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_FALSE(Has(e.path().filename().string(), "x_snap_")) << e.path();
  EXPECT_FALSE(fs::exists(dir_ / "x.h5"));
  // A temporary left by a process killed while writing is removed by the next writer.
  const fs::path stale = dir_ / (".x.h5.tmp." + std::to_string(kDeadPid) + ".0");
  WriteText(stale.filename().string(), "half a file");
  ASSERT_EQ(Run("simulate " + Inputs() + " --threads 1 --quiet -o " + P("x.h5")).code, 0);
  EXPECT_FALSE(fs::exists(stale));
}

}  // namespace
}  // namespace impactfit::testing_cli
