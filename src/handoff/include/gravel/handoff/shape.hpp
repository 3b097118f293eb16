// handoff: the solid shape of the SPH core (alpha shape / alpha wrap of its particles): volume, components,
// point-in-shape, mesh output. CGAL lives behind the pimpl in src/handoff/alpha_shape.cpp; this header
// must never include CGAL (it is slow to compile and only the handoff may pay for it).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "gravel/config/keys.hpp"
#include "gravel/core/vec3.hpp"

namespace gravel::handoff {

/// How the closed surface used for volume, point-in-shape and output is made (PHYSICS.md §6).
enum class ShapeSurface : std::uint8_t {
  /// CGAL::alpha_wrap_3 of the points, alpha = the alpha radius, at an offset outside the outermost points:
  /// watertight, 2-manifold and self-intersection free by construction. The outermost particles sit inside
  /// the body's surface (each stands for a cell of volume ~ spacing^3), so the offset puts the surface back
  /// where the body's is: half a spacing, or the offset that gives the body's known volume. The default
  /// (see alpha_shape.cpp for the measurements behind the choice).
  alpha_wrap,
  /// The boundary (REGULAR facets) of CGAL's regularized alpha shape itself: passes through the outermost
  /// points, so the solid is about half a spacing too thin all round (surface_offset is not applied).
  /// Inside test by point location in the alpha complex (exact); the mesh may be non-manifold.
  alpha_shape,
};

struct ShapeParams {
  double spacing = 0.0;  // m: SPH particle spacing d, e.g. the median (m / rho)^(1/3); > 0
  double alpha_multiple =
      config::keys::handoff_shape["alpha_multiple"]
          .number;              // alpha radius = alpha_multiple * spacing (CGAL's alpha is its square);
                                // raised to CGAL's optimal alpha for one solid component if smaller
  double surface_offset = 0.5;  // alpha_wrap only: surface distance outside the points, in spacings (> 0)
  double volume = 0.0;          // m^3, alpha_wrap only: the body's volume if known (SPH: sum of m / rho).
                                // > 0: the offset is chosen so that the surface encloses this volume
                                // (within 0.2 %, at most two wraps); 0: the fixed surface_offset
  ShapeSurface surface = ShapeSurface::alpha_wrap;
  bool cgal_optimal_alpha = false;  // CGAL's find_optimal_alpha(1) (binary search, ~3x slower overall at
                                    // 4e5 points) instead of the equivalent one-pass union-find
};

/// A closed solid built from a point set. Opaque (CGAL inside); movable, not copyable.
class Shape {
 public:
  /// Builds the regularized alpha shape of `points` (at least 4, not all coplanar) with the alpha radius
  /// max(alpha_multiple * spacing, optimal), where optimal is the smallest alpha radius for which CGAL's
  /// find_optimal_alpha(1) gives one solid component holding every point, then the surface chosen in
  /// `params`. Throws ConfigError for invalid params, PhysicsError for a degenerate point set.
  [[nodiscard]] static Shape build(std::span<const Vec3> points, const ShapeParams& params);

  Shape(Shape&&) noexcept;
  Shape& operator=(Shape&&) noexcept;
  ~Shape();

  /// Volume [m^3] of the closed surface (signed tetrahedra of the mesh; for ShapeSurface::alpha_shape
  /// the sum of the INTERIOR cells of the alpha complex, which is the same solid).
  [[nodiscard]] double volume() const;
  /// Volume [m^3] of the regularized alpha shape itself (INTERIOR Delaunay cells), whatever the surface.
  [[nodiscard]] double alpha_shape_volume() const;
  /// Solid components of the alpha shape at the alpha used (1 unless the point set falls apart even at
  /// the largest useful alpha).
  [[nodiscard]] int n_components() const;
  /// Alpha radius [m] used, and the optimal one (smallest radius with one solid component).
  [[nodiscard]] double alpha_radius() const;
  [[nodiscard]] double optimal_alpha_radius() const;
  /// Distance [m] of the alpha wrap outside the points (0 for ShapeSurface::alpha_shape).
  [[nodiscard]] double surface_offset() const;
  /// True if the surface mesh is closed, 2-manifold and bounds a volume (always for alpha_wrap).
  [[nodiscard]] bool closed_manifold() const;
  [[nodiscard]] std::size_t n_vertices() const;
  [[nodiscard]] std::size_t n_faces() const;
  /// Axis-aligned bounding box of the surface.
  [[nodiscard]] Vec3 lo() const;
  [[nodiscard]] Vec3 hi() const;
  /// Wall-clock seconds spent on the alpha shape (Delaunay + spectrum + optimal alpha) and on the surface.
  [[nodiscard]] double alpha_seconds() const;
  [[nodiscard]] double surface_seconds() const;

  /// True if q is inside the solid or on its surface. Thread-compatible (not for concurrent calls).
  [[nodiscard]] bool contains(const Vec3& q) const;
  /// inside[i] = contains(queries[i]) for many points at once (sorted internally for locality).
  void contains(std::span<const Vec3> queries, std::span<std::uint8_t> inside) const;

  /// Writes the surface mesh as OFF (".off") or binary little-endian PLY (".ply"), under a temporary name
  /// then renamed, so `path` is complete or absent. Throws IoError.
  void write_shape(const std::string& path) const;

 private:
  struct Impl;
  explicit Shape(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace gravel::handoff
