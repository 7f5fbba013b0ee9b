#include "impactfit/fit/design.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <set>
#include <sstream>
#include <tuple>

#include "impactfit/core/error.h"
#include "impactfit/fit/laws.h"
#include "impactfit/fit/student_t.h"

namespace impactfit::fit {
namespace {

constexpr std::size_t N = kNumCoefficients;
constexpr std::size_t kLaws = 7;

using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;

// The coefficients of law l, in Coef order (laws.h's argument order).
const std::vector<Coef>& LawCoefficients(std::size_t l) {
  static const std::array<std::vector<Coef>, kLaws> table = {{
      {Coef::kA1Slope, Coef::kA1Intercept},
      {Coef::kKresBreak, Coef::kKresExponent},
      {Coef::kCnSlope, Coef::kCnIntercept},
      {Coef::kBDecay, Coef::kA2Quad, Coef::kA2Lin, Coef::kA2Const},
      {Coef::kUrCoeff, Coef::kUrExponent},
      {Coef::kC1Amp, Coef::kA3Slope, Coef::kA3Intercept},
      {Coef::kC2Slope, Coef::kA4Slope, Coef::kA4Intercept},
  }};
  return table[l];
}

// Whether law l's noise is relative to its value (positive quantities that
// scale with the case) or absolute.
constexpr std::array<bool, kLaws> kRelativeNoise = {true, true, false, true, true, false, false};
// The noise used for a law the file gives no variance for (one case, one
// feature): synthetic_features.h's defaults.
constexpr std::array<double, kLaws> kDefaultNoise = {0.02, 0.02, 0.02, 0.03, 0.02, 0.02, 0.02};

// m_l(x; theta), NaN where the law is undefined.
double LawValue(std::size_t l, const ImpactCase& c, const MaterialConstants& m,
                const std::array<double, N>& v) {
  const double fr0 = c.Froude();
  const auto k = [&v](Coef id) { return v[Index(id)]; };
  switch (l) {
    case 0: {
      const double sq = HresStarSquared(fr0, c.alpha0_deg, k(Coef::kA1Slope), k(Coef::kA1Intercept));
      return sq > 0 ? std::sqrt(sq) : std::numeric_limits<double>::quiet_NaN();
    }
    case 1:
      if (!(k(Coef::kKresBreak) > 0)) return std::numeric_limits<double>::quiet_NaN();
      return KresStar(fr0, m.k_p, k(Coef::kKresBreak), k(Coef::kKresExponent));
    case 2:
      return Cn(c.n0 - m.n_cr, k(Coef::kCnSlope), k(Coef::kCnIntercept));
    case 3:
      return GrowthRateB(fr0, c.alpha0_deg, k(Coef::kBDecay), k(Coef::kA2Quad), k(Coef::kA2Lin),
                         k(Coef::kA2Const));
    case 4:
      return RarefactionVelocity(fr0, m.UmAt(c.n0), k(Coef::kUrCoeff), k(Coef::kUrExponent));
    case 5:
      return DecayShapeC1(fr0, c.alpha0_deg, k(Coef::kC1Amp), k(Coef::kA3Slope),
                          k(Coef::kA3Intercept));
    default:
      return DecaySpeedC2(fr0, c.alpha0_deg, k(Coef::kC2Slope), k(Coef::kA4Slope),
                          k(Coef::kA4Intercept));
  }
}

// The contact height grows past h0 (Eq. 17, the b law) only where the
// deposit ends higher than the flow, h_res* > 1, and its growth rate is
// measurable only a margin above that: on the 80 paper-resolution records
// b is missing for every case with h_res* < 1, doubtful for 13 of the 14
// with h_res* in [1, 1.25), and good for most above.
constexpr double kMinHresStarForB = 1.25;

// Whether a new case informs law l (its feature can be measured): c_n not
// at alpha0 = 90 deg (t_bar = 0), b only where h_res* (by the current a1
// law) exceeds kMinHresStarForB.
bool Observes(std::size_t l, const ImpactCase& c, const std::array<double, kNumCoefficients>& v) {
  if (l == 2) return c.alpha0_deg < 90.0;
  if (l == 3) {
    const double fr0 = c.Froude();
    const double sq = HresStarSquared(fr0, c.alpha0_deg, v[Index(Coef::kA1Slope)],
                                      v[Index(Coef::kA1Intercept)]);
    return sq > kMinHresStarForB * kMinHresStarForB;
  }
  return true;
}

// Whether a training case's feature entered law l's fit (good quality, as
// the fits' default excludes doubtful features).
bool TrainingObserves(std::size_t l, const CaseFeatures& f) {
  const Measured* m = nullptr;
  switch (l) {
    case 0: m = &f.h_res_star; break;
    case 1: m = &f.k_res_star; break;
    case 2: m = &f.tp_over_tbar; break;
    case 3: m = &f.b; break;
    case 4: m = &f.u_r_m_per_s; break;
    case 5: m = &f.c1; break;
    default: m = &f.c2; break;
  }
  return m->quality == Quality::kGood && (l != 2 || f.impact.alpha0_deg < 90.0);
}

bool InsideValidity(const ImpactCase& c, const ValidityDomain& d) {
  if (std::isfinite(d.fr0_max) && !(c.Froude() < d.fr0_max)) return false;
  if (std::isfinite(d.alpha0_min_deg) && c.alpha0_deg < d.alpha0_min_deg) return false;
  if (std::isfinite(d.l_over_h0_min) && c.L_m && *c.L_m / c.h0_m < d.l_over_h0_min) return false;
  return true;
}

// The linearised information model in scaled coordinates z_j = theta_j/d_j.
class Model {
 public:
  Model(const CoefficientSet& set, double unknown_prior_rel_sd) : set_(set) {
    for (std::size_t j = 0; j < N; ++j)
      if (!std::isfinite(set.values[j]))
        throw InputError("coefficient " + std::string(CoefficientTable()[j].name) +
                         " has no finite value: no design can be computed about it");
    const bool have_cov = set.covariance.size() == N * N;
    for (std::size_t j = 0; j < N; ++j) {
      const double var = have_cov ? set.covariance[j * N + j] : 0.0;
      known_[j] = std::isfinite(var) && var > 0;
      scale_[j] = known_[j] ? std::sqrt(var)
                            : unknown_prior_rel_sd * std::max(std::abs(set.values[j]), 1e-6);
    }
    // Prior covariance C0 in scaled coordinates: the correlation block of
    // the known coefficients, the identity for the unknown ones.
    cov_ = Mat::Identity(N, N);
    for (std::size_t a = 0; a < N; ++a)
      for (std::size_t b = 0; b < N; ++b)
        if (a != b && known_[a] && known_[b]) {
          const double s = set.covariance[a * N + b];
          cov_(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) =
              std::isfinite(s) ? s / (scale_[a] * scale_[b]) : 0.0;
        }
    // Guard a covariance that is not quite positive definite (rounding in
    // the file): clip its eigenvalues at a small floor.
    Eigen::SelfAdjointEigenSolver<Mat> es(cov_);
    Vec ev = es.eigenvalues();
    if (ev.minCoeff() < 1e-10) {
      for (Eigen::Index i = 0; i < ev.size(); ++i) ev(i) = std::max(ev(i), 1e-10);
      cov_ = es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
    }
  }

  // Unit-noise gradient of law l at case c, in scaled coordinates; empty
  // (zero size) where the law is undefined at or about the case.
  Vec LawRow(std::size_t l, const ImpactCase& c) const {
    Vec g = Vec::Zero(N);
    const double m0 = LawValue(l, c, set_.material, set_.values);
    if (!std::isfinite(m0) || (kRelativeNoise[l] && !(std::abs(m0) > 0))) return {};
    for (Coef id : LawCoefficients(l)) {
      const std::size_t j = Index(id);
      const double h = 1e-4 * scale_[j];
      std::array<double, N> up = set_.values, down = set_.values;
      up[j] += h;
      down[j] -= h;
      const double a = LawValue(l, c, set_.material, up), b = LawValue(l, c, set_.material, down);
      if (!std::isfinite(a) || !std::isfinite(b)) return {};
      g(static_cast<Eigen::Index>(j)) = (a - b) / 2.0;  // d m / d z_j (h = 1e-4 d_j: divide by 1e-4)
    }
    g /= 1e-4;
    if (kRelativeNoise[l]) g /= std::abs(m0);
    return g;
  }

  // Calibrates the per-law noise against the prior covariance on the
  // training design.
  void Calibrate(const std::vector<CaseFeatures>& training, std::vector<std::string>* notes) {
    for (std::size_t l = 0; l < kLaws; ++l) {
      std::vector<Eigen::Index> idx;
      for (Coef id : LawCoefficients(l))
        if (known_[Index(id)]) idx.push_back(static_cast<Eigen::Index>(Index(id)));
      Mat A = Mat::Zero(N, N);
      int n = 0;
      for (const CaseFeatures& f : training) {
        if (!InsideValidity(f.impact, set_.domain) || !TrainingObserves(l, f)) continue;
        const Vec g = LawRow(l, f.impact);
        if (g.size() == 0) continue;
        A += g * g.transpose();
        ++n;
      }
      const std::string law(LawNames()[l]);
      double trace = 0;
      for (Eigen::Index a : idx)
        for (Eigen::Index b : idx) trace += A(a, b) * cov_(b, a);
      if (!idx.empty() && n > static_cast<int>(idx.size()) && trace > 0) {
        noise_[l] = std::sqrt(trace / static_cast<double>(idx.size()));
        std::ostringstream s;
        s << "law " << law << ": one case's noise " << noise_[l]
          << (kRelativeNoise[l] ? " (relative)" : " (absolute)") << ", calibrated on " << n
          << " training cases against the file's covariance";
        notes->push_back(s.str());
      } else {
        // Scaled coordinates: the noise enters relative to d, so the default
        // level is expressed per unit of the law's value.
        noise_[l] = kDefaultNoise[l];
        notes->push_back("law " + law + ": no covariance to calibrate against (" +
                         std::to_string(n) + " training cases), default noise " +
                         std::to_string(kDefaultNoise[l]) +
                         (kRelativeNoise[l] ? " relative" : " absolute"));
      }
    }
    for (std::size_t j = 0; j < N; ++j)
      if (!known_[j])
        notes->push_back("coefficient " + std::string(CoefficientTable()[j].name) +
                         ": no variance in the file; vague prior sd " +
                         std::to_string(scale_[j]));
  }

  // The whitened rows a case adds (one per law it informs), as columns.
  Mat Rows(const ImpactCase& c) const {
    std::vector<Vec> rows;
    if (!InsideValidity(c, set_.domain)) return Mat(N, 0);  // the fits would leave it out
    for (std::size_t l = 0; l < kLaws; ++l) {
      if (!Observes(l, c, set_.values)) continue;
      Vec g = LawRow(l, c);
      if (g.size() == 0) continue;
      rows.push_back(g / noise_[l]);
    }
    Mat R(N, static_cast<Eigen::Index>(rows.size()));
    for (std::size_t i = 0; i < rows.size(); ++i) R.col(static_cast<Eigen::Index>(i)) = rows[i];
    return R;
  }

  // Adds the information of the cases (Woodbury on the scaled covariance).
  void Add(const Mat& R) {
    if (R.cols() == 0) return;
    const Mat CR = cov_ * R;
    const Mat S = Mat::Identity(R.cols(), R.cols()) + R.transpose() * CR;
    cov_ -= CR * S.ldlt().solve(CR.transpose());
    cov_ = 0.5 * (cov_ + cov_.transpose());
  }

  // log det(I + R^T C R): the D-criterion gain of adding R.
  double LogDetGain(const Mat& R) const {
    if (R.cols() == 0) return 0.0;
    const Mat S = Mat::Identity(R.cols(), R.cols()) + R.transpose() * cov_ * R;
    const Eigen::LLT<Mat> llt(S);
    if (llt.info() != Eigen::Success) return 0.0;
    return 2.0 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
  }

  // The covariance after adding R, without keeping it.
  Mat CovarianceAfter(const Mat& R) const {
    if (R.cols() == 0) return cov_;
    const Mat CR = cov_ * R;
    const Mat S = Mat::Identity(R.cols(), R.cols()) + R.transpose() * CR;
    return cov_ - CR * S.ldlt().solve(CR.transpose());
  }

  double Sd(std::size_t j) const {
    return scale_[j] * std::sqrt(std::max(cov_(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(j)), 0.0));
  }
  const Mat& cov() const { return cov_; }
  double scale(std::size_t j) const { return scale_[j]; }
  bool known(std::size_t j) const { return known_[j]; }
  double noise(std::size_t l) const { return noise_[l]; }
  const CoefficientSet& set() const { return set_; }

 private:
  const CoefficientSet& set_;
  std::array<bool, N> known_{};
  std::array<double, N> scale_{};
  std::array<double, kLaws> noise_{};
  Mat cov_;
};

// Gradients of log f_p, log impulse, log f_res of a target case with
// respect to the scaled coefficients; rows that cannot be evaluated are
// dropped.
struct TargetRow {
  Vec g;
  double scatter = 0;  // s_Q, log space
};

std::vector<TargetRow> TargetRows(const Model& model, const ImpactCase& c) {
  const CoefficientSet& set = model.set();
  const auto evaluate = [&c](const CoefficientSet& s, std::array<double, 3>* q) {
    try {
      const LoadingFunction lf(c, s, s.contact_height_shape);
      Curve curve;
      const double t_end = lf.SettleTime_s();
      lf.Sample(t_end, std::min(1e-3, t_end / 2000.0), &curve);
      const PredictionSummary sum = lf.Summarize(curve);
      *q = {sum.f_p_kN_per_m, sum.impulse_kNs_per_m, sum.f_res_kN_per_m};
      return (*q)[0] > 0 && (*q)[1] > 0 && (*q)[2] > 0;
    } catch (const InputError&) {
      return false;
    }
  };
  std::array<double, 3> q0{};
  if (!evaluate(set, &q0)) return {};
  std::array<Vec, 3> g = {Vec::Zero(N), Vec::Zero(N), Vec::Zero(N)};
  for (std::size_t j = 0; j < N; ++j) {
    const double h = 1e-3 * model.scale(j);
    CoefficientSet up = set, down = set;
    up.values[j] += h;
    down.values[j] -= h;
    std::array<double, 3> a{}, b{};
    if (!evaluate(up, &a) || !evaluate(down, &b)) continue;
    for (std::size_t k = 0; k < 3; ++k)
      g[k](static_cast<Eigen::Index>(j)) = (std::log(a[k]) - std::log(b[k])) / 2e-3;
  }
  const auto& sc = set.scatter;
  const std::array<double, 3> scatter = {sc.log_f_p, sc.log_impulse, sc.log_f_res};
  std::vector<TargetRow> out;
  for (std::size_t k = 0; k < 3; ++k)
    out.push_back({g[k], std::isfinite(scatter[k]) ? scatter[k] : 0.0});
  return out;
}

double MeanBandWidth(const std::vector<TargetRow>& rows, const Mat& cov, double z) {
  if (rows.empty()) return 0.0;
  double sum = 0;
  for (const TargetRow& r : rows) sum += 2 * z * std::sqrt(r.g.dot(cov * r.g) + r.scatter * r.scatter);
  return sum / static_cast<double>(rows.size());
}

std::array<CoefficientWidth, N> Widths(const Model& before, const Model& after, double z) {
  std::array<CoefficientWidth, N> w{};
  for (std::size_t j = 0; j < N; ++j) {
    w[j].id = static_cast<Coef>(j);
    w[j].before = 2 * z * before.Sd(j);
    w[j].after = 2 * z * after.Sd(j);
    w[j].from_prior = !before.known(j);
  }
  return w;
}

}  // namespace

const char* ToString(DesignCriterion c) {
  return c == DesignCriterion::kDOptimal ? "d-optimal" : "band";
}

std::optional<DesignCriterion> DesignCriterionByName(const std::string& name) {
  if (name == "d-optimal") return DesignCriterion::kDOptimal;
  if (name == "band") return DesignCriterion::kPredictionBand;
  return std::nullopt;
}

Violations DesignOptions::Validate() const {
  Violations v;
  if (count < 1) v.Add("count = " + std::to_string(count) + "; must be >= 1");
  if (budget_cpu_s && !(*budget_cpu_s > 0 && std::isfinite(*budget_cpu_s)))
    v.Add("budget = " + std::to_string(*budget_cpu_s) + " CPU s; must be > 0");
  if (criterion == DesignCriterion::kPredictionBand && targets.empty())
    v.Add("targets: none; the band criterion needs at least one target case");
  if (!(unknown_prior_rel_sd > 0 && std::isfinite(unknown_prior_rel_sd)))
    v.Add("unknown_prior_rel_sd = " + std::to_string(unknown_prior_rel_sd) + "; must be > 0");
  if (!(level > 0 && level < 1)) v.Add("level = " + std::to_string(level) + "; must be in (0, 1)");
  return v;
}

Violations DesignDomain::Validate() const {
  Violations v;
  const auto check = [&v](const char* name, const Range& r, double lo, double hi) {
    if (!(std::isfinite(r.lo) && std::isfinite(r.hi) && r.lo <= r.hi && r.lo >= lo && r.hi <= hi)) {
      std::ostringstream s;
      s << name << " = " << r.lo << ":" << r.hi << "; must be LO:HI with " << lo << " <= LO <= HI <= "
        << hi;
      v.Add(s.str());
    }
  };
  check("h0", h0_m, 1e-3, 1e3);
  check("alpha0", alpha0_deg, 1.0, 90.0);
  check("u0", u0_m_per_s, 1e-3, 1e3);
  check("n0", n0, 0.01, 0.99);
  check("L", L_m, 1e-3, 1e5);
  if (!(n0_step > 0 && n0_step <= 0.5)) v.Add("n0 step = " + std::to_string(n0_step) + "; must be in (0, 0.5]");
  return v;
}

DesignResult ProposeDesign(const CoefficientSet& current, const std::vector<CaseFeatures>& training,
                           const std::vector<DesignCandidate>& candidates,
                           const DesignOptions& options) {
  if (auto v = options.Validate(); !v.empty()) throw InputError(v.front());
  if (candidates.empty()) throw InputError("candidates: none; give at least one candidate case");
  for (const DesignCandidate& c : candidates)
    if (!(c.cpu_s > 0 && std::isfinite(c.cpu_s)))
      throw InputError("candidate " + c.id + ": cpu_s = " + std::to_string(c.cpu_s) +
                       "; must be > 0");
  DesignResult out;
  Model model(current, options.unknown_prior_rel_sd);
  model.Calibrate(training, &out.notes);
  const Model before = model;
  for (std::size_t l = 0; l < kLaws; ++l) out.law_noise[l] = model.noise(l);
  const double z = StudentTQuantile(0.5 * (1 + options.level), 1e9);

  std::vector<Mat> rows;
  rows.reserve(candidates.size());
  for (const DesignCandidate& c : candidates) rows.push_back(model.Rows(c.impact));
  std::vector<TargetRow> targets;
  if (!options.targets.empty()) {
    for (const ImpactCase& t : options.targets) {
      auto r = TargetRows(model, t);
      targets.insert(targets.end(), r.begin(), r.end());
    }
    if (targets.empty())
      throw InputError("targets: the loading function is undefined at every target case");
    out.band_width_before = MeanBandWidth(targets, model.cov(), z);
  }

  std::vector<bool> taken(candidates.size(), false);
  double spent = 0;
  while (static_cast<int>(out.picks.size()) < options.count) {
    double best_score = 0, best_gain = 0;
    std::size_t best = candidates.size();
    const double band_now = options.criterion == DesignCriterion::kPredictionBand
                                ? MeanBandWidth(targets, model.cov(), z)
                                : 0.0;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (taken[i] || rows[i].cols() == 0) continue;
      if (options.budget_cpu_s && spent + candidates[i].cpu_s > *options.budget_cpu_s) continue;
      const double gain = options.criterion == DesignCriterion::kDOptimal
                              ? model.LogDetGain(rows[i])
                              : band_now - MeanBandWidth(targets, model.CovarianceAfter(rows[i]), z);
      const double score = options.per_cpu_second ? gain / candidates[i].cpu_s : gain;
      if (best == candidates.size() || score > best_score) {
        best = i;
        best_score = score;
        best_gain = gain;
      }
    }
    if (best == candidates.size()) break;
    taken[best] = true;
    out.log_det_gain += model.LogDetGain(rows[best]);
    model.Add(rows[best]);
    spent += candidates[best].cpu_s;
    out.picks.push_back({best, best_gain, candidates[best].cpu_s,
                         best_gain / candidates[best].cpu_s});
  }
  out.cpu_s = spent;
  if (!targets.empty()) out.band_width_after = MeanBandWidth(targets, model.cov(), z);
  out.widths = Widths(before, model, z);
  return out;
}

std::array<CoefficientWidth, kNumCoefficients> PredictedWidths(
    const CoefficientSet& current, const std::vector<CaseFeatures>& training,
    const std::vector<ImpactCase>& added, double unknown_prior_rel_sd) {
  Model model(current, unknown_prior_rel_sd);
  std::vector<std::string> notes;
  model.Calibrate(training, &notes);
  const Model before = model;
  for (const ImpactCase& c : added) model.Add(model.Rows(c));
  return Widths(before, model, StudentTQuantile(0.975, 1e9));
}

std::vector<ImpactCase> SpaceFillingCases(const DesignDomain& domain, int count,
                                          std::uint64_t seed, const ValidityDomain& validity) {
  if (auto v = domain.Validate(); !v.empty()) throw InputError(v.front());
  if (count < 1) throw InputError("count = " + std::to_string(count) + "; must be >= 1");
  // Halton radical inverses in bases 2, 3, 5, 7, 11 with a seeded
  // Cranley-Patterson rotation (a uniform shift modulo 1 per dimension).
  constexpr std::array<int, 5> kBases = {2, 3, 5, 7, 11};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::array<double, 5> shift{};
  for (double& s : shift) s = unit(rng);
  const auto radical_inverse = [](std::uint64_t i, int base) {
    double f = 1, r = 0;
    while (i > 0) {
      f /= base;
      r += f * static_cast<double>(i % static_cast<std::uint64_t>(base));
      i /= static_cast<std::uint64_t>(base);
    }
    return r;
  };
  const auto place = [](const Range& r, double u, double step) {
    const double x = r.lo + u * (r.hi - r.lo);
    double q = std::round(x / step) * step;
    if (q < r.lo) q += step;
    if (q > r.hi) q -= step;
    if (q < r.lo || r.hi - r.lo < step) q = 0.5 * (r.lo + r.hi);
    // The decimal the step shows (2.9, not 2.9000000000000004).
    char text[32];
    std::snprintf(text, sizeof text, "%.10g", q);
    return std::strtod(text, nullptr);
  };
  std::vector<ImpactCase> out;
  std::set<std::tuple<long long, long long, long long, long long, long long>> seen;
  const std::uint64_t max_draws = std::uint64_t{50} * static_cast<std::uint64_t>(count);
  for (std::uint64_t i = 1; i <= max_draws && static_cast<int>(out.size()) < count; ++i) {
    std::array<double, 5> u{};
    for (std::size_t d = 0; d < 5; ++d) u[d] = std::fmod(radical_inverse(i, kBases[d]) + shift[d], 1.0);
    ImpactCase c;
    c.h0_m = place(domain.h0_m, u[0], 0.05);
    c.alpha0_deg = place(domain.alpha0_deg, u[1], 1.0);
    c.u0_m_per_s = place(domain.u0_m_per_s, u[2], 0.1);
    c.n0 = place(domain.n0, u[3], domain.n0_step);
    c.L_m = place(domain.L_m, u[4], 1.0);
    if (!InsideValidity(c, validity)) continue;
    const auto key = std::make_tuple(std::llround(c.h0_m * 1e4), std::llround(c.alpha0_deg * 1e4),
                                     std::llround(c.u0_m_per_s * 1e4), std::llround(c.n0 * 1e4),
                                     std::llround(*c.L_m * 1e4));
    if (!seen.insert(key).second) continue;
    out.push_back(c);
  }
  return out;
}

std::vector<std::size_t> CheapSpaceFillingSeed(const std::vector<DesignCandidate>& candidates,
                                               std::size_t k) {
  const std::size_t n = candidates.size();
  if (n == 0) return {};
  std::vector<std::array<double, 3>> x(n);
  std::array<double, 3> lo, hi;
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < n; ++i) {
    const ImpactCase& c = candidates[i].impact;
    x[i] = {c.Froude(), c.alpha0_deg, c.n0};
    for (std::size_t d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], x[i][d]);
      hi[d] = std::max(hi[d], x[i][d]);
    }
  }
  for (auto& p : x)
    for (std::size_t d = 0; d < 3; ++d) p[d] = hi[d] > lo[d] ? (p[d] - lo[d]) / (hi[d] - lo[d]) : 0.5;
  std::vector<double> sorted;
  for (const DesignCandidate& c : candidates) sorted.push_back(c.cpu_s);
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[n / 2] > 0 ? sorted[n / 2] : 1.0;
  std::size_t first = 0;
  for (std::size_t i = 1; i < n; ++i)
    if (candidates[i].cpu_s < candidates[first].cpu_s) first = i;
  std::vector<std::size_t> out = {first};
  std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
  while (out.size() < std::min(k, n)) {
    const std::size_t last = out.back();
    std::size_t pick = n;
    double far = -1;
    for (std::size_t i = 0; i < n; ++i) {
      double d2 = 0;
      for (std::size_t d = 0; d < 3; ++d) d2 += (x[i][d] - x[last][d]) * (x[i][d] - x[last][d]);
      nearest[i] = std::min(nearest[i], std::sqrt(d2));
      if (std::find(out.begin(), out.end(), i) != out.end()) continue;
      const double score = nearest[i] / std::sqrt(std::max(candidates[i].cpu_s, 1e-12) / median);
      if (score > far) {
        far = score;
        pick = i;
      }
    }
    if (pick == n) break;
    out.push_back(pick);
  }
  return out;
}

}  // namespace impactfit::fit
