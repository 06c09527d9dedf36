#pragma once
// Walls: planar convex polygons (rectangles, triangles of an STL mesh) and infinite planes.
// Each wall element has a material (index into the run's material set) and a group: elements of
// one group (one STL mesh, one tessellated surface) share edges, and a particle touching a shared
// edge or vertex gets one contact from the group, not one per element (see dedup in system.cpp).
#include "vec3.hpp"
#include <string>
#include <vector>

namespace gransol::dem {

struct WallElement {
  std::vector<Vec3> vertices;  // convex, planar, counter-clockwise seen from the normal side (m)
  Vec3 normal;                 // unit normal; particles live on the +normal side
  Vec3 origin;                 // a point on the plane (m)
  bool infinite = false;       // an infinite plane (vertices empty)
  int material = 0;            // index into the run's material set
  int group = 0;               // dedup group
  double temperature_K = 296.15;  // wall temperature used for contact-property lookup (K)
};

// Where the closest point of an element to a sphere centre lies.
enum class Feature { Face, Edge, Vertex };

struct ClosestPoint {
  Vec3 point;
  double dist;  // distance from the centre to the point (m), >= 0
  Feature feature;
};

// Closest point of a planar convex polygon (or infinite plane) to point p. Particles on the back
// side of a finite element see no contact (one-sided walls), which keeps thin walls from trapping.
bool closest_point(const WallElement& w, const Vec3& p, ClosestPoint& out);

// The same point for a centre on either side of the element, the back side included; returns the
// centre's signed height over the element's plane (m, > 0 in front). Insertion uses it: a sphere
// whose centre lies on or behind a one-sided element, within R of it, sees no contact, and meets an
// overlap near R the moment it is pushed to the front (dem/insertion.cpp, session 25).
double closest_point_either_side(const WallElement& w, const Vec3& p, ClosestPoint& out);

// Both of the above once the centre's signed height h over the element's plane (m) is known: the
// closest point on either side, so a caller that has h computes it once.
void closest_point_at_height(const WallElement& w, const Vec3& p, double h, ClosestPoint& out);

// The contact test's form (DemSystem::compute_forces): true when p's distance to the element is
// below R and above 0, with the closest point in `out`. A centre at R (m) or more from the
// element's plane is at R or more from the element, so most of a step's wall candidates (within
// the skin, not touching) are rejected here, inline, without the projection and edge tests of
// closest_point (10.5% of a check_spread run's samples before, perf, session 24).
inline bool touches_within(const WallElement& w, const Vec3& p, double R, ClosestPoint& out) {
  // In front (one-sided elements; an infinite plane's back is out too) and within R of the plane.
  // Then the distance to the element is >= h > 0, so only its bound by R is left to test.
  const double h = dot(p - w.origin, w.normal);
  if (!(h > 0 && h < R)) return false;
  closest_point_at_height(w, p, h, out);
  return out.dist < R;
}

WallElement make_plane(const Vec3& origin, const Vec3& normal, int material, int group);
// A rectangle from its corner and two edge vectors; normal = normalize(e1 x e2).
WallElement make_rectangle(const Vec3& corner, const Vec3& e1, const Vec3& e2, int material, int group);
WallElement make_polygon(const std::vector<Vec3>& vertices, int material, int group);
double element_area(const WallElement& w);

// Reads an ASCII or binary STL file into triangles (scaled by `scale`, e.g. 1e-3 for mm files).
std::vector<WallElement> read_stl(const std::string& path, double scale, int material, int group);

}  // namespace gransol::dem
