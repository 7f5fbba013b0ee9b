// A wall as the inner loops see it (private to dem/): the unit normal and
// in-plane axes, and the distance from a grain centre to it.
#pragma once

#include <algorithm>
#include <cmath>

#include "impactfit/dem/vec3.h"

namespace impactfit::dem {

// A wall prepared for the inner loops (unit normal, in-plane axes).
struct WallGeometry {
  Vec3 point, normal, u, v;
  double u_min, u_max, v_min, v_max;
  bool bounded;
  double friction;
};

// Distance from a grain centre to a wall and the unit normal from the wall to
// the centre; false when undefined (a centre exactly on a plate's edge).
[[gnu::always_inline]] inline bool WallContact(const WallGeometry& w, const Vec3& x, Vec3* normal,
                                               double* dist) {
  const Vec3 local = x - w.point;
  const double dn = Dot(local, w.normal);
  if (!w.bounded) {
    *normal = w.normal;
    *dist = dn;
    return true;
  }
  const double du = Dot(local, w.u);
  const double dv = Dot(local, w.v);
  const double cu = std::clamp(du, w.u_min, w.u_max);
  const double cv = std::clamp(dv, w.v_min, w.v_max);
  if (cu == du && cv == dv) {
    *normal = dn >= 0.0 ? w.normal : -w.normal;
    *dist = std::abs(dn);
    return true;
  }
  const Vec3 diff = local - (cu * w.u + cv * w.v);
  const double d = Norm(diff);
  if (d <= 0.0) return false;
  *normal = (1.0 / d) * diff;
  *dist = d;
  return true;
}

}  // namespace impactfit::dem
