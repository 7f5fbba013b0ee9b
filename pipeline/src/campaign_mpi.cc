// `impactfit campaign ... --mpi`: the campaign over MPI ranks (compiled only
// when CMake finds MPI; campaign_mpi_stub.cc otherwise).
//
// Roles. Rank 0 only coordinates: it holds the CampaignLedger (resume scan,
// queue, u_m per porosity, both indexes, the summary lines) and answers
// requests; ranks 1..N-1 compute. A coordinator that also computed could not
// answer while its engine runs (that needs a second thread and
// MPI_THREAD_MULTIPLE), and a worker would then wait for its next case as
// long as rank 0's case lasts. Rank 0 costs almost no CPU: it polls with
// MPI_Iprobe and sleeps 20 ms between polls (a blocking MPI_Recv busy-waits
// in Open MPI and would take a core). Start one rank more than the engines
// you want; with a single rank the local runner is used.
//
// Protocol (JSON text in MPI_CHAR messages). A worker sends a request,
// {"outcome": ...} after a task or {} at first, to rank 0; rank 0 books the
// outcome and replies {"run": assignment}, {"wait": true} (every pending
// case waits for a confined test still running: ask again in 0.2 s) or
// {"done": true}. Dynamic load balancing: a rank asks for the next task when
// it finishes one, tasks leave the queue largest first (campaign_schedule.h).
//
// Files. Each worker writes its own per-task files (atomically) into the
// output folder, which must be shared by all ranks (one node, or a cluster
// file system); only rank 0 writes the indexes. A task that fails is an
// outcome like any other: it is reported and the others go on. A killed run
// loses only the tasks in progress; --resume works as for the local runner.
//
// Threads per rank: --threads, else max(1, cores of the node / ranks on the
// node) (the ranks sharing a node are counted with MPI_Comm_split_type, so
// this works under mpirun and srun alike). Bind ranks accordingly (e.g.
// `mpirun --bind-to none`, or Slurm --cpus-per-task): Open MPI binds each
// rank to one core by default when there are at most 2 ranks.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <chrono>
#include <exception>
#include <iostream>
#include <optional>
#include <string>
#include <thread>

#include "impactfit/pipeline/campaign_run.h"
#include "impactfit/core/error.h"

namespace impactfit::pipeline {
namespace {
using json = nlohmann::json;

constexpr int kTagRequest = 1;
constexpr int kTagReply = 2;

// MPI_Init_thread .. MPI_Finalize, also when an exception leaves the scope.
class MpiSession {
 public:
  MpiSession() {
    int initialized = 0;
    MPI_Initialized(&initialized);
    if (!initialized) {
      int provided = 0;
      // Only the main thread calls MPI; the engine's OpenMP threads never do.
      if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
        throw std::runtime_error("--mpi: MPI_Init_thread failed");
      owner_ = true;
    }
  }
  ~MpiSession() {
    if (owner_) MPI_Finalize();
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

 private:
  bool owner_ = false;
};

void Send(const json& j, int dest, int tag) {
  const std::string text = j.dump();
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
}

// Receives the message whose envelope `status` describes (already probed).
json Receive(const MPI_Status& probed) {
  int count = 0;
  MPI_Get_count(&probed, MPI_CHAR, &count);
  std::string text(static_cast<std::size_t>(count), '\0');
  MPI_Status status;
  MPI_Recv(text.data(), count, MPI_CHAR, probed.MPI_SOURCE, probed.MPI_TAG, MPI_COMM_WORLD, &status);
  return json::parse(text);
}

int Coordinate(CampaignLedger& ledger, int ranks) {
  int active = ranks - 1;
  while (active > 0) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, kTagRequest, MPI_COMM_WORLD, &flag, &status);
    if (!flag) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    const json request = Receive(status);
    if (const auto it = request.find("outcome"); it != request.end()) ledger.Record(OutcomeFromJson(*it));
    TaskAssignment a;
    const TaskQueue::Kind kind = ledger.Next(&a);
    if (kind == TaskQueue::Kind::kRun) {
      Send({{"run", ToJson(a)}}, status.MPI_SOURCE, kTagReply);
    } else if (kind == TaskQueue::Kind::kWait) {
      Send({{"wait", true}}, status.MPI_SOURCE, kTagReply);
    } else {
      Send({{"done", true}}, status.MPI_SOURCE, kTagReply);
      --active;
    }
  }
  return ledger.Finish();
}

void Work(const CampaignSetup& setup, int rank) {
  json request = json::object();
  for (;;) {
    Send(request, 0, kTagRequest);
    MPI_Status status;
    MPI_Probe(0, kTagReply, MPI_COMM_WORLD, &status);
    const json reply = Receive(status);
    if (reply.contains("done")) return;
    if (reply.contains("wait")) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      request = json::object();
      continue;
    }
    TaskOutcome outcome = RunTask(setup, AssignmentFromJson(reply.at("run")));
    outcome.worker = "rank " + std::to_string(rank);
    request = {{"outcome", ToJson(outcome)}};
  }
}

}  // namespace

int RunCampaignMpi(const CampaignConfig& cfg) {
  MpiSession mpi_environment;
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank, MPI_INFO_NULL, &node);
  int ranks_per_node = 1;
  MPI_Comm_size(node, &ranks_per_node);
  MPI_Comm_free(&node);

  if (ranks == 1) {
    // Nothing to distribute: the local runner, one job (threads as with --jobs 1).
    CampaignConfig local = cfg;
    local.mpi = false;
    local.jobs = "1";
    return RunCampaign(local);
  }

  // Rank 0 validates and plans first: bad input is reported once, by rank 0,
  // before any rank runs anything.
  std::optional<CampaignSetup> setup;
  std::optional<CampaignLedger> ledger;
  std::exception_ptr failure;
  int ok = 1;
  if (rank == 0) {
    try {
      setup.emplace(PrepareCampaign(cfg, ranks_per_node));
      ledger.emplace(*setup, "MPI " + std::to_string(ranks) + " ranks (rank 0 coordinates, " +
                                 std::to_string(ranks - 1) + " compute) x " +
                                 std::to_string(setup->threads) + " thread(s)");
    } catch (...) {
      failure = std::current_exception();
      ok = 0;
    }
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (!ok) {
    if (rank == 0) std::rethrow_exception(failure);
    return 2;
  }
  if (rank == 0) return Coordinate(*ledger, ranks);
  try {
    setup.emplace(PrepareCampaign(cfg, ranks_per_node));
  } catch (const std::exception& e) {
    // Rank 0 accepted the same input: the ranks do not see the same files.
    std::cerr << "error: rank " << rank << ": " << e.what() << '\n';
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  Work(*setup, rank);
  return 0;
}

}  // namespace impactfit::pipeline
