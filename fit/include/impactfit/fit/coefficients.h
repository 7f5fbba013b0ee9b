// The empirical coefficients of the impact loading function (paper Eqs. 13-24).
//
// The 18 coefficients are *data*: their published values live in
// data/coefficients/published.json and are read at run time; code never
// repeats them as literals. This header fixes only their names (a public
// contract: files and JSON use them), the law each belongs to, the equation
// it appears in and its unit. Values are stored in a flat array indexed by
// `Coef` so that templated model code (and Ceres parameter blocks) can read
// them as `const T*`.
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace impactfit::fit {

enum class Coef : int {
  kA1Slope = 0,   // a1 = a1_slope*alpha0 + a1_intercept (Eq. 14) [1/deg]
  kA1Intercept,   // [-]
  kKresBreak,     // Fr0 below which k_res* rises linearly (Eq. 15) [-]
  kKresExponent,  // k_res* = 1 + (k_p - 1)*Fr0^kres_exponent, Fr0 > 1 (Eq. 15)
  kCnSlope,       // c_n = cn_slope*Psi0 + cn_intercept (Eq. 16)
  kCnIntercept,
  kBDecay,        // b = a2*exp(b_decay*Fr0) (Eq. 18)
  kA2Quad,        // a2 = a2_quad*alpha0^2 + a2_lin*alpha0 + a2_const (Eq. 19) [1/deg^2]
  kA2Lin,         // [1/deg]
  kA2Const,       // [-]
  kUrCoeff,       // u_r = ur_coeff*u_m*Fr0^ur_exponent (Eq. 20)
  kUrExponent,
  kC1Amp,         // c1 = c1_amp*exp(-Fr0) + a3 (Eq. 21)
  kA3Slope,       // a3 = a3_slope*alpha0 + a3_intercept (Eq. 22) [1/deg]
  kA3Intercept,
  kC2Slope,       // c2 = c2_slope*Fr0 + a4 (Eq. 23)
  kA4Slope,       // a4 = a4_slope*alpha0 + a4_intercept (Eq. 24) [1/deg]
  kA4Intercept,
};
inline constexpr std::size_t kNumCoefficients = 18;

constexpr std::size_t Index(Coef c) { return static_cast<std::size_t>(c); }

// Static description of one coefficient.
struct CoefficientInfo {
  Coef id;
  std::string_view name;      // e.g. "a1_slope" (fixed: docs/model.md §4)
  std::string_view law;       // e.g. "a1", "kres", "cn", "b", "ur", "c1", "c2"
  std::string_view equation;  // e.g. "Eq. 14"
  std::string_view unit;      // "-" when dimensionless
};

// All 18 in `Coef` order.
const std::array<CoefficientInfo, kNumCoefficients>& CoefficientTable();

// Looks a coefficient up by its fixed name.
std::optional<Coef> CoefficientByName(std::string_view name);

// The names of the laws, in the order of the fit chain.
const std::array<std::string_view, 7>& LawNames();

// The form of the reconstructed Eq. 17 (the contact height h*(t*) for
// t* >= t_bar*, docs/model.md §6), and so what the b law (Eqs. 18-19) means:
//   kExponential: h_res* - (h_res* - 1) exp(-b (t* - t_bar*)), b per unit T;
//   kHyperbolic:  1 + (h_res* - 1) b tau/(1 + b tau), tau = t* - t_bar*;
//   kPerTBar:     h_res* - (h_res* - 1) exp(-b (t*/t_bar* - 1)), b per unit
//                 t_bar (undefined at alpha0 = 90 deg, where t_bar = 0).
enum class ContactHeightShape { kExponential, kHyperbolic, kPerTBar };

// "exponential", "hyperbolic", "tbar" (the CLI's and the coefficient file's names).
std::string_view ContactHeightShapeName(ContactHeightShape shape);
// The shape of a name above; nullopt for any other text.
std::optional<ContactHeightShape> ContactHeightShapeByName(std::string_view name);

// Material constants the loading function needs beside the coefficients.
// k_p follows from the residual friction angle phi' = 36 deg, n_cr is the
// critical-state porosity, u_m the compression-wave velocity (all paper §2,
// §3.1.2). Also data: they come from the same coefficient file.
// u_m depends strongly on the porosity (a refit's confined tests measure it
// per n0); a set may therefore carry a table of (n0, u_m), read by every
// prediction through UmAt, so that a refitted set predicts with the u_m its
// fit used. Without a table the single u_m holds for every n0 (the
// published set: 160 m/s, measured at n0 = 0.45).
struct MaterialConstants {
  double k_p = std::numeric_limits<double>::quiet_NaN();   // passive thrust coefficient [-]
  double n_cr = std::numeric_limits<double>::quiet_NaN();  // critical-state porosity [-]
  double u_m_m_per_s = std::numeric_limits<double>::quiet_NaN();  // compression-wave velocity
  // (n0, u_m [m/s]) sorted by n0, distinct n0; empty: u_m_m_per_s for every n0.
  std::vector<std::pair<double, double>> u_m_by_n0;

  // u_m at porosity n0: linear interpolation in the table, its end values
  // beyond it (the validity envelope flags such n0); u_m_m_per_s without one.
  double UmAt(double n0) const;
  // The one u_m of a case that carries its own (the table no longer applies).
  void SetCaseUm(double u_m) {
    u_m_m_per_s = u_m;
    u_m_by_n0.clear();
  }
};

// The one check of material constants every command applies (coefficient
// files when read, --um overrides): k_p in (1, 100] (a passive thrust
// coefficient, above 1), n_cr in (0, 1) (a porosity), u_m in (0, 10000] m/s
// (a compression-wave velocity; granular media: 100-500 m/s). Returns one
// "name = value; must be ..." line per violation, empty when valid.
std::vector<std::string> ValidateMaterialConstants(const MaterialConstants& m);

// A closed interval [lo, hi].
struct Range {
  double lo = std::numeric_limits<double>::quiet_NaN();
  double hi = std::numeric_limits<double>::quiet_NaN();
  bool Contains(double x) const { return x >= lo && x <= hi; }
};

// Where a coefficient set may be trusted (paper §4.2): the paper's general
// conditions plus the envelope of the cases behind the fit (for the published
// set, Table 2). A refitted set carries the envelope of its own cases.
struct ValidityDomain {
  double fr0_max = std::numeric_limits<double>::quiet_NaN();         // Fr0 < fr0_max
  double alpha0_min_deg = std::numeric_limits<double>::quiet_NaN();  // alpha0 >= this
  double l_over_h0_min = std::numeric_limits<double>::quiet_NaN();   // L/h0 >= this
  double d_over_h0_max = std::numeric_limits<double>::quiet_NaN();   // D/h0 <= this
  Range h0_m, alpha0_deg, n0, u0_m_per_s, L_m;                      // data envelope
};

// One complete coefficient set: values plus where they came from.
struct CoefficientSet {
  std::array<double, kNumCoefficients> values;  // indexed by Coef
  MaterialConstants material;
  ValidityDomain domain;
  std::string source;  // citation or the command that produced the set
  // The Eq. 17 form the set's b law is a rate for (coefficient file key
  // "contact_height_shape"; exponential when the file has none, as the
  // published one). Predictions use it unless told otherwise.
  ContactHeightShape contact_height_shape = ContactHeightShape::kExponential;
  // Whether the file stated it (a file without the key makes no claim, so a
  // --contact-height differing from it is not warned about).
  bool contact_height_shape_stated = false;
  // What the set may be used for: the published set is for design; a refit
  // carries its recalibration's verdict (predict and check warn when not).
  struct Fitness {
    bool for_design = true;
    std::string verdict;
  } fitness;
  // Covariance of the coefficients, kNumCoefficients^2 row-major in Coef
  // order (block-diagonal per law for the staged fits: the laws are fitted to
  // different features); empty when unknown (the published set).
  std::vector<double> covariance;
  // Scatter of DEM cases about the laws' predictions (model discrepancy), as
  // measured by the recalibration's leave-one-out: RMS over the held-out
  // cases of log(predicted/DEM) for the peak, impulse and residual force,
  // and of the NRMSE of f(t); `cases` = how many. NaN when unknown.
  struct Scatter {
    double log_f_p = std::numeric_limits<double>::quiet_NaN();
    double log_impulse = std::numeric_limits<double>::quiet_NaN();
    double log_f_res = std::numeric_limits<double>::quiet_NaN();
    double nrmse = std::numeric_limits<double>::quiet_NaN();
    int cases = 0;
  } scatter;

  CoefficientSet() { values.fill(std::numeric_limits<double>::quiet_NaN()); }
  double& operator[](Coef c) { return values[Index(c)]; }
  double operator[](Coef c) const { return values[Index(c)]; }
  const double* data() const { return values.data(); }
};

}  // namespace impactfit::fit
