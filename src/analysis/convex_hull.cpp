// analysis: the convex hull by CGAL::convex_hull_3 into a Surface_mesh; the Steiner terms are
// summed here over its triangles and their edges. CGAL stays in this file.
#include "gravel/analysis/convex_hull.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>
#include <utility>

#include "gravel/core/constants.hpp"

namespace gravel::analysis {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;

Vec3 vec(const Point& p) {
  return Vec3(p.x(), p.y(), p.z());
}

/// Three input points that are not collinear, if any (exact predicates).
std::optional<std::array<std::size_t, 3>> triangle_of(const std::vector<Point>& points) {
  std::size_t b = 1;
  while (b < points.size() && points[b] == points[0]) ++b;
  for (std::size_t c = b + 1; c < points.size(); ++c)
    if (!CGAL::collinear(points[0], points[b], points[c])) return std::array{std::size_t{0}, b, c};
  return std::nullopt;
}

/// The hull of coplanar points (CGAL 5.5's convex_hull_3 into an indexed triangle set numbers a flat
/// hull's faces wrongly): their 2D hull in the plane (Andrew's monotone chain), a flat polygon.
ConvexHull flat_hull(std::span<const Vec3> points, const std::array<std::size_t, 3>& t) {
  const Vec3 o = points[t[0]];
  const Vec3 u = (points[t[1]] - o).normalized();
  const Vec3 n = u.cross(points[t[2]] - o).normalized();
  const Vec3 w = n.cross(u);
  std::vector<std::size_t> order(points.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::vector<std::array<double, 2>> q(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) q[i] = {(points[i] - o).dot(u), (points[i] - o).dot(w)};
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return q[a] < q[b]; });
  const auto turn = [&](std::size_t a, std::size_t b, std::size_t c) {
    return (q[b][0] - q[a][0]) * (q[c][1] - q[a][1]) - (q[b][1] - q[a][1]) * (q[c][0] - q[a][0]);
  };
  std::vector<std::size_t> chain;  // lower hull, then upper, counterclockwise
  for (int pass = 0; pass < 2; ++pass) {
    const std::size_t start = chain.size();
    for (const std::size_t i : order) {
      while (chain.size() >= start + 2 && turn(chain[chain.size() - 2], chain.back(), i) <= 0.0)
        chain.pop_back();
      chain.push_back(i);
    }
    chain.pop_back();  // the last point starts the other half
    std::reverse(order.begin(), order.end());
  }
  ConvexHull hull;
  double area = 0.0, perimeter = 0.0;
  for (std::size_t k = 0; k < chain.size(); ++k) {
    const std::size_t a = chain[k], b = chain[(k + 1) % chain.size()];
    area += 0.5 * (q[a][0] * q[b][1] - q[b][0] * q[a][1]);
    perimeter += (points[a] - points[b]).norm();
    hull.vertices.push_back(a);
  }
  hull.area = 2.0 * std::abs(area);  // both sides
  hull.edge_term = 0.5 * constants::pi * perimeter;
  std::sort(hull.vertices.begin(), hull.vertices.end());
  hull.vertices.erase(std::unique(hull.vertices.begin(), hull.vertices.end()), hull.vertices.end());
  return hull;
}

}  // namespace

double ConvexHull::inflated_volume(double r) const {
  return volume + area * r + edge_term * r * r + 4.0 / 3.0 * constants::pi * r * r * r;
}

ConvexHull convex_hull(std::span<const Vec3> points) {
  ConvexHull hull;
  if (points.empty()) return hull;
  std::vector<Point> input;
  input.reserve(points.size());
  std::map<std::array<double, 3>, std::size_t> index;  // the hull's vertices are copies of input points
  for (std::size_t i = 0; i < points.size(); ++i) {
    input.emplace_back(points[i].x(), points[i].y(), points[i].z());
    index.emplace(std::array{points[i].x(), points[i].y(), points[i].z()}, i);
  }
  if (const auto t = triangle_of(input)) {
    bool flat = true;
    for (std::size_t i = 0; i < input.size() && flat; ++i)
      flat = CGAL::coplanar(input[(*t)[0]], input[(*t)[1]], input[(*t)[2]], input[i]);
    if (flat) return flat_hull(points, *t);
  }
  // Into a Surface_mesh: CGAL 5.5's output into an indexed triangle set (vertices, faces) has faces that
  // overlap when points lie on the hull's faces (a lattice), its area 1 % and edge sum 20 % off.
  CGAL::Surface_mesh<Point> mesh;
  CGAL::convex_hull_3(input.begin(), input.end(), mesh);
  std::vector<Point> vertices;
  std::vector<std::size_t> number(mesh.number_of_vertices() + mesh.number_of_removed_vertices());
  for (const auto v : mesh.vertices()) {
    number[static_cast<std::size_t>(v.idx())] = vertices.size();
    vertices.push_back(mesh.point(v));
  }
  std::vector<std::array<std::size_t, 3>> faces;
  for (const auto f : mesh.faces()) {
    std::vector<std::size_t> corners;
    for (const auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
      corners.push_back(number[static_cast<std::size_t>(v.idx())]);
    for (std::size_t k = 1; k + 1 < corners.size(); ++k)
      faces.push_back({corners[0], corners[k], corners[k + 1]});
  }
  for (const Point& v : vertices) hull.vertices.push_back(index.at({v.x(), v.y(), v.z()}));
  std::sort(hull.vertices.begin(), hull.vertices.end());
  if (faces.empty()) {  // a point, or a segment between the two vertices
    if (vertices.size() == 2) hull.edge_term = constants::pi * (vec(vertices[0]) - vec(vertices[1])).norm();
    return hull;
  }
  // Each edge (lower vertex index first) with the outward unit normals of the faces that have it.
  std::map<std::pair<std::size_t, std::size_t>, std::vector<Vec3>> edges;
  const Vec3 o = vec(vertices[0]);  // the tetrahedra's apex: a vertex, for less cancellation than the origin
  for (const auto& f : faces) {
    const Vec3 a = vec(vertices[f[0]]) - o, b = vec(vertices[f[1]]) - o, c = vec(vertices[f[2]]) - o;
    const Vec3 n = (b - a).cross(c - a);
    hull.volume += a.dot(b.cross(c)) / 6.0;
    hull.area += 0.5 * n.norm();
    for (int k = 0; k < 3; ++k) {
      const std::size_t u = f[k], w = f[(k + 1) % 3];
      edges[{std::min(u, w), std::max(u, w)}].push_back(n.normalized());
    }
  }
  bool flat = false;  // a polygon given one-sided: its rim's edges have one face
  for (const auto& [edge, normals] : edges) {
    const double length = (vec(vertices[edge.first]) - vec(vertices[edge.second])).norm();
    if (normals.size() == 1) {
      flat = true;
      hull.edge_term += 0.5 * length * constants::pi;
    } else {
      const Vec3& n1 = normals[0];
      const Vec3& n2 = normals[1];
      hull.edge_term += 0.5 * length * std::atan2(n1.cross(n2).norm(), n1.dot(n2));
    }
  }
  if (flat) hull.area *= 2.0, hull.volume = 0.0;
  hull.volume = std::abs(hull.volume);
  return hull;
}

}  // namespace gravel::analysis
