// `campaign --mpi` in a build without MPI (configured with IMPACTFIT_MPI=OFF
// or where find_package(MPI) found none): a clear usage error.
#include "impactfit/pipeline/campaign_run.h"
#include "impactfit/core/error.h"

namespace impactfit::pipeline {

int RunCampaignMpi(const CampaignConfig&) {
  throw InputError(
      "--mpi: this impactfit was built without MPI; install an MPI (e.g. libopenmpi-dev) and "
      "reconfigure with -DIMPACTFIT_MPI=ON, or run without --mpi (--jobs N)");
}

}  // namespace impactfit::pipeline
