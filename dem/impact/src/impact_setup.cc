#include "impactfit/impact/impact_setup.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "impactfit/core/error.h"

namespace impactfit::impact {
namespace {

dem::Vec3 ToDem(const scene::Vec3& v) { return {v.x, v.y, v.z}; }


double FrictionOf(scene::WallFriction f, const FrictionConfig& c) {
  switch (f) {
    case scene::WallFriction::kBase:
      return c.base;
    case scene::WallFriction::kObstacle:
      return c.obstacle;
    case scene::WallFriction::kSmooth:
      return 0.0;
  }
  return 0.0;
}

// A scene wall (plane + optional axis-aligned extent) as an engine wall: a
// half space, or a bounded two-sided plate spanned by u (vertical when the
// plane is not horizontal) and v = normal x u over the extent's box.
dem::Wall ToEngineWall(const scene::WallPlane& w, const FrictionConfig& friction) {
  const dem::Vec3 point = ToDem(w.plane.point), normal = ToDem(w.plane.normal);
  const double mu = FrictionOf(w.friction, friction);
  if (!w.extent) return dem::PlaneWall(w.name, point, normal, mu);
  const dem::Vec3 u = std::abs(normal.z) < 0.9 ? dem::Vec3{0, 0, 1} : dem::Vec3{1, 0, 0};
  // Make u exactly orthogonal to the normal (Gram-Schmidt), then v = n x u.
  const double nn = dem::Dot(normal, normal);
  const double un = dem::Dot(u, normal) / nn;
  dem::Vec3 uo{u.x - un * normal.x, u.y - un * normal.y, u.z - un * normal.z};
  const double ul = std::sqrt(dem::Dot(uo, uo));
  uo = {uo.x / ul, uo.y / ul, uo.z / ul};
  const double nl = std::sqrt(nn);
  const dem::Vec3 nu{normal.x / nl, normal.y / nl, normal.z / nl};
  const dem::Vec3 v = dem::Cross(nu, uo);
  double u_min = std::numeric_limits<double>::infinity(), u_max = -u_min;
  double v_min = u_min, v_max = -u_min;
  const scene::Extent& e = *w.extent;
  for (int corner = 0; corner < 8; ++corner) {
    const dem::Vec3 c{(corner & 1) ? e.hi.x : e.lo.x, (corner & 2) ? e.hi.y : e.lo.y,
                      (corner & 4) ? e.hi.z : e.lo.z};
    const dem::Vec3 d{c.x - point.x, c.y - point.y, c.z - point.z};
    u_min = std::min(u_min, dem::Dot(d, uo));
    u_max = std::max(u_max, dem::Dot(d, uo));
    v_min = std::min(v_min, dem::Dot(d, v));
    v_max = std::max(v_max, dem::Dot(d, v));
  }
  return dem::RectangleWall(w.name, point, nu, uo, u_min, u_max, v_min, v_max, mu);
}

}  // namespace

Violations ImpactSettings::Validate() const {
  Violations v;
  if (!std::isfinite(u0_m_per_s) || !(u0_m_per_s > 0))
    v.Add("u0 = " + std::to_string(u0_m_per_s) + "; must be a finite number > 0 (m/s)");
  for (auto [name, mu] : {std::pair{"friction.grain", friction.grain},
                          std::pair{"friction.base", friction.base},
                          std::pair{"friction.obstacle", friction.obstacle}})
    if (!std::isfinite(mu) || mu < 0) v.Add(std::string(name) + " = " + std::to_string(mu) +
                                                  "; must be a finite number >= 0");
  if (!(coordination_radius_m > 0))
    v.Add("coordination_radius = " + std::to_string(coordination_radius_m) + "; must be > 0");
  return v;
}

ImpactSetup MakeImpactSetup(const scene::Scene& scene, const ImpactSettings& settings) {
  Violations violations;
  violations.Append(settings.Validate());
  violations.ThrowIfAny();
  ImpactSetup s;
  s.config = settings.engine;
  s.config.material.grain_friction = settings.friction.grain;
  s.config.material.density_kg_per_m3 = scene.config.rho_s_kg_per_m3;
  s.channel_width_m = scene.config.ChannelWidth_m();
  for (const auto& w : scene.walls) s.walls.push_back(ToEngineWall(w, settings.friction));
  s.config.probes.contact_heights = {{kContactHeightProbe, kObstacleWall}};
  s.config.probes.coordination = {
      {kCoordinationProbe,
       dem::Vec3{-settings.coordination_upstream_m, 0.5 * s.channel_width_m,
                 0.5 * scene.config.h0_m},
       settings.coordination_radius_m}};
  const auto& p = scene.packing;
  s.particles.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    s.particles[i].position_m = {p.x_m[i], p.y_m[i], p.z_m[i]};
    s.particles[i].velocity_m_per_s = {settings.u0_m_per_s, 0.0, 0.0};
    s.particles[i].radius_m = p.radius_m[i];
  }
  return s;
}

}  // namespace impactfit::impact
