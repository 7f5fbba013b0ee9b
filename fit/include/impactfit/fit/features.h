// Per-case features: the quantities derived from one force-time dataset
// (paper §3, docs/model.md §2.7 "Quantities derived from a run") that the law fits
// consume. Produced by feature extraction (from DEM or ingested records) or
// synthetically (tests). Each carries a quality flag and, where it comes from
// a fit, a standard error.
#pragma once

#include <limits>
#include <string>

#include "impactfit/fit/loading_function.h"

namespace impactfit::fit {

enum class Quality {
  kGood,      // measured and trustworthy
  kDoubtful,  // measured, but a check failed (e.g. the run never came to rest)
  kMissing,   // could not be measured (no h(t) channel, no peak, ...)
};
const char* ToString(Quality q);

struct Measured {
  double value = std::numeric_limits<double>::quiet_NaN();
  double std_error = std::numeric_limits<double>::quiet_NaN();  // NaN: not from a fit
  Quality quality = Quality::kMissing;
  std::string note;  // why doubtful or missing, or how measured
  bool usable() const { return quality != Quality::kMissing; }
};

struct CaseFeatures {
  std::string id;      // dataset or campaign id
  std::string source;  // "dem", "flume", "field", "synthetic"
  ImpactCase impact;   // h0, alpha0, u0, n0, L, D, rho_s, g
  double u_m_m_per_s = std::numeric_limits<double>::quiet_NaN();  // for this n0
  bool at_rest = false;  // the run came to rest (f_res trustworthy)
  double weight = 1.0;   // per-source weight in the fits

  Measured f_p_kN_per_m;       // first peak force
  Measured t_p_s;              // first peak time
  Measured period_s;           // T, period of the post-peak oscillations
  Measured u_r_m_per_s;        // 2 h0/T
  Measured f_res_kN_per_m;     // residual force (mean over the at-rest window)
  Measured h_res_m;            // final contact height
  Measured h_res_star;         // h_res/h0
  Measured k_res_star;         // f_res/(1/2 rho g h_res^2) (Eq. 3)
  Measured t_bar_s;            // time h(t) reaches h0
  Measured tp_over_tbar;       // c_n sample: t_p/t_bar (not for alpha0 = 90)
  Measured growth_rate_per_s;  // beta: h = H - (H - h0) exp(-beta (t - t_bar)), 1/s
  Measured b;                  // growth rate of h* past t_bar* (Eq. 17): beta T
  Measured c1;                 // Eq. 7 fit of f*(t*)
  Measured c2;                 // Eq. 7 fit of f*(t*)
  Measured impulse_kNs_per_m;  // integral of f over the record
};

}  // namespace impactfit::fit
