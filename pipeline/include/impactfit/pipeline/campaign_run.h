// The parts of `impactfit campaign` shared by its two runners, local
// (campaign.cc: threads in one process) and MPI (campaign_mpi.cc: ranks):
//
//  - CampaignSetup: what to do, from the command line and the campaign file
//    alone (no file written), so every MPI rank builds the same one. Tasks
//    are numbered: first the confined tests (one per distinct n0 of the
//    selected cases, unless --um is given), then the impact cases.
//  - RunTask: runs one task and writes its file atomically; a failure is an
//    outcome, never an exception, so one failed case does not stop a worker.
//  - CampaignLedger: the coordinator's book (one per campaign: the local
//    process or MPI rank 0): the resume scan, the queue (campaign_schedule.h),
//    the u_m measured per porosity, both indexes (rewritten atomically after
//    every task) and the one-line summaries.
// Assignments and outcomes convert to JSON so that MPI can carry them.
#pragma once

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "impactfit/data/campaign_index.h"
#include "impactfit/data/folder_lock.h"
#include "impactfit/data/wave_speed_file.h"
#include "impactfit/impact/confined_test.h"
#include "impactfit/pipeline/campaign.h"
#include "impactfit/pipeline/campaign_schedule.h"
#include "impactfit/pipeline/simulation.h"

namespace impactfit::pipeline {

struct CampaignSetup {
  std::filesystem::path campaign_path, dir;
  std::string preset;
  int cores = 1;    // this machine's
  int jobs = 1;     // tasks at once (the local runner's workers and slots)
  int threads = 1;  // per engine (with --jobs auto: of a narrow task)
  // --jobs auto on more than one core: the cases of at least
  // `wide_particles` planned grains are wide: each runs alone, holding all
  // `jobs` (= cores) slots, on `jobs` threads. Otherwise no case is wide.
  bool auto_jobs = false;
  double wide_particles = 0;  // 0: no case is wide
  std::vector<bool> wide;  // per case
  bool resume = false;
  bool force_resume = false;
  std::ostream* log = nullptr;  // the progress lines (CampaignConfig::log)
  std::vector<data::CampaignCase> cases;
  std::vector<SimulationPlan> plans;  // per case
  std::vector<CostEstimate> costs;    // per case
  std::optional<double> user_um_m_per_s;             // --um: no confined test
  std::vector<impact::ConfinedTestConfig> confined;  // per distinct n0, ascending
  std::vector<std::size_t> confined_of_case;         // per case (unused with --um)

  std::size_t TaskCount() const { return confined.size() + cases.size(); }
  bool IsConfined(std::size_t task) const { return task < confined.size(); }
  std::size_t CaseOf(std::size_t task) const { return task - confined.size(); }
  std::filesystem::path WaveDir() const { return dir / "wave_speed"; }
  std::filesystem::path ConfinedFile(std::size_t k) const;
  std::filesystem::path CaseFile(std::size_t i) const { return dir / (cases[i].id + ".h5"); }
  bool IsWide(std::size_t task) const { return !IsConfined(task) && wide[CaseOf(task)]; }
  int SlotsOf(std::size_t task) const { return IsWide(task) ? jobs : 1; }
  // "2 job(s) x 1 thread(s)", or with --jobs auto which cases run how.
  std::string Runners() const;
};

// Parses the options and plans every task; throws InputError listing every
// problem. Threads per engine, unless --threads is given: max(1, cores /
// engines_per_node), engines_per_node = --jobs when 0 is passed (the local
// runner) or the ranks on this node (MPI). --jobs auto (the default): under
// MPI or with --threads T, one job (MPI) or max(1, cores / T) jobs; else
// `cores` jobs of one thread, and the cases of at least cfg.wide_particles
// grains wide (on `cores` threads, alone) when cores > 1.
CampaignSetup PrepareCampaign(const CampaignConfig& cfg, int mpi_ranks_per_node = 0);

struct TaskAssignment {
  std::size_t task = 0;
  std::optional<double> u_m_m_per_s;  // impact cases: recorded in the config
  std::string u_m_source;
};

struct TaskOutcome {
  std::size_t task = 0;
  std::string status;  // "done", "blow-up", "failed"
  std::string line;    // the summary line
  std::string worker;  // "rank 2" under MPI, empty otherwise
  std::optional<double> wall_s, f_max_kN_per_m, f_res_kN_per_m;  // impact cases
  std::optional<double> um_impulse_m_per_s, um_impulse_std_error_m_per_s;  // confined tests
  std::optional<double> um_front_m_per_s, um_front_std_error_m_per_s;
};

nlohmann::json ToJson(const TaskAssignment& a);
TaskAssignment AssignmentFromJson(const nlohmann::json& j);
nlohmann::json ToJson(const TaskOutcome& o);
TaskOutcome OutcomeFromJson(const nlohmann::json& j);

TaskOutcome RunTask(const CampaignSetup& setup, const TaskAssignment& assignment);

class CampaignLedger {
 public:
  // Creates the folders, scans them (--resume), removes stale temporary
  // files of the tasks to run, writes both indexes, prints the header lines
  // (after locking the folder: InputError naming the holder if another
  // command holds it; and, with --resume, InputError naming the option in
  // which a finished case differs from this run, unless --force-resume)
  // ("... ; preset P, <runners>").
  CampaignLedger(const CampaignSetup& setup, const std::string& runners);

  std::size_t ToRun() const { return to_run_; }
  // kRun fills *assignment (with the u_m of the case's porosity).
  TaskQueue::Kind Next(TaskAssignment* assignment);
  // Books an outcome: rows, u_m, cancelled dependants, indexes, summary line.
  void Record(const TaskOutcome& outcome);
  // Prints the index path and the failures; returns the exit code (0 or 1).
  int Finish();

 private:
  void WriteIndexes();
  void Print(const std::string& line, const std::string& worker);

  // Held for the ledger's life: no other command writes into the folder.
  std::unique_ptr<data::FolderLock> lock_;
  const CampaignSetup& setup_;
  std::ostream& log_;
  std::vector<data::CampaignIndexRow> rows_;
  std::vector<data::WaveSpeedIndexRow> wave_rows_;
  std::vector<std::optional<double>> um_;  // per confined test, once known
  std::optional<TaskQueue> queue_;
  std::size_t to_run_ = 0, finished_ = 0;
  // The overall ETA of the progress lines: the wall time so far times the
  // planned particle-steps still to run over those run (confined tests,
  // a few per cent of a campaign, are not counted).
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double work_to_run_ = 0, work_done_ = 0;
  std::vector<std::string> failures_;
  int index_errors_ = 0;
};

// Runs the campaign across MPI ranks (campaign_mpi.cc), or, in a build
// without MPI, throws InputError "--mpi: built without MPI ...".
int RunCampaignMpi(const CampaignConfig& cfg);

}  // namespace impactfit::pipeline
