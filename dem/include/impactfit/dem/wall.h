// Rigid, fixed walls: planes, optionally bounded to a rectangle.
//
// An unbounded wall is a half space: the grains live on the side its normal
// points to, and a grain at signed distance d < r from the plane overlaps it
// by r - d. A bounded wall is a thin rectangular plate, two-sided, spanned
// from `point_m` by u in [u_min, u_max] along `u_axis` and v in [v_min, v_max]
// along v_axis = normal × u_axis. A grain whose centre projects inside the
// rectangle touches its face; otherwise the nearest point of the rectangle's
// edge is the contact point. The obstacle of docs/model.md §2.3 is the plate
// x = 0, 0 <= z <= H, 0 <= y <= b: point (0,0,0), normal (-1,0,0),
// u_axis (0,0,1) with u in [0, H], v_axis = (0,1,0) with v in [0, b].
#pragma once

#include <string>
#include <utility>

#include "impactfit/dem/vec3.h"

namespace impactfit::dem {

struct Wall {
  std::string name;
  Vec3 point_m;
  Vec3 normal;         // normalised by the engine; must be non-zero
  double friction = 0.0;  // mu of grain-wall contacts (0: smooth)
  bool bounded = false;
  Vec3 u_axis;         // in the plane; normalised by the engine
  double u_min_m = 0.0;
  double u_max_m = 0.0;
  double v_min_m = 0.0;
  double v_max_m = 0.0;
};

inline Wall PlaneWall(std::string name, Vec3 point_m, Vec3 normal, double friction) {
  Wall w;
  w.name = std::move(name);
  w.point_m = point_m;
  w.normal = normal;
  w.friction = friction;
  return w;
}

inline Wall RectangleWall(std::string name, Vec3 point_m, Vec3 normal, Vec3 u_axis,
                          double u_min_m, double u_max_m, double v_min_m, double v_max_m,
                          double friction) {
  Wall w = PlaneWall(std::move(name), point_m, normal, friction);
  w.bounded = true;
  w.u_axis = u_axis;
  w.u_min_m = u_min_m;
  w.u_max_m = u_max_m;
  w.v_min_m = v_min_m;
  w.v_max_m = v_max_m;
  return w;
}

}  // namespace impactfit::dem
