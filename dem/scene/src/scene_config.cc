#include "impactfit/scene/scene_config.h"

#include <charconv>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "impactfit/core/format.h"

namespace impactfit::scene {

PrismGeometry SceneConfig::Geometry() const {
  PrismGeometry g;
  g.L_m = L_m;
  g.h0_m = h0_m;
  g.alpha0_deg = alpha0_deg;
  g.b_m = ChannelWidth_m();
  g.H_m = obstacle_height_m;
  return g;
}

double SceneConfig::MinReachablePorosity() const {
  // Channels wider than 8 D count as 8 D: the formula was checked up to 8 D
  // and a wider channel only lowers the true bound (fewer wall layers).
  const double b_m = std::min(ChannelWidth_m(), 8.0 * D_m);
  return kBulkMinPorosity + kWallLayerCoeff * D_m * (1.0 / h0_m + 1.0 / L_m + 1.0 / b_m);
}

double SceneConfig::ExpectedParticleCount() const {
  const double dmin = MinDiameter_m();
  const double dmax = MaxDiameter_m();
  // E[d^3] for d uniform on [dmin, dmax].
  const double mean_d3 = dmax > dmin ? (std::pow(dmax, 4) - std::pow(dmin, 4)) / (4.0 * (dmax - dmin))
                                     : dmin * dmin * dmin;
  const double mean_volume_m3 = std::numbers::pi / 6.0 * mean_d3;
  return std::round((1.0 - n0) * Geometry().Volume_m3() / mean_volume_m3);
}

Violations SceneConfig::Validate() const {
  Violations v;
  auto add = [&v](const std::string& field, double value, const std::string& rule) {
    v.Add(field + " = " + FormatNumber(value) + "; must be " + rule);
  };
  const bool h_ok = std::isfinite(obstacle_height_m) && obstacle_height_m > 0.0;
  if (!h_ok) add("obstacle_height", obstacle_height_m, "a finite number > 0 (m)");
  const bool h0_ok = std::isfinite(h0_m) && h0_m > 0.0 && (!h_ok || h0_m < obstacle_height_m);
  if (!h0_ok)
    add("h0", h0_m,
        "in (0, H) with H = " + FormatNumber(obstacle_height_m) +
            " m (the obstacle height: the mass must start below the obstacle top)");
  const bool alpha_ok = std::isfinite(alpha0_deg) && alpha0_deg > 0.0 && alpha0_deg <= 90.0;
  if (!alpha_ok) add("alpha0", alpha0_deg, "in (0, 90] (front inclination from the horizontal, deg)");
  const bool L_ok = std::isfinite(L_m) && L_m > 0.0;
  if (!L_ok) add("L", L_m, "> 0 (mass base length, m)");
  if (!(std::isfinite(n0) && n0 > 0.0 && n0 <= kMaxPorosity))
    add("n0", n0, "in (0, " + FormatNumber(kMaxPorosity) + "] (porosity)");
  const bool ratio_ok = std::isfinite(diameter_ratio) && diameter_ratio >= 2.0 && diameter_ratio <= 3.0;
  if (!ratio_ok)
    add("diameter_ratio", diameter_ratio,
        "in [2, 3] (Dmax/Dmin; narrower size ranges jam at a higher porosity than the bound on n0 "
        "assumes)");
  const bool width_ok = std::isfinite(width_factor) && width_factor >= 3.0;
  if (!width_ok) add("width_factor", width_factor, ">= 3 (channel width b in mean diameters)");
  if (!(std::isfinite(rho_s_kg_per_m3) && rho_s_kg_per_m3 > 0.0))
    add("rho_s", rho_s_kg_per_m3, "a finite number > 0 (grain density, kg/m^3)");
  if (!(std::isfinite(D_m) && D_m > 0.0)) {
    add("D", D_m, "a finite number > 0 (mean grain diameter, m)");
    return v;
  }
  if (h0_ok && D_m > h0_m / 3.0)
    add("D", D_m, "<= h0/3 = " + FormatNumber(h0_m / 3.0) + " m (at least three grains over the height)");
  if (confined && alpha_ok && alpha0_deg != 90.0)
    add("alpha0", alpha0_deg, "90 when confined = true (the confined test has a vertical front)");
  if (h0_ok && L_ok && width_ok && std::isfinite(n0) && n0 > 0.0 && n0 <= kMaxPorosity) {
    const double n_min = MinReachablePorosity();
    if (n0 < n_min) {
      char buf[16];
      // Rounded up, so that the printed value itself is accepted.
      std::snprintf(buf, sizeof(buf), "%.3f", std::ceil(n_min * 1000.0 - 1e-9) / 1000.0);
      add("n0", n0,
          std::string(">= ") + buf +
              " here: the lowest porosity a contact-free packing reliably reaches, " +
              FormatNumber(kBulkMinPorosity) + " + " + FormatNumber(kWallLayerCoeff) +
              " D (1/h0 + 1/L + 1/min(b, 8 D)); refine D or raise n0");
    }
  }
  if (h0_ok && alpha_ok && L_ok && ratio_ok) {
    const PrismGeometry g = Geometry();
    // The top face runs from x = -L to the front at z = h0; it must hold a grain.
    const double min_L_m = -g.FrontX_m(h0_m) + MaxDiameter_m();
    if (L_m < min_L_m)
      add("L", L_m,
          ">= h0/tan(alpha0) + Dmax = " + FormatNumber(min_L_m) +
              " m (the prism's top face must be at least one grain long)");
    else if (width_ok && std::isfinite(n0) && n0 > 0.0 && n0 < 1.0) {
      const double n = ExpectedParticleCount();
      if (n > static_cast<double>(kMaxParticles))
        add("D", D_m,
            ">= " + FormatNumber(D_m * std::sqrt(n / static_cast<double>(kMaxParticles))) +
                " m for this prism (the count scales as 1/D^2 with b = width_factor D; it would hold " + FormatNumber(n) + " grains; the cap is " +
                std::to_string(kMaxParticles) + ")");
    }
  }
  return v;
}

}  // namespace impactfit::scene
