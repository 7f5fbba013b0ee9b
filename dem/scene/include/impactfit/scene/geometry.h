// Scene geometry of an impact (docs/model.md §2.3, paper Fig. 1) as plain data.
//
// Frame: x along the flow towards the obstacle (the obstacle face is the
// plane x = 0), y across the channel, z up; the base is z = 0.
// The granular mass initially fills the prism
//   P = {-L <= x <= -z / tan(alpha0), 0 <= y <= b, 0 <= z <= h0},
// a trapezoid in the x-z plane extruded over the channel width b = 8 D. Its
// front is the plane through the toe (0, 0, 0) inclined at alpha0 from the
// horizontal: outward normal (sin alpha0, 0, cos alpha0); alpha0 = 90 deg is a
// vertical front x <= 0 (cos is taken as exactly 0 there, not 6e-17).
// Volume (exact): V = b (L h0 - h0^2 / (2 tan alpha0)).
//
// Two kinds of plane appear:
// - the six boundary planes of P (back x = -L, front, base, top, two sides):
//   constraints of the packing only (no grain may cross any of them);
// - the walls of the scene, which the DEM engine turns into rigid walls:
//   base (friction mu_b), obstacle (mu_w, finite: 0 <= z <= H, 0 <= y <= b),
//   two smooth lateral walls and, for the confined test only, a smooth lid at
//   z = h0. The back and the inclined front are free surfaces, not walls.
// Every plane stores a point on it and the unit normal pointing INTO the
// region where grains live, so the signed distance (p - point) . normal is
// >= radius for a grain that does not touch it.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace impactfit::scene {

struct Vec3 {
  double x = 0;
  double y = 0;
  double z = 0;
};

inline double Dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// An infinite plane: the points p with (p - point) . normal = 0.
struct Plane {
  Vec3 point;
  Vec3 normal;  // unit, pointing into the grains' side
  // Signed distance of p from the plane, positive on the grains' side [m].
  double SignedDistance_m(const Vec3& p) const {
    return (p.x - point.x) * normal.x + (p.y - point.y) * normal.y + (p.z - point.z) * normal.z;
  }
};

// Axis-aligned bounds of a finite wall (the wall is the part of its plane
// inside the box; the box is degenerate along the normal).
struct Extent {
  Vec3 lo;
  Vec3 hi;
};

// Which friction coefficient a wall takes (docs/model.md §2.1, Table 1).
enum class WallFriction {
  kBase,      // mu_b (0.3 in the paper)
  kObstacle,  // mu_w (0.6 in the paper)
  kSmooth,    // mu = 0 (lateral walls, the confined test's lid)
};

const char* WallFrictionName(WallFriction f);

struct WallPlane {
  std::string name;  // "base", "obstacle", "side_y0", "side_yb", "lid"
  Plane plane;
  std::optional<Extent> extent;  // absent: the wall is the whole plane
  WallFriction friction = WallFriction::kSmooth;
};

// The prism P and the obstacle (all lengths in metres).
struct PrismGeometry {
  double L_m = 0;           // base length
  double h0_m = 0;          // height
  double alpha0_deg = 90;   // front inclination from the horizontal, (0, 90]
  double b_m = 0;           // channel width
  double H_m = 9;           // obstacle height

  // Exact volume b (L h0 - h0^2/(2 tan alpha0)) [m^3].
  double Volume_m3() const;
  // Front-plane direction: sin and cos of alpha0, cos exactly 0 at 90 deg.
  double SinAlpha() const;
  double CosAlpha() const;
  // x of the front at height z: -z / tan(alpha0) [m].
  double FrontX_m(double z_m) const;
  // The six boundary planes of P (inward normals) in the order
  // back, front, base, top, side y = 0, side y = b.
  std::vector<Plane> BoundaryPlanes() const;
  // Walls of the scene; confined adds the smooth lid at z = h0.
  std::vector<WallPlane> Walls(bool confined) const;
};

}  // namespace impactfit::scene
