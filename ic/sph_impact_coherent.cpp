// The coherent style of the synthetic SPH end state: sph_impact() documents the construction step by step.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

#include "gravel/core/constants.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/ic/sph_impact.hpp"
#include "sph_impact_internal.hpp"

namespace gravel::ic::detail {

namespace {

// Lengths in lattice spacings d unless said otherwise.
constexpr double kContact = 0.8;      // a sheet's least distance to what it may touch (core, touching clump)
constexpr double kTouchingGap = 0.9;  // touching clump to core, least particle distance: linked at 1.5 d
constexpr double kNearGap = 2.2;      // near clump to core: in (1.6, 3), just beyond a 1.5 d linking length
constexpr double kFarGap = 0.3;       // core radii: the far clump's surface gap
constexpr double kLining = 0.12;      // impact crater radii: the impactor lining under the bowl
constexpr double kSurfaceDamage = 0.05;  // core radii: e-folding depth of the damage under the outer surface
constexpr double kSheetRoot = 2.0;       // the sheets' root circle, outside the crater's rim
constexpr double kSheetBelow = 3.0;    // the sheets' first row, below where their middle line meets the core
constexpr double kSheetReach = 1.2;    // a sheet's least distance to the core: at most this (else lowered)
constexpr double kSheetJitter = 0.06;  // per axis, sheets and groups
constexpr double kClumpJitter = 0.1;   // per axis
constexpr double kUnbound = 1.3;       // groups: least speed in two-body escape speeds
constexpr std::uint32_t kMinGroup = 3;
constexpr std::uint32_t kMaxGroup = 40;
constexpr double kHour = 3600.0;

/// The rows being written and what every piece of the state needs to know of the others.
struct Scene {
  Scene(const SphImpact& parameters, const CoreShape& core_shape, double spacing, SphImpactState& out)
      : p(parameters),
        shape(core_shape),
        crater(crater_frame(core_shape)),
        d(spacing),
        s(out.state),
        components(out.components),
        contact(kEjectaClearance * spacing),
        apart(kEjectaClearance * spacing) {}

  const SphImpact& p;
  const CoreShape& shape;
  CraterFrame crater;
  double d;
  particles::SphState& s;
  std::vector<SphComponent>& components;
  PointGrid contact;  // the core and the touching clump: sheets may touch them
  PointGrid apart;    // every other coherent piece: nothing else comes within 2.5 d of it
  double core_mass = 0.0;
  Vec3 core_centre = Vec3::Zero();
  Vec3 core_velocity = Vec3::Zero();

  [[nodiscard]] double reference_density(std::int32_t material) const {
    return material == kIronMaterial       ? p.iron_density
           : material == kImpactorMaterial ? p.impactor_density
                                           : p.density;
  }
  /// A row at material density: mass rho0 d^3 (1 + mass_spread u), density rho0 C (1 - 0.05 D) (1 + 0.01 N).
  void add(const Vec3& x, const Vec3& v, std::int32_t material, double damage, double compression, Rng& rng) {
    const double rho0 = reference_density(material);
    const double mass_factor = 1.0 + p.mass_spread * rng.uniform(-0.5, 0.5);
    const double density_noise = 1.0 + 0.01 * rng.normal();
    const double smoothing_noise = 1.0 + 0.02 * rng.normal();
    s.position.push_back(x);
    s.velocity.push_back(v);
    s.mass.push_back(rho0 * d * d * d * mass_factor);
    s.density.push_back(rho0 * compression * (1.0 - 0.05 * damage) * density_noise);
    s.smoothing_length.push_back(p.smoothing_factor * d * smoothing_noise);
    s.material.push_back(material);
    s.damage.push_back(damage);
  }
  /// Rows [first, size()) make one component (none if empty).
  void close(SphComponent::Kind kind, std::size_t first, bool bound) {
    if (s.size() > first) components.push_back({kind, first, s.size() - first, bound});
  }
  /// Mass and centre of mass of rows [first, size()).
  [[nodiscard]] std::pair<double, Vec3> mass_centre(std::size_t first) const {
    double m = 0.0;
    Vec3 mx = Vec3::Zero();
    for (std::size_t i = first; i < s.size(); ++i) {
      m += s.mass[i];
      mx += s.mass[i] * s.position[i];
    }
    return {m, mx / m};
  }
  /// Two-body escape speed from the core of a body of mass m at x [m/s].
  [[nodiscard]] double escape_from_core(double m, const Vec3& x) const {
    return std::sqrt(2.0 * constants::G * (core_mass + m) / (x - core_centre).norm());
  }
  [[nodiscard]] bool clear(const Vec3& x) const {  // 2.5 d from the surface and from everything coherent
    const double r = kEjectaClearance * d;
    return shape.level(x) >= r && contact.clear_of(x, r) && apart.clear_of(x, r);
  }
};

Vec3 uniform_vector(Rng& rng, double lo, double hi) {
  Vec3 v;
  for (int axis = 0; axis < 3; ++axis) v[axis] = rng.uniform(lo, hi);
  return v;
}

/// The `count` sites of the cubic lattice of spacing d nearest to a point drawn in one cell, relative to
/// that point, nearest first, each jittered by up to `jitter` d per axis.
std::vector<Vec3> lattice_ball(std::uint64_t count, double d, double jitter, Rng& rng) {
  const Vec3 offset = uniform_vector(rng, 0.0, d);
  const double radius = std::cbrt(3.0 * static_cast<double>(count) / (4.0 * constants::pi)) * d;
  const auto m = static_cast<long>(radius / d) + 2;
  struct Site {
    double r2;
    std::size_t index;
    Vec3 x;
  };
  std::vector<Site> sites;
  for (long k = -m; k <= m; ++k)
    for (long j = -m; j <= m; ++j)
      for (long i = -m; i <= m; ++i) {
        const Vec3 x =
            Vec3(static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)) * d - offset;
        sites.push_back({x.squaredNorm(), sites.size(), x});
      }
  const auto nearer = [](const Site& a, const Site& b) {
    return a.r2 < b.r2 || (a.r2 == b.r2 && a.index < b.index);
  };
  std::partial_sort(sites.begin(), sites.begin() + static_cast<std::ptrdiff_t>(count), sites.end(), nearer);
  std::vector<Vec3> ball;
  ball.reserve(count);
  for (std::size_t k = 0; k < count; ++k)
    ball.push_back(sites[k].x + jitter * d * uniform_vector(rng, -1.0, 1.0));
  return ball;
}

double ball_radius(const std::vector<Vec3>& ball) {
  double r = 0.0;
  for (const Vec3& q : ball) r = std::max(r, q.norm());
  return r;
}

/// Least distance from the points centre + ball[k] to the grid's points (>= the grid's cell if none is near).
double least_distance(const PointGrid& grid, const std::vector<Vec3>& ball, const Vec3& centre) {
  double least = INFINITY;
  for (const Vec3& q : ball) least = std::min(least, grid.nearest(centre + q));
  return least;
}

/// The centre t u (u a unit vector) at which the ball's least distance to the grid's points is `gap`:
/// bisection in t, from the centre on the surface (deep in) outward. The half of the ball facing the
/// core sets the distance; the whole ball is checked at the end.
Vec3 slide_to_gap(const PointGrid& grid, const std::vector<Vec3>& ball, const Vec3& u, double surface,
                  double gap, double d) {
  const double radius = ball_radius(ball);
  std::vector<Vec3> facing;
  for (const Vec3& q : ball)
    if (q.dot(u) < 0.25 * radius) facing.push_back(q);
  double lo = surface;
  double hi = surface + radius + 3.0 * d;
  while (least_distance(grid, facing, hi * u) <= gap) hi += radius;
  for (int iteration = 0; iteration < 40; ++iteration) {
    const double mid = 0.5 * (lo + hi);
    (least_distance(grid, facing, mid * u) < gap ? lo : hi) = mid;
  }
  while (least_distance(grid, ball, hi * u) < gap) hi += 0.01 * d;
  return hi * u;
}

void build_core(Scene& sc, const std::vector<Vec3>& sites, const CoreMotion& motion, std::uint64_t seed) {
  const SphImpact& p = sc.p;
  Rng rng = Rng::stream(seed, 1);
  for (const Vec3& site : sites) {
    const Vec3 x = site + 0.12 * sc.d * uniform_vector(rng, -1.0, 1.0);
    Vec3 noise;
    for (int axis = 0; axis < 3; ++axis) noise[axis] = rng.normal();
    const double r = x.norm();
    const double r_s = sc.shape.surface_radius(r > 0.0 ? x : Vec3::UnitZ());
    const double from_bowl = (x - sc.crater.centre).norm() - sc.crater.radius;
    const double damage = std::clamp(std::max(std::exp(-from_bowl / (0.3 * p.core_radius)),
                                              std::exp(-(r_s - r) / (kSurfaceDamage * p.core_radius))),
                                     0.0, 1.0);
    const std::int32_t material = r < p.iron_core_fraction * r_s           ? kIronMaterial
                                  : from_bowl < kLining * sc.crater.radius ? kImpactorMaterial
                                                                           : kTargetMaterial;
    const double compression = 1.0 + p.compression * (1.0 - std::min(1.0, (r / r_s) * (r / r_s)));
    sc.add(x, motion.at(x) + 0.02 * noise, material, damage, compression, rng);
    sc.contact.add(x);
  }
  std::tie(sc.core_mass, sc.core_centre) = sc.mass_centre(0);
  Vec3 momentum = Vec3::Zero();
  for (std::size_t i = 0; i < sc.s.size(); ++i) momentum += sc.s.mass[i] * sc.s.velocity[i];
  sc.core_velocity = momentum / sc.core_mass;
  sc.close(SphComponent::Kind::core, 0, true);
}

/// Three clumps: touching (joined to the core at 1.5 d), near (a separate group, but close), far (bound).
void build_clumps(Scene& sc, std::uint64_t count, const CoreMotion& motion, std::uint64_t seed) {
  if (count == 0) return;
  const SphImpact& p = sc.p;
  const double d = sc.d;
  const CraterFrame& c = sc.crater;
  Rng rng = Rng::stream(seed, 3);
  const double phase = rng.uniform(0.0, 2.0 * constants::pi);
  struct Kind {
    double polar_lo, polar_hi;  // degrees from the crater's normal
  };
  constexpr Kind kKinds[3] = {{80.0, 100.0}, {125.0, 150.0}, {95.0, 120.0}};
  for (int k = 0; k < 3; ++k) {
    const double polar = rng.uniform(kKinds[k].polar_lo, kKinds[k].polar_hi) * kDegree;
    const double azimuth = phase + (120.0 * k + rng.uniform(-15.0, 15.0)) * kDegree;
    const Vec3 u =
        std::cos(polar) * c.normal + std::sin(polar) * (std::cos(azimuth) * c.t1 + std::sin(azimuth) * c.t2);
    const std::vector<Vec3> ball = lattice_ball(count, d, kClumpJitter, rng);
    const double radius = ball_radius(ball);
    const double surface = sc.shape.surface_radius(u);
    const Vec3 centre = k == 0   ? slide_to_gap(sc.contact, ball, u, surface, kTouchingGap * d, d)
                        : k == 1 ? slide_to_gap(sc.contact, ball, u, surface, kNearGap * d, d)
                                 : (surface + radius + kFarGap * p.core_radius) * u;
    if (least_distance(sc.apart, ball, centre) < kEjectaClearance * d ||
        (k == 2 && least_distance(sc.contact, ball, centre) < kEjectaClearance * d))
      throw ConfigError("sph_impact: the clumps overlap (clump_fraction " + format_double(p.clump_fraction) +
                        "); lower clump_fraction.");

    const std::size_t first = sc.s.size();
    for (const Vec3& q : ball) {
      const double damage = std::min(1.0, 0.5 + 0.5 * q.squaredNorm() / (radius * radius));
      const std::int32_t material = k == 0   ? (rng.uniform() < 0.5 ? kImpactorMaterial : kTargetMaterial)
                                    : k == 1 ? (q.norm() < 0.6 * radius ? kIronMaterial : kTargetMaterial)
                                             : kIronMaterial;
      sc.add(centre + q, Vec3::Zero(), material, damage, 1.0, rng);
      (k == 0 ? sc.contact : sc.apart).add(centre + q);
    }
    // A bound centre-of-mass velocity relative to the core, and a spin of its own.
    const auto [m, com] = sc.mass_centre(first);
    const double escape = sc.escape_from_core(m, com);
    const Vec3 out = (com - sc.core_centre).normalized();
    Vec3 relative;
    if (k == 0) {
      relative = motion.at(com) - motion.at(sc.core_centre) + 0.1 * escape * out;
      if (relative.norm() > 0.8 * escape) relative *= 0.8 * escape / relative.norm();
    } else if (k == 1) {
      relative = 0.3 * escape * unit_vector(rng);
    } else {
      relative = 0.6 * escape * out.cross(unit_vector(rng)).normalized();
    }
    const Vec3 spin = 2.0 * constants::pi / (rng.uniform(3.0, 6.0) * kHour) * unit_vector(rng);
    for (std::size_t i = first; i < sc.s.size(); ++i)
      sc.s.velocity[i] = sc.core_velocity + relative + spin.cross(sc.s.position[i] - com);
    sc.close(SphComponent::Kind::clump, first, true);
  }
}

/// Sheets: sectors of a cone about the crater's normal, rooted at the core's surface just outside the rim.
void build_sheets(Scene& sc, std::uint64_t n_total, double v_esc, std::uint64_t seed) {
  const SphImpact& p = sc.p;
  const double d = sc.d;
  const CraterFrame& c = sc.crater;
  Rng rng = Rng::stream(seed, 4);
  const double sector = 2.0 * constants::pi / p.n_sheets;
  const double phase = rng.uniform(0.0, 2.0 * constants::pi);
  const Vec3 rim_centre = sc.shape.surface_radius(c.normal) * c.normal;
  const auto in_bowl = [&](const Vec3& x) {
    return (x - c.centre).norm() < c.radius && x.norm() < sc.shape.surface_radius(x);
  };
  const auto keep = [&](const Vec3& x) {
    return sc.shape.level(x) >= -0.3 * d && !in_bowl(x) && sc.contact.clear_of(x, kContact * d) &&
           sc.apart.clear_of(x, kEjectaClearance * d);
  };
  struct Site {
    Vec3 x;
    Vec3 along;  // unit, up the sheet
    double s;    // m along the sheet from the root circle
    bool inner;  // the layer nearest the axis
  };
  for (std::uint32_t k = 0; k < p.n_sheets; ++k) {
    const std::uint64_t quota = n_total / p.n_sheets + (k < n_total % p.n_sheets ? 1 : 0);
    const double lean = rng.uniform(35.0, 50.0) * kDegree;
    const double width = 0.5 * sector * rng.uniform(0.9, 1.1);
    const double middle = phase + (k + rng.uniform(-0.1, 0.1)) * sector;
    const double sin_lean = std::sin(lean), cos_lean = std::cos(lean);
    const auto point = [&](double root, double s, double phi, double offset) {
      const Vec3 e = std::cos(phi) * c.t1 + std::sin(phi) * c.t2;
      return Vec3(rim_centre + root * e + s * (cos_lean * c.normal + sin_lean * e) +
                  offset * (-sin_lean * c.normal + cos_lean * e));
    };
    // The lobes lift or lower the surface by several spacings about the nominal rim: follow the sheet's
    // middle line down to where it meets the core; a line that drops into the bowl instead starts inside
    // the rim there, so the root circle moves out.
    double root = c.rim + kSheetRoot * d;
    double meet = 20.0 * d;
    for (int widen = 0;; ++widen) {
      if (widen > 50) throw ConfigError("sph_impact: a sheet finds no rim to stand on.");
      meet = 20.0 * d;
      while (meet > -50.0 * d && sc.shape.level(point(root, meet, middle, 0.0)) >= 0.0 &&
             !in_bowl(point(root, meet, middle, 0.0)))
        meet -= 0.25 * d;
      if (!in_bowl(point(root, meet, middle, 0.0))) break;
      root += d;
    }
    // Rows d apart from kSheetBelow d below that point, outward until the quota is met; lower still if
    // the sheet does not reach the core there (its near edge then hangs over a dip).
    const Rng start = rng;
    std::vector<Site> sites;
    for (double first_row = meet - kSheetBelow * d;; first_row -= 2.0 * d) {
      if (first_row < meet - 20.0 * d) throw ConfigError("sph_impact: a sheet does not reach the core.");
      rng = start;
      sites.clear();
      std::uint64_t tried = 0;  // sites drawn, kept or not: a sheet blocked for good gives up
      for (long row = 0; sites.size() < quota; ++row) {
        const double s = first_row + static_cast<double>(row) * d;
        for (std::uint32_t layer = 0; layer < p.sheet_layers && sites.size() < quota; ++layer) {
          const double offset = (layer - 0.5 * (p.sheet_layers - 1)) * d;
          const double rho = root + s * sin_lean + offset * cos_lean;  // from the crater's axis
          const auto n_row = std::max<long>(1, static_cast<long>(std::floor(width * std::max(rho, d) / d)));
          for (long j = 0; j < n_row && sites.size() < quota; ++j) {
            const double phi =
                middle + width * ((static_cast<double>(j) + 0.5) / static_cast<double>(n_row) - 0.5);
            const Vec3 x = point(root, s, phi, offset) + kSheetJitter * d * uniform_vector(rng, -1.0, 1.0);
            const Vec3 e = std::cos(phi) * c.t1 + std::sin(phi) * c.t2;
            if (keep(x)) sites.push_back({x, cos_lean * c.normal + sin_lean * e, s, layer == 0});
            if (++tried > 4 * quota + 100000)
              throw ConfigError("sph_impact: a sheet finds no room (sheet_fraction " +
                                format_double(p.sheet_fraction) + "); lower sheet_fraction.");
          }
        }
      }
      double reach = INFINITY;
      for (const Site& site : sites) reach = std::min(reach, sc.contact.nearest(site.x));
      if (quota == 0 || reach <= kSheetReach * d) break;
    }
    // Speed along the sheet, linear in s from v_root, which makes the slowest particle unbound with margin.
    double r_min = INFINITY, s_lo = INFINITY, s_hi = -INFINITY;
    for (const Site& site : sites) {
      r_min = std::min(r_min, (site.x - sc.core_centre).norm());
      s_lo = std::min(s_lo, site.s);
      s_hi = std::max(s_hi, site.s);
    }
    const double v_root = p.sheet_root_speed * std::sqrt(2.0 * constants::G * sc.core_mass / r_min);
    const double v_tip = std::max(p.sheet_tip_speed * v_esc, 1.5 * v_root);
    const double gradient = (v_tip - v_root) / std::max(s_hi - s_lo, d);
    const std::size_t first = sc.s.size();
    for (const Site& site : sites) {
      const Vec3 v = sc.core_velocity + (v_root + gradient * (site.s - s_lo)) * site.along;
      sc.add(site.x, v, site.inner ? kImpactorMaterial : kTargetMaterial, 1.0, 1.0, rng);
    }
    for (const Site& site : sites) sc.apart.add(site.x);
    sc.close(SphComponent::Kind::sheet, first, false);
  }
}

/// Small groups flying out of the crater within 30 degrees of its normal, each clear of everything.
void build_groups(Scene& sc, const std::vector<std::uint32_t>& sizes, double v_esc, std::uint64_t seed) {
  const SphImpact& p = sc.p;
  const double d = sc.d;
  Rng rng = Rng::stream(seed, 5);
  const double v_lo = 1.5 * v_esc;
  const double k_exponent = 1.2;
  const double tail = std::pow(p.max_ejecta_speed / v_lo, -k_exponent);
  for (const std::uint32_t size : sizes) {
    const std::vector<Vec3> ball = lattice_ball(size, d, kSheetJitter, rng);
    const double radius = ball_radius(ball);
    const std::int32_t material = rng.uniform() < 0.3 ? kImpactorMaterial : kTargetMaterial;
    const double mass = size * sc.reference_density(material) * d * d * d;
    Vec3 centre, direction;
    double speed = 0.0;
    for (int attempt = 0;; ++attempt) {
      if (attempt >= kMaxEjectaAttempts)
        throw ConfigError("sph_impact: the groups find no room near the crater (n_groups " +
                          std::to_string(p.n_groups) + ", age " + format_double(p.age) +
                          " s); lower n_groups or raise age.");
      const Vec3 launch = sc.crater.launch_point(rng, 0.7 * sc.crater.rim).first;
      direction = in_cone(sc.crater.normal, 30.0 * kDegree, rng);
      speed = v_lo * std::pow(1.0 - rng.uniform() * (1.0 - tail), -1.0 / k_exponent);
      const double flight = p.age * rng.uniform(0.5, 1.0);
      centre = launch + (3.0 * d + radius + speed * flight) * direction;
      if (speed < kUnbound * sc.escape_from_core(mass, centre)) continue;
      if (std::all_of(ball.begin(), ball.end(), [&](const Vec3& q) { return sc.clear(centre + q); })) break;
    }
    const Vec3 spin = 2.0 * constants::pi / (rng.uniform(0.5, 2.0) * kHour) * unit_vector(rng);
    const std::size_t first = sc.s.size();
    for (const Vec3& q : ball) sc.add(centre + q, Vec3::Zero(), material, 1.0, 1.0, rng);
    const Vec3 com = sc.mass_centre(first).second;
    for (std::size_t i = first; i < sc.s.size(); ++i) {
      sc.s.velocity[i] = sc.core_velocity + speed * direction + spin.cross(sc.s.position[i] - com);
      sc.apart.add(sc.s.position[i]);
    }
    sc.close(SphComponent::Kind::group, first, false);
  }
}

/// The sparse spray, kept clear of everything coherent; densities by summation over every particle.
void build_spray(Scene& sc, const CoreMotion& motion, double v_esc, std::uint64_t n_spray,
                 std::uint64_t n_slow, std::uint64_t seed) {
  const SphImpact& p = sc.p;
  const double d = sc.d;
  Rng rng = Rng::stream(seed, 2);
  SeparatedPoints placed(kEjectaSeparation * d);
  const auto accept = [&](const Vec3& x) { return sc.clear(x) && placed.try_add(x); };
  const std::vector<SprayParticle> spray =
      draw_spray(p, sc.crater, motion, d, v_esc, n_spray, n_slow, true, rng, accept);
  Rng mass_rng = Rng::stream(seed, 6);
  const std::size_t first = sc.s.size();
  for (const SprayParticle& e : spray) {
    const std::int32_t material = e.impactor ? kImpactorMaterial : kTargetMaterial;
    sc.s.position.push_back(e.position);
    sc.s.velocity.push_back(e.velocity);
    sc.s.mass.push_back(sc.reference_density(material) * d * d * d *
                        (1.0 + p.mass_spread * mass_rng.uniform(-0.5, 0.5)));
    sc.s.density.push_back(0.0);  // below, once every particle is placed
    sc.s.smoothing_length.push_back(0.0);
    sc.s.material.push_back(material);
    sc.s.damage.push_back(1.0);
  }
  const double h_max = kMaxSmoothing * d;
  const std::vector<double> rho = summation_density(
      sc.s.position, [&](std::size_t j) { return sc.s.mass[j]; }, 1.0, h_max,
      std::span(sc.s.position).subspan(first));
  for (std::size_t k = 0; k < rho.size(); ++k) {
    sc.s.density[first + k] = rho[k];
    sc.s.smoothing_length[first + k] =
        std::min(h_max, p.smoothing_factor * std::cbrt(sc.s.mass[first + k] / rho[k]));
  }
  sc.close(SphComponent::Kind::spray, first, false);
}

void check_coherent(const SphImpact& p) {
  const auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  require_parameter(p.n >= 10000, "n", ">= 10000 in the coherent style", static_cast<double>(p.n));
  require_parameter(positive(p.impactor_density), "impactor_density", "> 0", p.impactor_density);
  require_parameter(positive(p.iron_density), "iron_density", "> 0", p.iron_density);
  require_parameter(p.iron_core_fraction >= 0.0 && p.iron_core_fraction <= 0.6, "iron_core_fraction",
                    "in [0, 0.6]", p.iron_core_fraction);
  require_parameter(p.compression >= 0.0 && p.compression <= 0.5, "compression", "in [0, 0.5]",
                    p.compression);
  require_parameter(p.mass_spread >= 0.0 && p.mass_spread < 1.0, "mass_spread", "in [0, 1)", p.mass_spread);
  require_parameter(p.sheet_fraction >= 0.0 && p.sheet_fraction <= 0.4, "sheet_fraction", "in [0, 0.4]",
                    p.sheet_fraction);
  require_parameter(p.n_sheets >= 1 && p.n_sheets <= 8, "n_sheets", "in [1, 8]", p.n_sheets);
  require_parameter(p.sheet_layers >= 2 && p.sheet_layers <= 4, "sheet_layers", "in [2, 4]", p.sheet_layers);
  require_parameter(p.sheet_root_speed >= 1.1 && p.sheet_root_speed <= 3.0, "sheet_root_speed", "in [1.1, 3]",
                    p.sheet_root_speed);
  require_parameter(p.sheet_tip_speed > p.sheet_root_speed && std::isfinite(p.sheet_tip_speed),
                    "sheet_tip_speed", "> sheet_root_speed", p.sheet_tip_speed);
  require_parameter(p.clump_fraction >= 0.0 && p.clump_fraction <= 0.08, "clump_fraction", "in [0, 0.08]",
                    p.clump_fraction);
  require_parameter(p.n_groups <= 200, "n_groups", "<= 200", p.n_groups);
  const double coherent = p.ejecta_fraction + p.sheet_fraction + 3.0 * p.clump_fraction;
  require_parameter(coherent <= 0.5, "ejecta_fraction + sheet_fraction + 3 clump_fraction", "<= 0.5",
                    coherent);
}

}  // namespace

SphImpactState sph_impact_coherent(const SphImpact& p, std::uint64_t seed) {
  check_coherent(p);
  const auto share = [&](double fraction) {
    return static_cast<std::uint64_t>(std::llround(fraction * static_cast<double>(p.n)));
  };
  const std::uint64_t n_spray = share(p.ejecta_fraction);
  const std::uint64_t n_slow =
      static_cast<std::uint64_t>(std::llround(p.slow_ejecta_fraction * static_cast<double>(n_spray)));
  const std::uint64_t n_sheet = share(p.sheet_fraction);
  const std::uint64_t n_clump = share(p.clump_fraction);
  std::vector<std::uint32_t> group_sizes;
  Rng size_rng = Rng::stream(seed, 7);
  std::uint64_t n_group = 0;
  for (std::uint32_t g = 0; g < p.n_groups; ++g) {
    const auto size = std::min(
        kMaxGroup, kMinGroup + static_cast<std::uint32_t>(size_rng.uniform() * (kMaxGroup - kMinGroup + 1)));
    group_sizes.push_back(size);
    n_group += size;
  }
  const std::uint64_t n_other = n_spray + n_sheet + 3 * n_clump + n_group;
  require_parameter(n_other <= p.n - (2 * p.n) / 5, "n_groups", "small enough to leave 40 % of n to the core",
                    p.n_groups);

  SphImpactState out;
  out.n_core = p.n - n_other;
  out.n_ejecta = n_other;
  out.n_slow = n_slow;
  Rng shape_rng = Rng::stream(seed, 0);
  out.shape = draw_shape(p.core_radius, shape_rng);
  const Vec3 spin_axis = unit_vector(shape_rng);
  const CoreLattice lattice = core_lattice(out.shape, out.n_core);
  const double d = lattice.spacing;
  out.spacing = d;
  CoreMotion motion;
  if (p.spin_period > 0.0) motion.omega = 2.0 * constants::pi / p.spin_period * spin_axis;
  motion.expansion_rate = p.expansion_speed / p.core_radius;

  out.state.resize(0, true);
  Scene scene(p, out.shape, d, out);
  build_core(scene, lattice.sites, motion, seed);
  const double volume = static_cast<double>(out.n_core) * d * d * d;
  out.escape_speed =
      std::sqrt(2.0 * constants::G * scene.core_mass / std::cbrt(3.0 * volume / (4.0 * constants::pi)));
  require_parameter(p.max_ejecta_speed > 3.0 * out.escape_speed, "max_ejecta_speed",
                    "> 3 escape speeds of the core", p.max_ejecta_speed);
  build_clumps(scene, n_clump, motion, seed);
  build_sheets(scene, n_sheet, out.escape_speed, seed);
  build_groups(scene, group_sizes, out.escape_speed, seed);
  build_spray(scene, motion, out.escape_speed, n_spray, n_slow, seed);
  out.state.time = p.age;
  return out;
}

}  // namespace gravel::ic::detail
