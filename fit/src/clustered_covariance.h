// The case-clustered sandwich covariance of a least-squares fit whose
// residual blocks are one case each (decay_law_fit.cc, global_fit.cc): the
// samples of one record are strongly correlated, so each case, not each
// sample, is one independent unit. Internal to fit/.
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Dense>
#include <vector>

namespace impactfit::fit::internal {

enum class ClusteredStatus { kOk, kTooFewCases, kNotEvaluated, kRankDeficient };

struct ClusteredCovariance {
  ClusteredStatus status = ClusteredStatus::kOk;
  Eigen::MatrixXd cov;  // free x free, in the order of `free`; empty unless kOk
};

// (J^T J)^-1 (sum_k J_k^T r_k r_k^T J_k) (J^T J)^-1 K/(K - p) at `x` (one
// parameter block of `n_params`), over the columns `free` (p of them), the
// K = costs.size() cost functions evaluated once each. kRankDeficient when
// the smallest eigenvalue of J^T J over the largest is below
// `min_reciprocal_condition`.
ClusteredCovariance CaseClusteredCovariance(const std::vector<ceres::CostFunction*>& costs,
                                            const double* x, int n_params,
                                            const std::vector<int>& free,
                                            double min_reciprocal_condition);

}  // namespace impactfit::fit::internal
