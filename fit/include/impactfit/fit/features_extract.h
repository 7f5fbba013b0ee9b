// Feature extraction: from one force-time record (DEM output, an ingested
// measurement or a synthetic curve) to the per-case features that the law
// fits consume (paper §3, docs/model.md §2.7 "Quantities derived from a run").
// No files here: the data layer fills an ImpactRecord.
//
// The signals are output-interval averages (DEM: 1 ms) carrying grain-scale
// noise, correlated over a few samples, and physical oscillations. Every
// algorithm below is chosen to be insensitive to that noise; each reports a
// Quality (kGood / kDoubtful / kMissing) with a note, and a standard error
// where the data give one.
//
// Smoothing. A centred, time-weighted box average of width
//   w = smoothing_transit_fraction * h0/u_m   (default 0.5 h0/u_m),
// i.e. half the transit time of the compression wave through the flow depth,
// the shortest physical time scale of the impact. With the published u_r law
// the period T spans 3-18 h0/u_m over the design, so w is 1/6-1/36 of T:
// grain noise is averaged (about sqrt(w/dt) times less), the oscillations are
// kept. The box is computed from the cumulative trapezoidal integral, so it
// works for non-uniform samples; near the record ends it is one-sided. w is
// at least 3 median sample spacings.
//
// First peak f_p, t_p. Not the global maximum: the first maximum of the
// smoothed force that (i) exceeds peak_threshold_fraction (0.5) of the
// smoothed global maximum and (ii) is followed by a fall of
// peak_drop_fraction (20 %) of its value before the signal climbs above it
// again. Scanning forward from the first threshold crossing with a running
// maximum, the first time the signal falls below (1 - drop) * running max the
// running max is the first peak; noise wiggles and small DEM oscillations
// on the way up never drop 20 %. Then f_p and t_p come from a least-squares
// parabola through the RAW samples of the peak's top (the vertex: no
// smoothing bias on the height, no noise bias of a raw maximum), with
// standard errors by the delta method. The top is where the smoothed force
// stays within max(5 % f_p, 3 sigma_s) of its maximum, at least +-w: a
// narrower top has too little curvature against the noise (at u0 = 2 m/s a
// +-w window put the vertex 3-14 ms off, beyond 4 SE, in 8 of 40 seeds); a
// wider one pays the quartic term of the peak (about 1e-4 of f_p, tested). If the vertex
// falls outside the window the peak lies at its edge: at the record start
// (alpha0 = 90 deg, a vertical front hitting all at once, the force is
// largest at t ~ 0 and falls with the cusp of xi(t*) = exp(-c2 t*^c1),
// c1 < 1) t_p is the first sample time and f_p the parabola's value there
// (below f(0) by part of the fall over the window: 1.1 % noiseless at
// T01 geometry); quality good at the record start, doubtful elsewhere. No
// 20 % drop anywhere: the global maximum, doubtful. At low signal-to-noise
// (oscillation about 5 noise sigmas, u0 = 2 m/s with 20 kN/m noise) the
// delta-method error of t_p is optimistic: 39 of 40 seeds within 4 SE.
// Caution for the c_n law: the first peak of the signal is where the force is
// largest, not the phase t_p* T of Eq. 9's cos^2. For low Fr0 (t_bar* >> 1)
// the loading function itself peaks near the cos^2 maximum that best balances
// the linear rise of h* against the decay xi, which can be whole periods
// before t_p* T (tests/fit/features_extract_test.cc shows one).
//
// Period T: least-squares fit of the cos^2 term (chosen over the
// autocorrelation). Eq. 9's cos^2[pi (t* - t_p*)] = (1 + cos 2 pi (t - t_p)/T)/2
// is modulated by h*(t*) xi(t*), xi = exp(-c2 t*^c1), and rides on the trend
// f_res + xi (f_i*/2 - f_res). We fit to the raw samples of the post-peak
// window [t_p + T0/4, t_p + T0/4 + cycles*T0] (period_fit_cycles = 3) the
// model with the same structure
//   f = c0 + d G + E (c3 tau + c4 q) + E (1 + gamma tau + gamma_k q)
//                                        (A cos(w tau) + B sin(w tau)),
//   E = exp(-lambda g),  g = (s^kappa - s_start^kappa)/kappa,
//   G = (1 - E)/lambda,  s = (t - t_0)/T0,  tau = s - s_start,
//   q = max(0, s - s_bar) (the kink, below),
// 11 parameters (w, lambda, kappa, gamma, gamma_k nonlinear), fitted by
// Levenberg-Marquardt with an analytic Jacobian; T = 2 pi T0/w; t_0 is the
// record start, taken as the impact. The parameterisation is chosen so that
// the fit has no runaway directions, each of which we met on noisy curves:
// E is 1 at the window start (else lambda trades against the amplitudes), g
// is in Box-Cox form (kappa -> 0 is a power law, not lambda -> infinity), the
// trend uses G (a weak decay lambda -> 0 is smooth, not c0 = -c2 ->
// infinity), and a pseudo-residual sigma/ln 4 * ln(kappa) keeps kappa near 1
// where the data cannot fix it (kappa = 4 costs one noise sample of SSR;
// sigma from the raw second differences, so noiseless curves get no prior;
// with noise, tests/fit/features_extract_sweep_test.cc checks T within 4 SE
// over 240 seeded runs). Why the fit: the oscillation decays by an order of
// magnitude within 3 cycles, so an autocorrelation peak is broad, shifted by the
// envelope and by whatever detrending is used, and has no error bar; where
// the oscillation is small against f_res (low Fr0) the autocorrelation of a
// detrended or differenced signal is dominated by noise (we tried: at
// u0 = 2 m/s it locked onto a noise lag of 0.25 T). The fit uses the known
// shape, one phase (a free amplitude per quadrature would let a phase drift
// trade against w) and an envelope of xi's own form, and gives a standard
// error. Both the trend and the envelope carry h*(t*), which has a kink at
// t_bar; when t_bar lies inside the window each gets a hinge term
// max(0, s - s_bar) (t_bar measured from h(t) if present, else Eq. 2 from the
// case): without them T was biased by up to 0.3 % on noiseless curves, with
// them by < 0.01 % (tested). The start T0 is the median spacing of the first (up to
// 4) maxima of the smoothed force from the first peak on, each confirmed by a
// fall of delta = max(4 sigma_s, 2 % f_p) on both sides (sigma_s: the noise
// of the smoothed force, from the raw second differences); maxima more than
// 50 h0/u_m apart end the search (the published law gives T < 18 h0/u_m for
// Fr0 < 3). The first quarter period after the peak is skipped: it carries
// the impact transient (xi's cusp at t* = 0, the linear rise of h*).
// Doubtful if the fitted T is more than 30 % from T0 or its relative
// standard error exceeds 5 %. u_r = 2 h0/T (Eq. 6), error propagated.
//
// Standard errors of fits and means. Residuals of DEM signals are serially
// correlated (output averaging, grain rearrangements, model mismatch), so the
// textbook sigma^2 = SSR/(n - p) covariance is too optimistic. Every variance
// is multiplied by the integrated autocorrelation time of the residuals,
// tau_int = 1 + 2 sum_k rho_k, summed by Geyer's initial positive sequence
// (pairs rho_2m + rho_2m+1 until one is <= 0), floored at 1 (never credit
// more than n independent samples) and capped at min(n/4, 2000) lags (then the error is
// a lower bound and the feature doubtful). The autocorrelation is taken per
// sample: it assumes near-uniform sampling inside the window. Short fit
// windows (the peak's top, the t_bar hinge: a few dozen residuals) cannot
// estimate their own tau_int (with AR(1) noise, tau_int = 5.7, they found
// ~1 and reported t_bar 5 SE off); every fit uses the larger of its own
// tau_int and that of its channel's at-rest window, when that window is
// steady (the same noise process, thousands of samples).
//
// Residual force f_res and height h_res. The at-rest window is
// [t_rest, t_end] when the producer reports t_rest (the DEM stop rule), else
// the last rest_window_fraction (20 %) of the record; it needs
// min_rest_window_samples samples. f_res is the time-weighted mean over the
// window, its standard error sqrt(var tau_int / n). Doubtful when the
// producer says the run never came to rest, or when the window is not steady:
// the least-squares drift over the window exceeds both 3 of its standard
// errors and rest_drift_tolerance (2 %) of the mean, or the window holds
// fewer than 10 independent samples (n/tau_int; a window on a half period of
// a still-oscillating signal has tau_int ~ 20 and shows no significant drift,
// yet proves nothing about rest). The last test, and the doubt of a capped
// autocorrelation sum, are waived where the producer certified rest (it
// reports came_to_rest with t_rest: the DEM stop rule held the kinetic energy
// below its threshold over the whole window). h_res likewise from h(t);
// h_res* = h_res/h0; k_res* = f_res / (1/2 rho g h_res^2) (Eq. 3) with
// rho = rho_s (1 - n0), f_res converted kN/m -> N/m, error by the delta
// method; the worst quality of its inputs.
//
// Arrival time t_bar (Eq. 2 measured): the first time h(t) reaches h0.
// First the crossing of the smoothed h (robust to grain-scale jitter; a
// first crossing of the raw signal would come early by the noise). But a box
// average crosses late at a concave kink, by up to w/2 when h stops growing
// there (4 ms in a test). So t_bar is then refined by a least-squares hinge,
// h = h0 + s1 min(t - t_k, 0) + s2 max(t - t_k, 0), through the raw samples
// within 2w of the crossing: t_bar = t_k with its fit error (on noiseless
// curves of Eq. 17 within 0.1 ms). If the hinge fit fails, the smoothed
// crossing, doubtful. A record whose smoothed h starts at or above h0
// (alpha0 = 90) gives t_bar = t0. Missing without an h(t) channel, or if h
// never reaches h0 (h_res* < 1: the mass stopped before its front flattened).
// t_p/t_bar (the c_n sample, Eq. 11 with t_p* = c_n t_bar*) is missing for
// alpha0 = 90 deg, where t_bar = 0 and the ratio is undefined, and whenever
// t_bar is within one smoothing width of the record start.
//
// Growth rate of h(t) (Eq. 17, reconstructed, see loading_function.h), in
// the model's own form: h = h_res - (h_res - h0) exp(-beta (t - t_bar)) for
// t >= t_bar, with t_bar from Eq. 2 (as in prediction, not the measured
// crossing) and h_res the at-rest mean, so beta [1/s] is the one free
// parameter (a coarse scan in log beta, then Levenberg-Marquardt on the raw h
// samples from t_bar on). b = beta T (b is per unit t* = t/T); ExtractCaseFeatures
// expresses it with the model fit's T. Missing without h(t) or h_res, or when
// h_res - h0 is within 3 noise sigmas (nothing grows); doubtful if the
// relative error exceeds 50 % or h_res is doubtful.
//
// Impulse: trapezoidal integral of f over the whole record [t0, t_end]; it
// includes f_res (t_end - t_rest), so it depends on the record length, and
// the note says the window (compare with predictions over the same window).
// No standard error (not from a fit).
//
// c1 and c2 (Eq. 7 fit) are not set here; they stay kMissing with a note.
#pragma once

#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "impactfit/fit/features.h"
#include "impactfit/fit/loading_function.h"
#include "impactfit/core/error.h"

namespace impactfit::fit {

// One force-time record with its case. Sizes of t_s, f_kN_per_m (and h_m when
// present) must agree; t_s strictly increasing; all values finite.
struct ImpactRecord {
  std::string id;      // dataset or campaign id
  std::string source;  // "dem", "flume", "field", "synthetic"
  ImpactCase impact;   // h0, alpha0, u0, n0, ... (validated)
  double u_m_m_per_s = std::numeric_limits<double>::quiet_NaN();  // for this n0, > 0
  std::vector<double> t_s;         // sample times [s], uniform or not
  std::vector<double> f_kN_per_m;  // force per unit width [kN/m]
  std::vector<double> h_m;         // contact height [m]; empty: no h(t) channel
  // From the producer's stop rule: true = came to rest, false = stopped
  // without coming to rest (t_end reached), nullopt = not known (ingested).
  std::optional<bool> came_to_rest;
  std::optional<double> t_rest_s;  // time from which the mass was at rest
};

// Tuning of the extraction; defaults as documented above.
struct FeatureExtractionOptions {
  double smoothing_transit_fraction = 0.5;  // w = this * h0/u_m, (0, 10]
  double peak_threshold_fraction = 0.5;     // of the global max, (0, 1)
  double peak_drop_fraction = 0.2;          // fall that confirms a peak, (0, 1)
  double period_fit_cycles = 3.0;           // length of the cos^2 fit window in T0, [1, 20]
  double rest_window_fraction = 0.2;        // window when t_rest is unknown, (0, 1)
  int min_rest_window_samples = 20;         // >= 5
  double rest_drift_tolerance = 0.02;       // relative drift allowed over the window, >= 0
  // The Eq. 17 form the feature b is a rate for (ExtractCaseFeatures): b =
  // beta T for the exponential and hyperbolic forms, b = beta t_bar (Eq. 2)
  // for kPerTBar, missing there at alpha0 = 90 deg (t_bar = 0).
  ContactHeightShape contact_height_shape = ContactHeightShape::kExponential;

  // "field = value; must be ..." for each violated rule.
  Violations Validate() const;
};

// Extracts every feature except c1 and c2. Throws InputError naming the field
// for an invalid record (empty, sizes differ, time not increasing, NaN,
// invalid case or u_m) or invalid options; all violations at once.
CaseFeatures ExtractFeatures(const ImpactRecord& record,
                             const FeatureExtractionOptions& options = {});

// Mean of serially correlated samples with its standard error
// sqrt(var * tau_int / n) (tau_int as in the header essay). Exposed for tests
// and for other fits that need the same correction.
struct CorrelatedMean {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double std_error = std::numeric_limits<double>::quiet_NaN();
  double tau_int = std::numeric_limits<double>::quiet_NaN();  // >= 1
  bool tau_capped = false;  // the lag sum hit its cap: std_error is a lower bound
};
CorrelatedMean MeanWithCorrelatedError(std::span<const double> x);

// Integrated autocorrelation time of x (about its mean), >= 1; sets *capped
// when the sum reached min(n/4, 2000) lags.
double IntegratedAutocorrelationTime(std::span<const double> x, bool* capped = nullptr);

}  // namespace impactfit::fit
