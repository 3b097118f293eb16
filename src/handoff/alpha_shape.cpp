// handoff: the alpha shape / alpha wrap of the SPH core (PHYSICS.md §6). The only CGAL translation unit of
// the shape; everything CGAL stays in this file behind Shape::Impl.
//
// Choice of surface (measured with tests/unit/handoff/alpha_shape_test.cpp, Debian 12, CGAL 5.5.1, 1 thread;
// points = a cubic lattice of spacing d jittered by +-0.15 d, filling the solid; alpha radius 2 d):
//  * The regularized alpha shape passes through the outermost particles, which sit inside the body's real
//    surface (each SPH particle stands for a cell of volume ~d^3 around it). Its volume is short by about
//    the area times the depth of that layer: -11.3 % for a 25-d cube (it is the (L - d)^3 hull to +0.2 %),
//    -5.2 % for an 18-d sphere with a 9-d bite (2.3e4 points), -1.9 % for a 47-d one (4.1e5 points). On these
//    lattice-like inputs its boundary happened to be a closed 2-manifold, but nothing guarantees that for
//    noisy SPH data (two parts touching along an edge give an edge of four REGULAR facets), so its inside
//    test is point location in the alpha complex (exact), not Side_of_triangle_mesh.
//  * CGAL::alpha_wrap_3 of the points with the same alpha is watertight, 2-manifold and self-intersection
//    free by construction, and its offset puts the surface back where the body's is: offset d/2 gives
//    -1.5 % (cube) and +3.1 % (bitten sphere: on a curved surface the outermost particles lie nearer the
//    surface); the offset fitted to the known SPH volume (sum m / rho) gives -0.9 %, +0.1 % and, at 4.1e5
//    points, +0.2 %. Cost at 4.1e5 points: alpha shape ~12 s CPU (Delaunay ~5 s of it), wrap 3.5 s (two
//    wraps), 2e5 point-in-mesh tests (AABB tree) 0.1 s; ~0.9 GB peak. So alpha_wrap is the default surface;
//    the alpha shape is still built, for the optimal alpha, the number of solid components, and the first
//    guess of the offset (then freed before the wrap).
// Reproducibility: the result is a function of the point set (same bits for the same points in any order,
// in any process; tests/unit/handoff/alpha_shape_test.cpp). Nothing here is random (CGAL's
// get_default_random(), seeded from the clock, is not reached: spatial_sort and the triangulation's walk use
// fixed-seed generators, Side_of_triangle_mesh a fixed seed), no TBB / Parallel_tag, and the one hash map
// keyed on a handle here is only looked up. What can vary is ORDER by address: CGAL's
// Finite_facets_iterator reports a facet from whichever of its cells lies lower in memory, and
// alpha_wrap_3 extracts its mesh with it; so sums over facets (the alpha shape's area, hence the first
// offset; the wrap's volume and area, hence the secant step) change in the last bits with the heap layout,
// and the wrap, very sensitive to the offset, turns that into volumes ~0.2 % apart. Hence regular_facets,
// canonicalize, and the sorted input.
#include <CGAL/Alpha_shape_3.h>
#include <CGAL/Alpha_shape_cell_base_3.h>
#include <CGAL/Alpha_shape_vertex_base_3.h>
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/alpha_wrap_3.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numeric>
#include <string>
#include <unordered_map>

#include "gravel/core/error.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/handoff/shape.hpp"
#include "gravel/io/atomic_file.hpp"

namespace gravel::handoff {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Vb = CGAL::Alpha_shape_vertex_base_3<K>;
// Cells carry an index (for the union-find of one_component_alpha below).
using Cb = CGAL::Alpha_shape_cell_base_3<
    K,
    CGAL::Triangulation_cell_base_with_info_3<std::uint32_t, K, CGAL::Delaunay_triangulation_cell_base_3<K>>>;
using Tds = CGAL::Triangulation_data_structure_3<Vb, Cb>;
using Delaunay = CGAL::Delaunay_triangulation_3<K, Tds>;
using AlphaShape = CGAL::Alpha_shape_3<Delaunay>;
using Mesh = CGAL::Surface_mesh<Point>;
using SideOfMesh = CGAL::Side_of_triangle_mesh<Mesh, K>;
namespace PMP = CGAL::Polygon_mesh_processing;

[[nodiscard]] Point to_point(const Vec3& v) {
  return Point(v.x(), v.y(), v.z());
}

[[nodiscard]] double tetra_volume(const Point& a, const Point& b, const Point& c, const Point& d) {
  const double ax = b.x() - a.x(), ay = b.y() - a.y(), az = b.z() - a.z();
  const double bx = c.x() - a.x(), by = c.y() - a.y(), bz = c.z() - a.z();
  const double cx = d.x() - a.x(), cy = d.y() - a.y(), cz = d.z() - a.z();
  return (ax * (by * cz - bz * cy) - ay * (bx * cz - bz * cx) + az * (bx * cy - by * cx)) / 6.0;
}

/// Spreads the low 21 bits of x to every third bit (for a Morton key).
[[nodiscard]] std::uint64_t spread_bits(std::uint64_t x) {
  x &= 0x1fffffULL;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

/// Query order along a Morton curve, so consecutive point locations start next to each other.
[[nodiscard]] std::vector<std::size_t> morton_order(std::span<const Vec3> q) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (const Vec3& p : q) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = std::max((hi - lo).maxCoeff(), std::numeric_limits<double>::min());
  const double scale = 2097151.0 / extent;
  std::vector<std::uint64_t> key(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    const Vec3 s = ((q[i] - lo) * scale).cwiseMax(0.0).cwiseMin(2097151.0);
    key[i] = spread_bits(static_cast<std::uint64_t>(s.x())) |
             spread_bits(static_cast<std::uint64_t>(s.y())) << 1 |
             spread_bits(static_cast<std::uint64_t>(s.z())) << 2;
  }
  std::vector<std::size_t> order(q.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
  return order;
}

}  // namespace

struct Shape::Impl {
  ShapeSurface surface = ShapeSurface::alpha_wrap;
  std::unique_ptr<AlphaShape> alpha_shape;  // kept only when it answers the inside test
  Mesh mesh;
  std::unique_ptr<SideOfMesh> side;  // point-in-mesh (AABB tree), for the alpha wrap
  double volume = 0.0;
  double alpha_shape_volume = 0.0;
  int n_components = 0;
  double alpha_radius = 0.0;
  double offset = 0.0;  // of the wrap [m]
  double optimal_alpha_radius = 0.0;
  bool closed_manifold = false;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  double alpha_seconds = 0.0;
  double surface_seconds = 0.0;
  mutable AlphaShape::Cell_handle hint;  // last located cell: the next query usually lies next to it

  [[nodiscard]] bool inside_alpha(const Point& q) const {
    hint = alpha_shape->locate(q, hint);
    return !alpha_shape->is_infinite(hint) && alpha_shape->classify(hint) == AlphaShape::INTERIOR;
  }
  [[nodiscard]] bool inside(const Vec3& q) const {
    const Point p = to_point(q);
    if (surface == ShapeSurface::alpha_shape) return inside_alpha(p);
    return (*side)(p) != CGAL::ON_UNBOUNDED_SIDE;
  }
};

namespace {

/// The REGULAR facets of the alpha shape, each given from its EXTERIOR side (so vertex_triple_index(i, k),
/// which lists facet i with its normal pointing into cell f.first (PHYSICS.md §6.2), lists it outward from
/// the solid), in an order that depends only on the triangulation's cell container. Not
/// get_alpha_shape_facets: its Finite_facets_iterator reports a facet from whichever of its two cells has
/// the LOWER ADDRESS, so the order of the facets (and the sums over them) changed from build to build with
/// the heap layout. In REGULARIZED mode a facet is REGULAR iff exactly one of its cells is INTERIOR
/// (infinite cells are EXTERIOR), so the INTERIOR cells, in container order, list each exactly once.
std::vector<AlphaShape::Facet> regular_facets(const AlphaShape& as) {
  std::vector<AlphaShape::Facet> facets;
  for (auto c = as.finite_cells_begin(); c != as.finite_cells_end(); ++c) {
    if (as.classify(c) != AlphaShape::INTERIOR) continue;
    for (int i = 0; i < 4; ++i) {
      const AlphaShape::Cell_handle n = c->neighbor(i);
      if (as.is_infinite(n) || as.classify(n) != AlphaShape::INTERIOR) facets.emplace_back(n, n->index(c));
    }
  }
  return facets;
}

/// The REGULAR facets of the alpha shape, oriented outwards, as a polygon soup turned into a mesh.
/// Returns whether the soup could be oriented as a 2-manifold (PMP::orient_polygon_soup).
bool boundary_mesh(const AlphaShape& as, Mesh& mesh) {
  const std::vector<AlphaShape::Facet> facets = regular_facets(as);
  std::unordered_map<AlphaShape::Vertex_handle, std::size_t> index;  // lookups only, never iterated
  std::vector<Point> points;
  std::vector<std::array<std::size_t, 3>> triangles;
  triangles.reserve(facets.size());
  for (const AlphaShape::Facet& f : facets) {
    std::array<std::size_t, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      const auto v = f.first->vertex(Delaunay::vertex_triple_index(f.second, k));
      const auto [it, added] = index.try_emplace(v, points.size());
      if (added) points.push_back(v->point());
      tri[static_cast<std::size_t>(k)] = it->second;
    }
    triangles.push_back(tri);
  }
  const bool manifold = PMP::orient_polygon_soup(points, triangles);
  PMP::polygon_soup_to_polygon_mesh(points, triangles, mesh);
  // orient_polygon_soup may flip components to make them consistent; outward is what volume() expects.
  if (CGAL::is_closed(mesh) && PMP::volume(mesh) < 0.0) PMP::reverse_face_orientations(mesh);
  return manifold;
}

/// CGAL's find_optimal_alpha(1), same answer, ~20x faster: CGAL binary-searches the alpha spectrum for
/// the smallest alpha >= find_alpha_solid() (every point on the shape) with at most one solid component,
/// and each probe counts the components by a full traversal of the cells through a hash set (56 of the
/// 80 s of a 4e5-point alpha shape, measured). Here one union-find pass over the cells sorted by alpha
/// gives the number of components after every prefix, and the same binary search (the same probes, in
/// the same order: the count is not monotone in alpha for ragged point sets, so only the same search gives
/// the same answer) looks the counts up. REGULARIZED mode: the spectrum is the cells' alphas, and a finite
/// cell is INTERIOR iff its alpha <= alpha. Returns +infinity if no alpha gives one component.
double one_component_alpha(AlphaShape& as) {
  std::vector<AlphaShape::Cell_handle> cells;
  cells.reserve(as.number_of_finite_cells());
  for (auto c = as.finite_cells_begin(); c != as.finite_cells_end(); ++c) {
    c->info() = static_cast<std::uint32_t>(cells.size());
    cells.push_back(c);
  }
  std::vector<std::uint32_t> order(cells.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return cells[a]->get_alpha() < cells[b]->get_alpha(); });
  std::vector<std::uint32_t> parent(cells.size());
  std::iota(parent.begin(), parent.end(), 0u);
  const auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<std::uint8_t> added(cells.size(), 0);
  std::vector<double> sorted_alpha(cells.size());
  std::vector<std::uint32_t> components_after(cells.size());  // after adding order[0..k]
  std::uint32_t components = 0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const std::uint32_t c = order[k];
    added[c] = 1;
    ++components;
    for (int i = 0; i < 4; ++i) {
      const auto neighbour = cells[c]->neighbor(i);
      if (as.is_infinite(neighbour)) continue;
      const std::uint32_t n = neighbour->info();
      if (!added[n]) continue;
      const std::uint32_t a = find(c), b = find(n);
      if (a != b) {
        parent[a] = b;
        --components;
      }
    }
    sorted_alpha[k] = cells[c]->get_alpha();
    components_after[k] = components;
  }
  const auto n_components = [&](double alpha) -> std::uint32_t {  // = as.number_of_solid_components(alpha)
    const auto k = std::upper_bound(sorted_alpha.begin(), sorted_alpha.end(), alpha) - sorted_alpha.begin();
    return k == 0 ? 0u : components_after[static_cast<std::size_t>(k - 1)];
  };
  // The search of CGAL 5.5.1's Alpha_shape_3::find_optimal_alpha, with n_components for the probes.
  const double alpha_solid = as.find_alpha_solid();
  auto first = as.alpha_lower_bound(alpha_solid);
  const auto last = as.alpha_end();
  if (first == last) return std::numeric_limits<double>::infinity();
  if (n_components(alpha_solid) == 1) return *first;
  std::ptrdiff_t len = last - first - 1;
  while (len > 0) {
    const std::ptrdiff_t half = len / 2;
    const auto middle = first + half;
    if (n_components(*middle) > 1) {
      first = middle + 1;
      len = len - half - 1;
    } else {
      len = half;
    }
  }
  if (n_components(*first) <= 1) return *first;
  return first + 1 == last ? std::numeric_limits<double>::infinity() : *(first + 1);
}

/// Total area of the REGULAR facets (the alpha shape's boundary).
double boundary_area(const AlphaShape& as) {
  double area = 0.0;
  for (const AlphaShape::Facet& f : regular_facets(as)) {
    const Point& a = f.first->vertex((f.second + 1) % 4)->point();
    const Point& b = f.first->vertex((f.second + 2) % 4)->point();
    const Point& c = f.first->vertex((f.second + 3) % 4)->point();
    area += std::sqrt(CGAL::squared_area(a, b, c));
  }
  return area;
}

/// Rebuilds `mesh` with its vertices in lexicographic (x, y, z) order and its triangles, each started at
/// its smallest vertex (orientation kept), in lexicographic order: a function of the surface alone. CGAL's
/// alpha_wrap_3 extracts its mesh through a Finite_facets_iterator, whose order follows the addresses of
/// the triangulation's cells, so the same wrap comes out in a different vertex and face order from run to
/// run, and its volume and area (sums over the faces) differ in the last bits; the offset secant step
/// would amplify that into a different second wrap (volumes ~0.2 % apart).
void canonicalize(Mesh& mesh) {
  std::vector<Point> points;
  std::vector<std::size_t> old_index(mesh.num_vertices(), 0);  // Surface_mesh index -> points
  points.reserve(mesh.number_of_vertices());
  for (const auto v : mesh.vertices()) {
    old_index[static_cast<std::size_t>(static_cast<std::uint32_t>(v))] = points.size();
    points.push_back(mesh.point(v));
  }
  std::vector<std::size_t> order(points.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  // Equal coordinates (not expected in a wrap) fall back to the old order; stable_sort keeps it reproducible.
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return CGAL::compare_xyz(points[a], points[b]) == CGAL::SMALLER;
  });
  std::vector<std::size_t> rank(points.size());
  std::vector<Point> sorted(points.size());
  for (std::size_t r = 0; r < order.size(); ++r) {
    rank[order[r]] = r;
    sorted[r] = points[order[r]];
  }
  std::vector<std::array<std::size_t, 3>> triangles;
  triangles.reserve(mesh.number_of_faces());
  for (const auto f : mesh.faces()) {
    std::array<std::size_t, 3> tri{};
    std::size_t k = 0;
    for (const auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      if (k == 3) throw PhysicsError("CGAL::alpha_wrap_3 returned a face with more than 3 vertices");
      tri[k++] = rank[old_index[static_cast<std::size_t>(static_cast<std::uint32_t>(v))]];
    }
    if (k != 3) throw PhysicsError("CGAL::alpha_wrap_3 returned a face with fewer than 3 vertices");
    std::rotate(tri.begin(), std::min_element(tri.begin(), tri.end()), tri.end());  // a cyclic shift
    triangles.push_back(tri);
  }
  std::sort(triangles.begin(), triangles.end());
  mesh.clear();
  PMP::polygon_soup_to_polygon_mesh(sorted, triangles, mesh);
}

/// CGAL::alpha_wrap_3 of the points into `mesh` (replaced, canonicalized), checked to bound a volume.
void wrap(const std::vector<Point>& points, double alpha, double offset, Mesh& mesh) {
  mesh.clear();
  CGAL::alpha_wrap_3(points, alpha, offset, mesh);
  mesh.collect_garbage();
  canonicalize(mesh);
  if (!CGAL::is_closed(mesh) || !PMP::does_bound_a_volume(mesh))
    throw PhysicsError("CGAL::alpha_wrap_3 returned a mesh that does not bound a volume (" +
                       std::to_string(mesh.number_of_faces()) + " faces)");
}

void write_off(const Mesh& mesh, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw IoError("cannot open " + path + " for writing");
  out.precision(17);
  out << "OFF\n" << mesh.number_of_vertices() << ' ' << mesh.number_of_faces() << " 0\n";
  for (const auto v : mesh.vertices()) {
    const Point& p = mesh.point(v);
    out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  }
  for (const auto f : mesh.faces()) {
    out << 3;
    for (const auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
      out << ' ' << static_cast<std::uint32_t>(v);
    out << '\n';
  }
  if (!out.flush()) throw IoError("cannot write " + path);
}

void write_ply(const Mesh& mesh, const std::string& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw IoError("cannot open " + path + " for writing");
  out << "ply\nformat binary_little_endian 1.0\ncomment gravel handoff shape\nelement vertex "
      << mesh.number_of_vertices()
      << "\nproperty double x\nproperty double y\nproperty double z\nelement face " << mesh.number_of_faces()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  static_assert(std::endian::native == std::endian::little, "PLY writer assumes a little-endian machine");
  for (const auto v : mesh.vertices()) {
    const Point& p = mesh.point(v);
    const double xyz[3] = {p.x(), p.y(), p.z()};
    out.write(reinterpret_cast<const char*>(xyz), sizeof xyz);
  }
  for (const auto f : mesh.faces()) {
    const unsigned char n = 3;
    out.write(reinterpret_cast<const char*>(&n), 1);
    for (const auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      const auto i = static_cast<std::int32_t>(static_cast<std::uint32_t>(v));
      out.write(reinterpret_cast<const char*>(&i), sizeof i);
    }
  }
  if (!out.flush()) throw IoError("cannot write " + path);
}

}  // namespace

Shape::Shape(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Shape::Shape(Shape&&) noexcept = default;
Shape& Shape::operator=(Shape&&) noexcept = default;
Shape::~Shape() = default;

Shape Shape::build(std::span<const Vec3> points, const ShapeParams& params) {
  if (!(params.spacing > 0.0 && std::isfinite(params.spacing)))
    throw ConfigError("handoff.spacing must be > 0, got " + std::to_string(params.spacing));
  if (!(params.alpha_multiple > 0.0 && std::isfinite(params.alpha_multiple)))
    throw ConfigError("handoff.alpha must be > 0 (a multiple of the SPH spacing), got " +
                      std::to_string(params.alpha_multiple));
  if (params.surface == ShapeSurface::alpha_wrap &&
      !(params.surface_offset > 0.0 && std::isfinite(params.surface_offset)))
    throw ConfigError("handoff.surface_offset must be > 0 (in SPH spacings), got " +
                      std::to_string(params.surface_offset));
  if (!(params.volume >= 0.0 && std::isfinite(params.volume)))
    throw ConfigError("handoff.volume must be >= 0 (0: unknown), got " + std::to_string(params.volume));
  if (points.size() < 4)
    throw PhysicsError("the alpha shape needs at least 4 core particles, got " +
                       std::to_string(points.size()));

  auto impl = std::make_unique<Impl>();
  impl->surface = params.surface;
  Stopwatch clock;
  std::vector<Point> cgal_points;
  cgal_points.reserve(points.size());
  for (const Vec3& p : points) cgal_points.push_back(to_point(p));
  // The result is a function of the point SET: the Delaunay triangulation's insertion order (spatial_sort
  // of the given order), its cell container order (the order of every sum over cells) and alpha_wrap_3's
  // AABB tree and gate queue all follow the input order, so sort it first (lexicographic x, y, z; exact
  // duplicates are adjacent and interchangeable). Every other order in here is the cell container's or a
  // sort by value, never an address (see regular_facets and canonicalize).
  std::sort(cgal_points.begin(), cgal_points.end(),
            [](const Point& a, const Point& b) { return CGAL::compare_xyz(a, b) == CGAL::SMALLER; });

  auto as =
      std::make_unique<AlphaShape>(cgal_points.begin(), cgal_points.end(), 0.0, AlphaShape::REGULARIZED);
  if (as->dimension() < 3)
    throw PhysicsError("the " + std::to_string(points.size()) +
                       " core particles are coplanar (or collinear); they bound no volume");
  const auto cgal_optimum = [&] {
    const auto optimal = as->find_optimal_alpha(1);
    return optimal == as->alpha_end() ? std::numeric_limits<double>::infinity() : *optimal;
  };
  const double requested = params.alpha_multiple * params.spacing;
  double optimal_alpha = params.cgal_optimal_alpha ? cgal_optimum() : one_component_alpha(*as);
  const auto choose = [&] {
    double alpha = std::max(requested * requested, optimal_alpha);
    if (!std::isfinite(alpha))
      alpha = as->get_nth_alpha(static_cast<int>(as->number_of_alphas()));  // largest
    as->set_alpha(alpha);
    impl->alpha_radius = std::sqrt(alpha);
    impl->n_components = static_cast<int>(as->number_of_solid_components());
  };
  choose();
  if (impl->n_components != 1 && !params.cgal_optimal_alpha && std::isfinite(optimal_alpha)) {
    optimal_alpha = cgal_optimum();  // cannot happen unless the counts above disagree with CGAL's: ask it
    choose();
  }
  impl->optimal_alpha_radius = std::sqrt(optimal_alpha);
  for (auto c = as->finite_cells_begin(); c != as->finite_cells_end(); ++c)
    if (as->classify(c) == AlphaShape::INTERIOR)
      impl->alpha_shape_volume += tetra_volume(c->vertex(0)->point(), c->vertex(1)->point(),
                                               c->vertex(2)->point(), c->vertex(3)->point());
  impl->alpha_seconds = clock.seconds();

  clock.reset();
  if (params.surface == ShapeSurface::alpha_shape) {
    const bool manifold = boundary_mesh(*as, impl->mesh);
    impl->closed_manifold = manifold && CGAL::is_closed(impl->mesh);
    impl->volume = impl->alpha_shape_volume;
    impl->alpha_shape = std::move(as);
    impl->hint = impl->alpha_shape->infinite_cell();
  } else {
    // Offset: fixed, or from the known volume, V(t) ~ V_alpha + A_alpha t to first order, then one secant
    // step on the wrap's own volume and area if that was not within 0.2 %.
    double offset = params.surface_offset * params.spacing;
    const double min_offset = 0.02 * params.spacing, max_offset = 2.0 * params.spacing;
    if (params.volume > 0.0) {
      const double area = boundary_area(*as);
      if (area > 0.0)
        offset = std::clamp((params.volume - impl->alpha_shape_volume) / area, min_offset, max_offset);
    }
    as.reset();  // the Delaunay triangulation is the big memory item; the wrap does not need it
    wrap(cgal_points, impl->alpha_radius, offset, impl->mesh);
    impl->volume = PMP::volume(impl->mesh);
    if (params.volume > 0.0 && std::fabs(impl->volume / params.volume - 1.0) > 0.002) {
      const double area = PMP::area(impl->mesh);
      const double next = std::clamp(offset + (params.volume - impl->volume) / area, min_offset, max_offset);
      if (next != offset) {
        offset = next;
        wrap(cgal_points, impl->alpha_radius, offset, impl->mesh);
        impl->volume = PMP::volume(impl->mesh);
      }
    }
    impl->offset = offset;
    impl->closed_manifold = true;
    impl->side = std::make_unique<SideOfMesh>(impl->mesh);
  }
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (const auto v : impl->mesh.vertices()) {
    const Point& p = impl->mesh.point(v);
    const Vec3 x(p.x(), p.y(), p.z());
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  impl->lo = lo;
  impl->hi = hi;
  impl->surface_seconds = clock.seconds();
  return Shape(std::move(impl));
}

double Shape::volume() const {
  return impl_->volume;
}
double Shape::alpha_shape_volume() const {
  return impl_->alpha_shape_volume;
}
int Shape::n_components() const {
  return impl_->n_components;
}
double Shape::alpha_radius() const {
  return impl_->alpha_radius;
}
double Shape::optimal_alpha_radius() const {
  return impl_->optimal_alpha_radius;
}
double Shape::surface_offset() const {
  return impl_->offset;
}
bool Shape::closed_manifold() const {
  return impl_->closed_manifold;
}
std::size_t Shape::n_vertices() const {
  return impl_->mesh.number_of_vertices();
}
std::size_t Shape::n_faces() const {
  return impl_->mesh.number_of_faces();
}
Vec3 Shape::lo() const {
  return impl_->lo;
}
Vec3 Shape::hi() const {
  return impl_->hi;
}
double Shape::alpha_seconds() const {
  return impl_->alpha_seconds;
}
double Shape::surface_seconds() const {
  return impl_->surface_seconds;
}

bool Shape::contains(const Vec3& q) const {
  if ((q.array() < impl_->lo.array()).any() || (q.array() > impl_->hi.array()).any()) return false;
  return impl_->inside(q);
}

void Shape::contains(std::span<const Vec3> queries, std::span<std::uint8_t> inside) const {
  if (inside.size() != queries.size())
    throw std::invalid_argument("Shape::contains: " + std::to_string(queries.size()) + " queries but " +
                                std::to_string(inside.size()) + " results");
  for (const std::size_t i : morton_order(queries)) inside[i] = contains(queries[i]) ? 1 : 0;
}

void Shape::write_shape(const std::string& path) const {
  const auto dot = path.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  if (ext != ".off" && ext != ".ply")
    throw IoError("cannot write the shape to " + path + ": the name must end in .off or .ply");
  io::write_atomically(path, [&](const std::string& temp) {
    if (ext == ".off")
      write_off(impl_->mesh, temp);
    else
      write_ply(impl_->mesh, temp);
  });
}

}  // namespace gravel::handoff
