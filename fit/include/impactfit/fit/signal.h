// Pre-processing of measured force-time signals: baseline (tare) removal,
// impact-onset detection, a zero-phase Butterworth low-pass and resampling
// to a uniform step. Pure functions on vectors; no files (data/ records each
// step as provenance and keeps the raw signal).
//
// Baseline. The pre-impact samples (t < window_end) are the load cell's
// offset plus noise: their mean is the tare to subtract and their standard
// deviation sigma the noise level used by the onset detector.
//
// Onset. The impact starts at the first sample i after the baseline window
// such that x - mean > k sigma for `sustain` consecutive samples (one-sided:
// an impact pushes the wall, so the force rises). Requiring a sustained
// crossing keeps single noise spikes (a k sigma excursion has probability
// ~3e-7 per sample for Gaussian noise at k = 5) from triggering it. The
// onset time is that sample's time, without interpolation: its error is at
// most one sampling step.
//
// Low-pass. An order-n Butterworth low-pass has |H_a(jw)|^2 = 1/(1 +
// (w/wc)^2n). It is made digital with the bilinear transform
// s = (1/K)(1 - z^-1)/(1 + z^-1), K = tan(pi fc/fs) (pre-warped so the
// cut-off lands exactly at fc), as a cascade of second-order sections (plus
// one first-order section for odd n), each from an analog pole pair
// s^2 + 2 sin(theta_k) s + 1, theta_k = (2k + 1) pi/(2n). Filtering forward
// then backward cancels the phase (no time shift of the peak) and squares
// the gain: a sine of frequency f comes out multiplied by exactly
//   G(f) = 1/(1 + (tan(pi f/fs)/tan(pi fc/fs))^(2n)),
// 1/2 at the cut-off. The ends are handled as scipy's filtfilt does: the
// signal is extended by an odd reflection about its end values (padlen
// samples, here the larger of 3(2 sections + 1) and one cut-off period) and
// each section starts from its steady state for the first padded value, so
// a constant signal passes unchanged.
//
// Resampling. Linear interpolation onto t0, t0 + dt, ... <= t_end. It does
// not low-pass: when the new step is coarser than the old one, filter first
// (cut-off below 1/(2 dt)) or the signal aliases.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace impactfit::fit {

struct BaselineStats {
  double mean = 0;   // tare, the signal's unit
  double sigma = 0;  // sample standard deviation
  std::size_t samples = 0;
};

// Statistics of the samples with t < window_end_s. Throws InputError unless
// the window holds at least 2 samples.
BaselineStats MeasureBaseline(const std::vector<double>& t_s, const std::vector<double>& x,
                              double window_end_s);

// Index of the first sustained crossing of mean + k_sigma sigma at or after
// `first_index`; nullopt when there is none.
std::optional<std::size_t> DetectOnset(const std::vector<double>& x, const BaselineStats& baseline,
                                       std::size_t first_index, double k_sigma,
                                       std::size_t sustain_samples);

// One second-order section, a0 = 1 (b2 = a2 = 0 for a first-order one).
struct Biquad {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
};

// "field = value; must be ..." for each bad low-pass setting.
std::vector<std::string> ValidateLowPass(int order, double cutoff_Hz, double sample_rate_Hz);
// Throws InputError on bad settings (see ValidateLowPass).
std::vector<Biquad> DesignButterworthLowPass(int order, double cutoff_Hz, double sample_rate_Hz);
// Gain of the forward-backward filter at frequency f (the formula above).
double ZeroPhaseButterworthGain(int order, double cutoff_Hz, double sample_rate_Hz, double f_Hz);
// Forward-backward filtering with odd-reflection padding (see the essay).
std::vector<double> FilterForwardBackward(const std::vector<Biquad>& sections,
                                          const std::vector<double>& x, std::size_t padlen);
// The whole low-pass: design + forward-backward filtering of a signal
// sampled every dt_s.
std::vector<double> LowPassZeroPhase(const std::vector<double>& x, double dt_s, double cutoff_Hz,
                                     int order);

// Mean step if every step is within rel_tol of it, else nullopt.
std::optional<double> UniformStep(const std::vector<double>& t_s, double rel_tol = 1e-6);
// t0, t0 + dt, ... up to t1 (inclusive within 1e-9 dt).
std::vector<double> UniformTimes(double t0_s, double t1_s, double dt_s);
// Linear interpolation of x(t) (`components` values per sample, row-major)
// at t_new, which must lie within [t.front(), t.back()].
std::vector<double> InterpolateLinear(const std::vector<double>& t_s, const std::vector<double>& x,
                                      const std::vector<double>& t_new_s,
                                      std::size_t components = 1);

}  // namespace impactfit::fit
