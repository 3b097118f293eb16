// The fresh aggregate of one shape (PHYSICS.md §5.3 steps 3-4): size a packing (packing.hpp), carve it,
// check the gaps, assign equal-density masses. No CGAL here: Shape's public interface only. The pipeline
// carves many shapes at one sphere size and places the masses from the SPH particles instead.
#include "gravel/handoff/aggregate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "gravel/core/constants.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/handoff/packing.hpp"
#include "gravel/ic/exact_sum.hpp"
#include "gravel/ic/packing.hpp"

namespace gravel::handoff {
namespace {

constexpr double pi = constants::pi;

void require(bool ok, const char* key, const std::string& what) {
  if (!ok) throw ConfigError(std::string("handoff.aggregate.") + key + ": " + what);
}

void validate(const AggregateParams& p) {
  require(p.kind == AggregateKind::hcp || p.kind == AggregateKind::random || p.kind == AggregateKind::settled,
          "kind", "unknown aggregate kind");
  require(p.n_core > 0, "n_core", "must be > 0, got " + std::to_string(p.n_core));
  require(p.core_mass > 0.0 && std::isfinite(p.core_mass), "core_mass",
          "must be > 0, got " + format_double(p.core_mass));
  if (p.density_rule == BulkDensityRule::grain_density)
    require(p.grain_density > 0.0 && std::isfinite(p.grain_density), "grain_density",
            "must be > 0 with the grain_density rule, got " + format_double(p.grain_density));
  if (p.kind == AggregateKind::hcp)
    require(p.hcp_separation >= 0.0 && p.hcp_separation < 1.0, "hcp_separation",
            "must be in [0, 1), got " + format_double(p.hcp_separation));
  if (p.kind == AggregateKind::random) {
    require(p.packing_fraction > 0.0 && p.packing_fraction < 0.7, "packing_fraction",
            "must be in (0, 0.7) for a random packing, got " + format_double(p.packing_fraction));
    require(p.packing_cell >= 100, "packing_cell", "must be >= 100, got " + std::to_string(p.packing_cell));
  }
  if (p.kind == AggregateKind::settled) {
    require(std::holds_alternative<ic::RadiiEqual>(p.radii), "kind",
            "a settled aggregate is made of equal spheres (no radius distribution)");
    require(p.settle_max_n >= 100, "settle_max_n", "must be >= 100, got " + std::to_string(p.settle_max_n));
    require(p.settle_margin >= 0.0 && p.settle_margin < 1.0, "settle_margin",
            "must be in [0, 1), got " + format_double(p.settle_margin));
  }
  require(p.count_tolerance >= 0.0 && std::isfinite(p.count_tolerance), "count_tolerance",
          "must be >= 0, got " + format_double(p.count_tolerance));
}

/// The shape's centroid and a radius about it within which the whole shape lies, from inside tests at the
/// cell centres of a 64^3 grid over its box (~0.3 M tests, about a second): the farthest inside centre plus
/// half a cell diagonal, capped by the farthest box corner (which bounds the shape exactly). A part of the
/// shape thinner than a cell that sticks out past every inside cell centre can be missed.
struct BoundingBall {
  Vec3 centre = Vec3::Zero();
  double radius = 0.0;
};

BoundingBall bounding_ball(const Shape& shape) {
  constexpr int m = 64;
  const Vec3 lo = shape.lo(), cell = (shape.hi() - lo) / m;
  std::vector<Vec3> points;
  points.reserve(static_cast<std::size_t>(m) * m * m);
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) points.push_back(lo + cell.cwiseProduct(Vec3(i + 0.5, j + 0.5, k + 0.5)));
  std::vector<std::uint8_t> inside(points.size());
  shape.contains(points, inside);
  std::array<ic::ExactSum, 3> sum;
  std::size_t count = 0;
  for (std::size_t q = 0; q < points.size(); ++q)
    if (inside[q]) {
      for (int a = 0; a < 3; ++a) sum[a].add(points[q][a]);
      ++count;
    }
  if (count == 0)
    throw PhysicsError("handoff aggregate: no grid point of the shape's box is inside the shape");
  BoundingBall b;
  b.centre = Vec3(sum[0].value(), sum[1].value(), sum[2].value()) / static_cast<double>(count);
  double farthest = 0.0;
  for (std::size_t q = 0; q < points.size(); ++q)
    if (inside[q]) farthest = std::max(farthest, (points[q] - b.centre).norm());
  double corner = 0.0;
  for (int c = 0; c < 8; ++c) {
    const Vec3 x((c & 1) ? shape.hi().x() : lo.x(), (c & 2) ? shape.hi().y() : lo.y(),
                 (c & 4) ? shape.hi().z() : lo.z());
    corner = std::max(corner, (x - b.centre).norm());
  }
  b.radius = std::min(farthest + 0.5 * cell.norm(), corner);
  return b;
}

/// Spheres to settle so that the ball's interior, scaled to hold the bounding ball, holds about
/// n_core (1 + margin) centres inside the shape: n_int = n_core V_b / V_shape (1 + margin) in the interior,
/// n_int (R_out / R_int)^3 in all, with R_out = (n / phi)^(1/3) radii (phi ~ 0.6) and R_int = R_out - skin.
std::int64_t spheres_to_settle(std::int64_t n_core, double volume_ratio, double margin) {
  const double interior = static_cast<double>(n_core) * volume_ratio * (1.0 + margin);
  double n = interior;
  for (int iteration = 0; iteration < 100; ++iteration) {
    const double outer = std::cbrt(n / 0.6);
    const double inner = std::max(outer - kSettleSkin, 0.5 * outer);  // tiny balls: the skin is most of it
    n = interior * std::pow(outer / inner, 3);
  }
  return std::max<std::int64_t>(static_cast<std::int64_t>(std::ceil(n)), 500);
}

}  // namespace

double sizing_radius(double packing_fraction, double volume, std::int64_t n) {
  return std::cbrt(packing_fraction * volume / (static_cast<double>(n) * 4.0 / 3.0 * pi));
}

double min_gap(std::span<const Vec3> positions, std::span<const double> radii) {
  const std::size_t n = positions.size();
  double best = std::numeric_limits<double>::infinity();
  if (n < 2) return best;
  const double r_max = *std::max_element(radii.begin(), radii.end());
  if (!(r_max > 0.0)) return best;
  const double reach = 3.0 * r_max;  // a gap up to one radius for equal spheres
  Vec3 lo = positions[0], hi = positions[0];
  for (const Vec3& x : positions) lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
  // Cells at least `reach` wide, so every pair closer than that is in the same or adjacent cells; coarser if
  // the spheres are sparse in their box, so that the grid costs O(n) memory.
  const double cap = 8.0 * static_cast<double>(n) + 27.0;
  double cell = reach;
  std::array<std::size_t, 3> dims{};
  for (;;) {
    double total = 1.0;
    for (int a = 0; a < 3; ++a) {
      dims[a] = static_cast<std::size_t>(std::floor((hi[a] - lo[a]) / cell)) + 1;
      total *= static_cast<double>(dims[a]);
    }
    if (total <= cap) break;
    cell *= 1.25;
  }
  auto axis_index = [&](double x, int a) {
    return std::min(dims[a] - 1, static_cast<std::size_t>((x - lo[a]) / cell));
  };
  const std::size_t n_cells = dims[0] * dims[1] * dims[2];
  std::vector<std::size_t> cell_of(n), start(n_cells + 1, 0), order(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = positions[i];
    cell_of[i] = (axis_index(x.z(), 2) * dims[1] + axis_index(x.y(), 1)) * dims[0] + axis_index(x.x(), 0);
    ++start[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < n_cells; ++c) start[c + 1] += start[c];
  {
    std::vector<std::size_t> next(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) order[next[cell_of[i]]++] = i;
  }
  const double reach2 = reach * reach;
  auto test = [&](std::size_t i, std::size_t j) {
    const double dist2 = (positions[i] - positions[j]).squaredNorm();
    if (dist2 < reach2) best = std::min(best, std::sqrt(dist2) - (radii[i] + radii[j]));
  };
  const auto nx = static_cast<std::int64_t>(dims[0]), ny = static_cast<std::int64_t>(dims[1]),
             nz = static_cast<std::int64_t>(dims[2]);
  for (std::int64_t cz = 0; cz < nz; ++cz)
    for (std::int64_t cy = 0; cy < ny; ++cy)
      for (std::int64_t cx = 0; cx < nx; ++cx) {
        const auto c = static_cast<std::size_t>((cz * ny + cy) * nx + cx);
        for (std::size_t a = start[c]; a < start[c + 1]; ++a) {
          for (std::size_t b = a + 1; b < start[c + 1]; ++b) test(order[a], order[b]);
          // The 13 cells lexicographically after this one, so each pair of cells is visited once.
          for (int dz = 0; dz <= 1; ++dz)
            for (int dy = (dz == 0 ? 0 : -1); dy <= 1; ++dy)
              for (int dx = (dz == 0 && dy == 0 ? 1 : -1); dx <= 1; ++dx) {
                const std::int64_t x = cx + dx, y = cy + dy, z = cz + dz;
                if (x < 0 || x >= nx || y < 0 || y >= ny || z >= nz) continue;
                const auto o = static_cast<std::size_t>((z * ny + y) * nx + x);
                for (std::size_t b = start[o]; b < start[o + 1]; ++b) test(order[a], order[b]);
              }
        }
      }
  return best;
}

Aggregate build_aggregate(const Shape& shape, const AggregateParams& p, std::uint64_t seed) {
  validate(p);
  Aggregate out;
  AggregateReport& report = out.report;
  report.n_requested = p.n_core;
  const double shape_volume = shape.volume();
  report.shape_volume = shape_volume;
  if (!(shape_volume > 0.0)) throw PhysicsError("handoff aggregate: the shape has no volume");
  const Vec3 box = shape.hi() - shape.lo();
  const double box_volume = box.prod();

  // The anchor of the packing: one offset in [0, 1)^3 (lattice periods or tiles) per seed.
  Rng rng = Rng::stream(seed ^ 0xa66e6a7eull, 0);
  const Vec3 offset(rng.uniform(), rng.uniform(), rng.uniform());

  Stopwatch clock;
  std::optional<Packing> packing;
  BoundingBall bound;
  double length = 0.0;  // hcp: the sphere radius [m]; random: metres per packing unit; settled: per radius
  double smallest_length = 0.0;  // settled: below this the shape reaches into the ball's surface skin
  if (p.kind == AggregateKind::settled) {
    bound = bounding_ball(shape);
    report.bounding_centre = bound.centre;
    report.bounding_radius = bound.radius;
    const double volume_ratio = 4.0 / 3.0 * pi * std::pow(bound.radius, 3) / shape_volume;
    SettleParams settle = p.settle;
    settle.n = spheres_to_settle(p.n_core, volume_ratio, p.settle_margin);
    if (settle.n > p.settle_max_n)
      throw ConfigError("handoff.aggregate.settle_max_n: a settled aggregate of n_core = " +
                        std::to_string(p.n_core) + " in this shape needs " + std::to_string(settle.n) +
                        " settled spheres, more than settle_max_n = " + std::to_string(p.settle_max_n) +
                        "; raise it (the settling time grows as n^(4/3)) or use kind = \"random\"");
    // Refused if it did not come to rest or is looser than a random loose packing (Packing::settled).
    packing.emplace(Packing::settled(settle, seed));
    report.n_settled = settle.n;
    report.settle = packing->settle_report();
    report.bulk_packing_fraction = packing->bulk_fraction();
    smallest_length = bound.radius / packing->reach();
    length = smallest_length;
  } else if (p.kind == AggregateKind::hcp) {
    packing.emplace(Packing::hcp(p.hcp_separation));
    report.bulk_packing_fraction = packing->bulk_fraction();
    length = sizing_radius(report.bulk_packing_fraction, shape_volume, p.n_core);
  } else {
    // Only as many spheres as cover the shape's box once (a smaller cell is tiled: PHYSICS.md §5.3 step 3).
    const double n_box = static_cast<double>(p.n_core) * box_volume / shape_volume;
    ic::RandomPacking rp;
    rp.n = static_cast<std::int64_t>(
        std::min<double>(static_cast<double>(p.packing_cell), std::max(2000.0, n_box)));
    rp.radii = p.radii;
    rp.packing_fraction = p.packing_fraction;
    packing.emplace(Packing::random(rp, seed));
    const ic::PeriodicPacking& periodic = packing->periodic();
    report.bulk_packing_fraction = packing->bulk_fraction();
    report.reached_target = periodic.reached_target;
    // Number density n_cell / (length box)^3 = n_core / V.
    length = std::cbrt(static_cast<double>(periodic.particles.size()) * shape_volume /
                       static_cast<double>(p.n_core)) /
             periodic.box;
  }
  report.packing_seconds = clock.seconds();

  clock.reset();
  const Vec3 centre = p.kind == AggregateKind::settled ? bound.centre : Vec3(0.5 * (shape.lo() + shape.hi()));
  auto carve = [&](double at) { return packing->carve(shape, at, centre, offset); };
  particles::ParticleSet set = carve(length);
  report.n_first_carve = static_cast<std::int64_t>(set.size());
  auto count_ratio = [&] { return static_cast<double>(set.size()) / static_cast<double>(p.n_core); };
  // The settled ball is denser at the centre than further out, so one correction may not be enough; and
  // its scaling must not drop below smallest_length (the shape would reach into the skin).
  const int max_corrections = p.kind == AggregateKind::settled ? 3 : 1;
  while (p.correct_count && report.n_corrections < max_corrections &&
         std::fabs(count_ratio() - 1.0) > p.count_tolerance && !set.empty()) {
    const double next = std::max(smallest_length, length * std::cbrt(count_ratio()));  // too many: bigger
    if (next == length) break;
    length = next;
    set = carve(length);
    ++report.n_corrections;
  }
  if (p.kind == AggregateKind::settled)
    report.reached_target = report.settle.settled && count_ratio() >= 1.0 - std::max(p.count_tolerance, 0.01);
  report.carve_seconds = clock.seconds();
  report.n_carved = static_cast<std::int64_t>(set.size());
  if (set.empty())
    throw PhysicsError("handoff aggregate: no sphere centre fell inside the shape (n_core = " +
                       std::to_string(p.n_core) + ")");

  // phi_eff and the carve's centre of mass (all spheres of one density: volume-weighted).
  ic::ExactSum sphere_volume;
  std::array<ic::ExactSum, 3> moment;
  for (std::size_t k = 0; k < set.size(); ++k) {
    const double v = 4.0 / 3.0 * pi * std::pow(set.radius[k], 3);
    sphere_volume.add(v);
    for (int a = 0; a < 3; ++a) moment[a].add(v * set.position[k][a]);
  }
  const double total_sphere_volume = sphere_volume.value();
  report.effective_packing_fraction = total_sphere_volume / shape_volume;
  const double phi = report.effective_packing_fraction;

  if (p.density_rule == BulkDensityRule::mass_consistent) {
    report.bulk_density = p.core_mass / shape_volume;
    report.particle_density = report.bulk_density / phi;
  } else {
    // (b) rho_bulk = phi_eff rho_g; the solid of volume M / rho_bulk, i.e. the shape scaled by f.
    const double rho_bulk = phi * p.grain_density;
    report.scale = std::cbrt(p.core_mass / (rho_bulk * shape_volume));
    report.scale_centre = Vec3(moment[0].value(), moment[1].value(), moment[2].value()) / total_sphere_volume;
    for (std::size_t k = 0; k < set.size(); ++k) {
      set.position[k] = report.scale_centre + report.scale * (set.position[k] - report.scale_centre);
      set.radius[k] *= report.scale;
    }
    report.bulk_density = rho_bulk;
    report.particle_density = p.grain_density;
  }
  report.volume = std::pow(report.scale, 3) * shape_volume;

  // Masses: rho_particle 4/3 pi r^3, then a common factor so that the exact sum is M_core.
  ic::ExactSum mass;
  for (std::size_t k = 0; k < set.size(); ++k) {
    set.mass[k] = report.particle_density * 4.0 / 3.0 * pi * std::pow(set.radius[k], 3);
    mass.add(set.mass[k]);
  }
  const double factor = p.core_mass / mass.value();
  ic::ExactSum rescaled;
  for (double& m : set.mass) {
    m *= factor;
    rescaled.add(m);
  }
  report.mass_relative_error = std::fabs(rescaled.value() - p.core_mass) / p.core_mass;
  if (!(report.mass_relative_error <= 1e-12))
    throw PhysicsError("handoff aggregate: the masses sum to M_core only within " +
                       format_sig(report.mass_relative_error) + " (relative), not 1e-12");

  const auto [r_min, r_max] = std::minmax_element(set.radius.begin(), set.radius.end());
  report.radius_min = *r_min;
  report.radius_max = *r_max;

  clock.reset();
  report.min_gap = min_gap(set.position, set.radius);
  report.check_seconds = clock.seconds();
  if (report.min_gap < 0.0)
    throw PhysicsError("handoff aggregate: carved spheres overlap (smallest gap " +
                       format_sig(report.min_gap) + " m)");
  out.particles = std::move(set);
  return out;
}

}  // namespace gravel::handoff
