#include "clustered_covariance.h"

#include <cstddef>

namespace impactfit::fit::internal {

ClusteredCovariance CaseClusteredCovariance(const std::vector<ceres::CostFunction*>& costs,
                                            const double* x, int n_params,
                                            const std::vector<int>& free,
                                            double min_reciprocal_condition) {
  ClusteredCovariance out;
  const int P = static_cast<int>(free.size());
  const int K = static_cast<int>(costs.size());
  if (K <= P) {
    out.status = ClusteredStatus::kTooFewCases;
    return out;
  }
  Eigen::MatrixXd bread = Eigen::MatrixXd::Zero(P, P), meat = Eigen::MatrixXd::Zero(P, P);
  for (ceres::CostFunction* cost : costs) {
    const int m = cost->num_residuals();
    std::vector<double> r(static_cast<std::size_t>(m)), j(static_cast<std::size_t>(m) * static_cast<std::size_t>(n_params));
    const double* p[1] = {x};
    double* jac[1] = {j.data()};
    if (!cost->Evaluate(p, r.data(), jac)) {
      out.status = ClusteredStatus::kNotEvaluated;
      return out;
    }
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> all(
        j.data(), m, n_params);
    Eigen::MatrixXd J(m, P);
    for (int c = 0; c < P; ++c) J.col(c) = all.col(free[static_cast<std::size_t>(c)]);
    const Eigen::Map<const Eigen::VectorXd> R(r.data(), m);
    bread += J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * R;
    meat += g * g.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(bread);
  const double lmax = eig.eigenvalues().maxCoeff(), lmin = eig.eigenvalues().minCoeff();
  if (!(lmax > 0) || !(lmin / lmax >= min_reciprocal_condition)) {
    out.status = ClusteredStatus::kRankDeficient;
    return out;
  }
  const Eigen::MatrixXd inv = bread.inverse();
  out.cov = inv * meat * inv * (static_cast<double>(K) / static_cast<double>(K - P));
  return out;
}

}  // namespace impactfit::fit::internal
