// `campaign --mpi` under mpirun with 3 ranks (rank 0 coordinates,
// ranks 1-2 compute) on a small quick-preset campaign (4 cases, h0 = 1 m,
// t_end = 0.1 s, one confined test): the same per-case
// results as the local runner (force series and t bitwise identical: the
// engine is deterministic for a seed and a thread count, --threads 1 in
// both), the same confined-test u_m, a complete index; then a run killed
// (SIGTERM to mpirun) once the first case file exists, resumed with
// --resume: the files written before the kill are not rewritten (bytes and
// mtime unchanged), the rest is run, the index is complete. Built only when
// CMake found MPI; labelled slow and mpi.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <iterator>
#include <map>
#include <sstream>
#include <thread>

#include "cli_fixture.h"
#include "impactfit/data/dataset.h"
#include "impactfit/data/wave_speed_file.h"

extern char** environ;

namespace impactfit::testing_cli {
namespace {

const char* const kCases[] = {"M1", "M2", "M3", "M4"};

std::vector<std::string> Lines(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// Whether a process whose command line names `dir` (a rank of that run) is alive.
bool RanksRunningIn(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(e.path() / "cmdline", std::ios::binary);
    std::string cmdline((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (cmdline.find(dir.string()) == std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string pid_text, comm, state;
    stat >> pid_text >> comm >> state;
    if (state != "Z") return true;  // a zombie has finished
  }
  return false;
}

class CampaignMpi : public CliFixture {
 protected:
  void SetUp() override {
    CliFixture::SetUp();
    // M4 (L = 60 m, 15,445 grains, ~2.3 s) costs about 20 times the others:
    // it is handed out first, and is still running when the first small case
    // is written (the kill needs about a second to reach the ranks through
    // mpirun; at L = 24 m, ~1 s, it was not).
    std::ofstream(dir_ / "c.csv") << "id,group,h0_m,alpha0_deg,L_m,n0,u0_m_per_s,tag\n"
                                     "M1,A,1,60,3,0.45,4,\n"
                                     "M2,A,1,90,3,0.45,2,\n"
                                     "M3,A,1,60,4,0.45,4,\n"
                                     "M4,A,1,60,60,0.45,4,\n";
  }
  std::string Args(const fs::path& out) const {
    return "campaign " + (dir_ / "c.csv").string() + " --preset quick --t-end 0.1 --threads 1 -o " +
           out.string();
  }
  std::string Mpirun() const { return std::string(MPIEXEC) + " " + MPIEXEC_FLAGS + " -np 3 "; }
  Result RunMpi(const std::string& args) {
    const fs::path out = dir_ / "mpi_stdout.txt", err = dir_ / "mpi_stderr.txt";
    const std::string cmd = Mpirun() + IMPACTFIT_BIN + " " + args + " >" + out.string() + " 2>" +
                            err.string() + " </dev/null";
    const int status = std::system(cmd.c_str());
    Result r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = Slurp(out);
    r.err = Slurp(err);
    return r;
  }
};

TEST_F(CampaignMpi, SameResultsAsLocalAndResumeAfterKill) {
  const fs::path local = dir_ / "local", mpi = dir_ / "mpi", killed = dir_ / "killed";
  const Result l = Run(Args(local) + " --jobs 1");
  ASSERT_EQ(l.code, 0) << l.err << l.out;
  const Result m = RunMpi(Args(mpi) + " --mpi");
  ASSERT_EQ(m.code, 0) << m.err << m.out;
  EXPECT_NE(m.out.find("MPI 3 ranks (rank 0 coordinates, 2 compute) x 1 thread(s)"), std::string::npos)
      << m.out;
  // Both compute ranks took work, and the largest case went out first.
  EXPECT_NE(m.out.find("[rank 1]"), std::string::npos) << m.out;
  EXPECT_NE(m.out.find("[rank 2]"), std::string::npos) << m.out;

  const auto wl = data::ReadWaveSpeedResult(local / "wave_speed" / "n0_0.45.json");
  const auto wm = data::ReadWaveSpeedResult(mpi / "wave_speed" / "n0_0.45.json");
  EXPECT_EQ(wm.um_impulse_m_per_s, wl.um_impulse_m_per_s);
  EXPECT_EQ(wm.um_front_m_per_s, wl.um_front_m_per_s);
  for (const char* id : kCases) {
    const std::string file = std::string(id) + ".h5";
    const data::Dataset a = data::ReadDataset(local / file), b = data::ReadDataset(mpi / file);
    const data::Channel* fa = a.series.Find(data::kForceChannel);
    const data::Channel* fb = b.series.Find(data::kForceChannel);
    ASSERT_NE(fa, nullptr);
    ASSERT_NE(fb, nullptr);
    ASSERT_GT(fa->values.size(), 3u) << id;
    EXPECT_EQ(a.series.t_s, b.series.t_s) << id;
    EXPECT_EQ(fa->values, fb->values) << id;  // bitwise
    EXPECT_EQ(a.packing->positions_m, b.packing->positions_m) << id;
    EXPECT_EQ(std::get<double>(b.config.at("u_m_m_per_s")), wm.um_impulse_m_per_s) << id;
  }
  auto index = Lines(Slurp(mpi / "index.csv"));
  ASSERT_EQ(index.size(), 5u);
  for (std::size_t k = 1; k < index.size(); ++k)
    EXPECT_NE(index[k].find(",done,"), std::string::npos) << index[k];

  // Killed run: SIGTERM to mpirun (as Slurm's scancel does) once the first
  // case file is there. mpirun is our own child (sh execs it), so we can
  // reap it; then we wait until no rank of it is left.
  std::string background = "exec " + Mpirun() + IMPACTFIT_BIN + " " + Args(killed) + " --mpi >" +
                           (dir_ / "killed.out").string() + " 2>&1";
  std::string sh = "/bin/sh", dash_c = "-c";
  char* argv[] = {sh.data(), dash_c.data(), background.data(), nullptr};
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, argv, environ), 0);
  const auto start = std::chrono::steady_clock::now();
  auto first_case = [&]() {
    for (const char* id : kCases)
      if (fs::exists(killed / (std::string(id) + ".h5"))) return true;
    return false;
  };
  while (!first_case() && std::chrono::steady_clock::now() - start < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const bool started = first_case();
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  // Reap mpirun; should it hang (Open MPI may when the signal meets its own
  // shutdown), SIGKILL it after 20 s: its ranks are processes of their own
  // that may outlive it, so they are waited for below.
  int wait_status = 0;
  const auto killed_at = std::chrono::steady_clock::now();
  while (waitpid(pid, &wait_status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() - killed_at > std::chrono::seconds(20)) kill(pid, SIGKILL);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(started) << Slurp(dir_ / "killed.out");
  while (RanksRunningIn(killed) && std::chrono::steady_clock::now() - start < std::chrono::seconds(90))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_FALSE(RanksRunningIn(killed));

  std::map<std::string, std::pair<fs::file_time_type, std::string>> before;
  for (const char* id : kCases) {
    const fs::path p = killed / (std::string(id) + ".h5");
    if (data::IsCompleteDataset(p)) before[id] = {fs::last_write_time(p), Slurp(p)};
  }
  const fs::path wave = killed / "wave_speed" / "n0_0.45.json";
  ASSERT_TRUE(fs::exists(wave));  // the confined test runs before any case
  const auto wave_time = fs::last_write_time(wave);
  ASSERT_GE(before.size(), 1u);
  ASSERT_LT(before.size(), 4u) << "the run finished before the kill: nothing left to resume";

  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // distinct mtimes for rewritten files
  const Result resumed = RunMpi(Args(killed) + " --mpi --resume");
  ASSERT_EQ(resumed.code, 0) << resumed.err << resumed.out;
  EXPECT_NE(resumed.out.find("1 porosity, 1 already complete, 0 to run"), std::string::npos)
      << resumed.out;
  EXPECT_NE(resumed.out.find("4 cases, " + std::to_string(before.size()) + " already complete, " +
                             std::to_string(4 - before.size()) + " to run"),
            std::string::npos)
      << resumed.out;
  EXPECT_EQ(fs::last_write_time(wave), wave_time);
  for (const auto& [id, stamp] : before) {
    EXPECT_EQ(resumed.out.find("] " + id + ":"), std::string::npos) << id << " was rerun";
    EXPECT_EQ(fs::last_write_time(killed / (id + ".h5")), stamp.first) << id;
    EXPECT_EQ(Slurp(killed / (id + ".h5")), stamp.second) << id;
  }
  index = Lines(Slurp(killed / "index.csv"));
  ASSERT_EQ(index.size(), 5u);
  for (std::size_t k = 1; k < index.size(); ++k) {
    const std::string id = index[k].substr(0, 2);
    const std::string status = before.count(id) ? ",complete," : ",done,";
    EXPECT_NE(index[k].find(status), std::string::npos) << index[k];
    EXPECT_TRUE(data::IsCompleteDataset(killed / (id + ".h5"))) << id;
  }
  // The resumed cases equal the uninterrupted run's.
  for (const char* id : kCases) {
    const std::string file = std::string(id) + ".h5";
    EXPECT_EQ(data::ReadDataset(killed / file).series.Find(data::kForceChannel)->values,
              data::ReadDataset(mpi / file).series.Find(data::kForceChannel)->values)
        << id;
  }
}

// A case that fails on its rank (its file cannot be written: a folder holds
// the name) is reported, the other ranks go on, the summary lists it.
TEST_F(CampaignMpi, AFailedCaseIsReportedAndTheOthersGoOn) {
  const fs::path out = dir_ / "failing";
  fs::create_directories(out / "M2.h5");
  const Result r = RunMpi(Args(out) + " --mpi --um 150 --cases M1,M2,M3");
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.out.find("] M2: failed: "), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("error: 1 task(s) failed or blew up: M2 (failed); see "), std::string::npos)
      << r.err;
  for (const char* id : {"M1", "M3"}) {
    EXPECT_NE(r.out.find(std::string("] ") + id + ": done"), std::string::npos) << r.out;
    EXPECT_TRUE(data::IsCompleteDataset(out / (std::string(id) + ".h5"))) << id;
  }
  const auto index = Lines(Slurp(out / "index.csv"));
  ASSERT_EQ(index.size(), 4u);
  EXPECT_EQ(index[2].rfind("M2,,1,90,2,0.45,3,failed,", 0), 0u) << index[2];
}

}  // namespace
}  // namespace impactfit::testing_cli
