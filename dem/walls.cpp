#include "walls.hpp"
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace gransol::dem {

static Vec3 normalize(const Vec3& v) {
  const double n = norm(v);
  if (!(n > 0)) throw std::invalid_argument("wall has zero area or a zero normal");
  return v / n;
}

WallElement make_plane(const Vec3& origin, const Vec3& normal, int material, int group) {
  WallElement w;
  w.origin = origin;
  w.normal = normalize(normal);
  w.infinite = true;
  w.material = material;
  w.group = group;
  return w;
}

WallElement make_polygon(const std::vector<Vec3>& v, int material, int group) {
  if (v.size() < 3) throw std::invalid_argument("wall polygon needs at least 3 vertices");
  WallElement w;
  w.vertices = v;
  Vec3 nsum{0, 0, 0};
  for (size_t i = 0; i < v.size(); ++i) nsum += cross(v[i] - v[0], v[(i + 1) % v.size()] - v[0]);
  if (!(norm(nsum) > 1e-30)) throw std::invalid_argument("wall polygon has zero area");
  w.normal = normalize(nsum);
  w.origin = v[0];
  for (const auto& p : v)
    if (std::fabs(dot(p - v[0], w.normal)) > 1e-9 * (1 + norm(p - v[0])))
      throw std::invalid_argument("wall polygon is not planar");
  w.material = material;
  w.group = group;
  return w;
}

WallElement make_rectangle(const Vec3& c, const Vec3& e1, const Vec3& e2, int material, int group) {
  return make_polygon({c, c + e1, c + e1 + e2, c + e2}, material, group);
}

double element_area(const WallElement& w) {
  if (w.infinite) return INFINITY;
  Vec3 s{0, 0, 0};
  for (size_t i = 1; i + 1 < w.vertices.size(); ++i)
    s += cross(w.vertices[i] - w.vertices[0], w.vertices[i + 1] - w.vertices[0]);
  return 0.5 * norm(s);
}

namespace {
// The closest point of a finite element to p, whose signed height over the element's plane is h
// (either side): the projection when it falls inside the polygon, else the nearest point of its
// edges. Shared by the one-sided test of the contact loop and the two-sided one of insertion.
inline void closest_on_finite(const WallElement& w, const Vec3& p, double h, ClosestPoint& out) {
  const Vec3 q = p - w.normal * h;  // projection onto the plane
  const size_t n = w.vertices.size();
  bool inside = true;
  for (size_t i = 0; i < n; ++i) {
    const Vec3& a = w.vertices[i];
    const Vec3& b = w.vertices[(i + 1) % n];
    if (dot(cross(b - a, q - a), w.normal) < 0) { inside = false; break; }
  }
  if (inside) {
    out.point = q;
    out.dist = std::fabs(h);
    out.feature = Feature::Face;
    return;
  }
  double best = INFINITY;
  for (size_t i = 0; i < n; ++i) {
    const Vec3& a = w.vertices[i];
    const Vec3& b = w.vertices[(i + 1) % n];
    const Vec3 ab = b - a;
    double t = dot(p - a, ab) / norm2(ab);
    Feature f = Feature::Edge;
    if (t <= 0) { t = 0; f = Feature::Vertex; }
    else if (t >= 1) { t = 1; f = Feature::Vertex; }
    const Vec3 c = a + ab * t;
    const double d2 = norm2(p - c);
    if (d2 < best) { best = d2; out.point = c; out.feature = f; }
  }
  out.dist = std::sqrt(best);
}
}  // namespace

void closest_point_at_height(const WallElement& w, const Vec3& p, double h, ClosestPoint& out) {
  if (w.infinite) {
    out.point = p - w.normal * h;
    out.dist = std::fabs(h);
    out.feature = Feature::Face;
  } else {
    closest_on_finite(w, p, h, out);
  }
}

double closest_point_either_side(const WallElement& w, const Vec3& p, ClosestPoint& out) {
  const double h = dot(p - w.origin, w.normal);
  closest_point_at_height(w, p, h, out);
  return h;
}

bool closest_point(const WallElement& w, const Vec3& p, ClosestPoint& out) {
  const double h = dot(p - w.origin, w.normal);
  if (h <= 0 && !w.infinite) return false;  // the back of a one-sided element: no contact
  closest_point_at_height(w, p, h, out);
  return h > 0;
}

std::vector<WallElement> read_stl(const std::string& path, double scale, int material, int group) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open STL file");
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<WallElement> tris;
  auto add = [&](Vec3 a, Vec3 b, Vec3 c, size_t k) {
    try {
      tris.push_back(make_polygon({a * scale, b * scale, c * scale}, material, group));
    } catch (const std::exception&) {
      // Degenerate triangles (zero area) carry no surface; skip them.
      (void)k;
    }
  };
  const bool ascii = content.rfind("solid", 0) == 0 && content.find("facet") != std::string::npos;
  if (ascii) {
    std::istringstream ss(content);
    std::string tok;
    std::vector<Vec3> v;
    size_t k = 0;
    while (ss >> tok) {
      if (tok == "vertex") {
        Vec3 p;
        if (!(ss >> p.x >> p.y >> p.z)) throw std::runtime_error(path + ": malformed vertex in facet " + std::to_string(k));
        v.push_back(p);
      } else if (tok == "endfacet") {
        if (v.size() != 3) throw std::runtime_error(path + ": facet " + std::to_string(k) + " does not have 3 vertices");
        add(v[0], v[1], v[2], k++);
        v.clear();
      }
    }
  } else {
    if (content.size() < 84) throw std::runtime_error(path + ": truncated binary STL");
    uint32_t n;
    std::memcpy(&n, content.data() + 80, 4);
    if (content.size() < 84 + size_t(n) * 50) throw std::runtime_error(path + ": truncated binary STL");
    for (uint32_t k = 0; k < n; ++k) {
      float f[12];
      std::memcpy(f, content.data() + 84 + size_t(k) * 50, 48);
      add({f[3], f[4], f[5]}, {f[6], f[7], f[8]}, {f[9], f[10], f[11]}, k);
    }
  }
  if (tris.empty()) throw std::runtime_error(path + ": STL holds no triangles");
  return tris;
}

}  // namespace gransol::dem
