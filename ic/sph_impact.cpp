#include "gravel/ic/sph_impact.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <string>
#include <tuple>
#include <unordered_map>
#include <vector>

#include "gravel/core/constants.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/core/strings.hpp"

namespace gravel::ic {

namespace {

constexpr double kDegree = constants::pi / 180.0;

void require(bool ok, const char* key, const char* rule, double value) {
  if (!ok)
    throw ConfigError(std::string("sph_impact.") + key + " must be " + rule + ", got " +
                      format_double(value) + ".");
}

double legendre(int degree, double t) noexcept {
  switch (degree) {
    case 2:
      return 1.5 * t * t - 0.5;
    case 3:
      return (2.5 * t * t - 1.5) * t;
    case 4:
      return ((35.0 * t * t - 30.0) * t * t + 3.0) / 8.0;
    default:
      return 0.0;
  }
}

Vec3 unit_vector(Rng& rng) {
  const double z = rng.uniform(-1.0, 1.0);
  const double phi = rng.uniform(0.0, 2.0 * constants::pi);
  const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
  return Vec3(s * std::cos(phi), s * std::sin(phi), z);
}

/// Two unit vectors completing `axis` (unit) to a right-handed orthonormal basis.
std::pair<Vec3, Vec3> perpendiculars(const Vec3& axis) {
  const Vec3 helper = std::abs(axis.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 t1 = axis.cross(helper).normalized();
  return {t1, axis.cross(t1)};
}

/// A direction uniform in the cone of half-angle `half_angle` about unit `axis`.
Vec3 in_cone(const Vec3& axis, double half_angle, Rng& rng) {
  const auto [t1, t2] = perpendiculars(axis);
  const double c = 1.0 - rng.uniform() * (1.0 - std::cos(half_angle));
  const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
  const double phi = rng.uniform(0.0, 2.0 * constants::pi);
  return c * axis + s * (std::cos(phi) * t1 + std::sin(phi) * t2);
}

/// Ejecta placement (see sph_impact()): in lattice spacings d.
constexpr double kEjectaSeparation = 1.3;  // > 2 x 0.62: their equal-volume spheres at rho0 do not touch
constexpr double kEjectaClearance = 2.5;   // from the core's surface: beyond a 1.5-2 d linking length
constexpr double kMaxSmoothing = 2.0;      // h cap, below the clearance so no ejecta's h reaches the core
constexpr int kMaxEjectaAttempts = 100000; // redraws per ejecta particle before giving up

/// Cell of edge `cell` holding x, as one hash key (21 bits per axis; a wrapped key only costs a
/// distance test).
std::uint64_t cell_key(const Vec3& x, double cell, int dx = 0, int dy = 0, int dz = 0) {
  const auto c = [&](double v, int shift) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v / cell)) + shift) & ((1ULL << 21) - 1);
  };
  return c(x.x(), dx) << 42 | c(x.y(), dy) << 21 | c(x.z(), dz);
}

/// Points accepted only when no accepted point is closer than `separation`: a hash grid of that cell
/// size, so a candidate meets the points of its 27 neighbouring cells.
class SeparatedPoints {
 public:
  explicit SeparatedPoints(double separation) : separation_(separation) {}
  bool try_add(const Vec3& x) {
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(cell_key(x, separation_, dx, dy, dz));
          if (it == cells_.end()) continue;
          for (const Vec3& y : it->second)
            if ((x - y).squaredNorm() < separation_ * separation_) return false;
        }
    cells_[cell_key(x, separation_)].push_back(x);
    return true;
  }

 private:
  double separation_;
  std::unordered_map<std::uint64_t, std::vector<Vec3>> cells_;
};

/// SPH summation density rho(x) = sum_j m W(|x - x_j|, h) at each of `at`, over all `points` (each of
/// mass m), with the cubic spline kernel of support 2 h (Monaghan 1992), W(0) = 1 / (pi h^3).
std::vector<double> summation_density(std::span<const Vec3> points, double m, double h, std::span<const Vec3> at) {
  const double support = 2.0 * h;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;
  for (std::size_t j = 0; j < points.size(); ++j)
    cells[cell_key(points[j], support)].push_back(static_cast<std::uint32_t>(j));
  const double norm = m / (constants::pi * h * h * h);
  std::vector<double> rho(at.size(), 0.0);
  for (std::size_t i = 0; i < at.size(); ++i) {
    double sum = 0.0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells.find(cell_key(at[i], support, dx, dy, dz));
          if (it == cells.end()) continue;
          for (const std::uint32_t j : it->second) {
            const double q = (at[i] - points[j]).norm() / h;
            if (q < 1.0)
              sum += 1.0 - 1.5 * q * q + 0.75 * q * q * q;
            else if (q < 2.0)
              sum += 0.25 * (2.0 - q) * (2.0 - q) * (2.0 - q);
          }
        }
    rho[i] = norm * sum;
  }
  return rho;
}

CoreShape draw_shape(double radius, Rng& rng) {
  CoreShape shape;
  shape.radius = radius;
  constexpr std::array<std::pair<int, double>, 4> kLobes = {{{2, 0.12}, {2, 0.06}, {3, 0.07}, {4, 0.03}}};
  for (const auto& [degree, amplitude] : kLobes) {
    const double sign = rng.uniform() < 0.5 ? -1.0 : 1.0;
    shape.lobes.push_back({degree, sign * amplitude, unit_vector(rng)});
  }
  const Vec3 impact = unit_vector(rng);
  const double b0 = 0.45 * radius;
  shape.craters.push_back({(shape.surface_radius(impact) + 0.55 * b0) * impact, b0});
  Vec3 older = unit_vector(rng);
  while (older.dot(impact) > 0.0) older = unit_vector(rng);
  const double b1 = 0.25 * radius;
  shape.craters.push_back({(shape.surface_radius(older) + 0.7 * b1) * older, b1});
  return shape;
}

/// Sites (i, j, k) d of the cubic lattice inside `shape`, |i|, |j|, |k| <= m, in (k, j, i) order; calls
/// visit(x, level) for each.
template <class Visit>
void for_each_inside(const CoreShape& shape, double d, Visit&& visit) {
  double spread = 0.0;
  for (const auto& lobe : shape.lobes) spread += std::abs(lobe.amplitude);
  const double r_max = shape.radius * (1.0 + spread);
  const auto m = static_cast<long>(r_max / d) + 1;
  for (long k = -m; k <= m; ++k)
    for (long j = -m; j <= m; ++j)
      for (long i = -m; i <= m; ++i) {
        const Vec3 x(static_cast<double>(i) * d, static_cast<double>(j) * d, static_cast<double>(k) * d);
        const double r2 = x.squaredNorm();
        if (r2 >= r_max * r_max) continue;
        const double level = shape.level(x);
        if (level < 0.0) visit(x, level);
      }
}

std::uint64_t count_inside(const CoreShape& shape, double d) {
  std::uint64_t count = 0;
  for_each_inside(shape, d, [&](const Vec3&, double) { ++count; });
  return count;
}

/// Lattice spacing with at least `n` sites inside the shape, and not many more.
double choose_spacing(const CoreShape& shape, std::uint64_t n) {
  const double target = static_cast<double>(n);
  double d = std::cbrt(0.85 * 4.0 / 3.0 * constants::pi * std::pow(shape.radius, 3) / target);
  const double slack = std::max(8.0, 2e-3 * target);
  for (int iteration = 0; iteration < 12; ++iteration) {
    const auto count = static_cast<double>(count_inside(shape, d));
    if (count >= target && count <= target + slack) return d;
    d *= std::cbrt(std::max(count, 1.0) / (target + 0.5 * slack));
  }
  while (count_inside(shape, d) < n) d *= 0.998;
  return d;
}

}  // namespace

double CoreShape::surface_radius(const Vec3& direction) const noexcept {
  const Vec3 u = direction.normalized();
  double f = 1.0;
  for (const Lobe& lobe : lobes) f += lobe.amplitude * legendre(lobe.degree, u.dot(lobe.axis));
  return radius * f;
}

double CoreShape::level(const Vec3& x) const noexcept {
  const double r = x.norm();
  double value = r - surface_radius(r > 0.0 ? x : Vec3::UnitZ());
  for (const Crater& crater : craters) value = std::max(value, crater.radius - (x - crater.centre).norm());
  return value;
}

SphImpactState sph_impact(const SphImpact& p, std::uint64_t seed) {
  require(p.n >= 1000, "n", ">= 1000", static_cast<double>(p.n));
  require(p.core_radius > 0.0 && std::isfinite(p.core_radius), "core_radius", "> 0", p.core_radius);
  require(p.density > 0.0 && std::isfinite(p.density), "density", "> 0", p.density);
  require(p.ejecta_fraction >= 0.0 && p.ejecta_fraction <= 0.5, "ejecta_fraction", "in [0, 0.5]",
          p.ejecta_fraction);
  require(p.slow_ejecta_fraction >= 0.0 && p.slow_ejecta_fraction <= 1.0, "slow_ejecta_fraction", "in [0, 1]",
          p.slow_ejecta_fraction);
  require(p.max_ejecta_speed > 0.0 && std::isfinite(p.max_ejecta_speed), "max_ejecta_speed", "> 0",
          p.max_ejecta_speed);
  require(p.spin_period >= 0.0 && std::isfinite(p.spin_period), "spin_period", ">= 0", p.spin_period);
  require(p.expansion_speed >= 0.0 && std::isfinite(p.expansion_speed), "expansion_speed", ">= 0",
          p.expansion_speed);
  require(p.age > 0.0 && std::isfinite(p.age), "age", "> 0", p.age);
  require(p.smoothing_factor >= 1.2 && p.smoothing_factor <= 2.0, "smoothing_factor", "in [1.2, 2]",
          p.smoothing_factor);

  SphImpactState out;
  out.n_ejecta = static_cast<std::uint64_t>(std::llround(p.ejecta_fraction * static_cast<double>(p.n)));
  out.n_slow =
      static_cast<std::uint64_t>(std::llround(p.slow_ejecta_fraction * static_cast<double>(out.n_ejecta)));
  out.n_core = p.n - out.n_ejecta;

  Rng shape_rng = Rng::stream(seed, 0);
  out.shape = draw_shape(p.core_radius, shape_rng);
  const Vec3 spin_axis = unit_vector(shape_rng);
  const CoreShape& shape = out.shape;
  const CoreShape::Crater& crater = shape.craters[0];

  // Core: lattice sites inside the shape, the outermost extra ones dropped.
  const double d = choose_spacing(shape, out.n_core);
  out.spacing = d;
  std::vector<Vec3> sites;
  std::vector<double> levels;
  for_each_inside(shape, d, [&](const Vec3& x, double level) {
    sites.push_back(x);
    levels.push_back(level);
  });
  double cut = 0.0;  // keep level < cut, and as many level == cut as needed
  {
    std::vector<double> sorted = levels;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(out.n_core - 1),
                     sorted.end());
    cut = sorted[out.n_core - 1];
  }
  std::uint64_t below = 0;
  for (double level : levels) below += level < cut ? 1 : 0;
  std::uint64_t ties = out.n_core - below;

  const double mass = p.density * d * d * d;
  const double volume = static_cast<double>(out.n_core) * d * d * d;
  const double core_mass = p.density * volume;
  const double equal_volume_radius = std::cbrt(3.0 * volume / (4.0 * constants::pi));
  out.escape_speed = std::sqrt(2.0 * constants::G * core_mass / equal_volume_radius);
  const double v_esc = out.escape_speed;
  require(p.max_ejecta_speed > 3.0 * v_esc, "max_ejecta_speed", "> 3 escape speeds of the core",
          p.max_ejecta_speed);

  SphState& s = out.state;
  s.resize(0, true);
  s.position.reserve(p.n);
  s.velocity.reserve(p.n);
  s.mass.reserve(p.n);
  s.density.reserve(p.n);
  s.smoothing_length.reserve(p.n);
  s.material.reserve(p.n);
  s.damage.reserve(p.n);
  const Vec3 omega =
      p.spin_period > 0.0 ? Vec3(2.0 * constants::pi / p.spin_period * spin_axis) : Vec3::Zero();
  const double expansion_rate = p.expansion_speed / p.core_radius;
  const auto core_velocity = [&](const Vec3& x) -> Vec3 { return omega.cross(x) + expansion_rate * x; };

  Rng core_rng = Rng::stream(seed, 1);
  for (std::size_t k = 0; k < sites.size(); ++k) {
    if (levels[k] > cut) continue;
    if (levels[k] == cut) {
      if (ties == 0) continue;
      --ties;
    }
    const Vec3 jitter(core_rng.uniform(-1.0, 1.0), core_rng.uniform(-1.0, 1.0), core_rng.uniform(-1.0, 1.0));
    const Vec3 x = sites[k] + 0.12 * d * jitter;
    const Vec3 noise(core_rng.normal(), core_rng.normal(), core_rng.normal());
    const double from_bowl = (x - crater.centre).norm() - crater.radius;
    const double damage = std::clamp(std::exp(-from_bowl / (0.3 * p.core_radius)), 0.0, 1.0);
    const bool impactor = from_bowl < 0.15 * crater.radius && core_rng.uniform() < 0.5;
    s.position.push_back(x);
    s.velocity.push_back(core_velocity(x) + 0.02 * noise);
    s.mass.push_back(mass);
    s.density.push_back(p.density * (1.0 - 0.05 * damage) * (1.0 + 0.01 * core_rng.normal()));
    s.smoothing_length.push_back(p.smoothing_factor * d * (1.0 + 0.02 * core_rng.normal()));
    s.material.push_back(impactor ? kImpactorMaterial : kTargetMaterial);
    s.damage.push_back(damage);
  }

  // Ejecta: from the impact crater's bowl, in jets (fast) or a conical curtain (slow), every particle at
  // least kEjectaSeparation d from every other and kEjectaClearance d from the core's surface: an SPH
  // code keeps its particles about a spacing apart, and expanding ejecta only spread further.
  const Vec3 normal = crater.centre.normalized();
  const auto [t1, t2] = perpendiculars(normal);
  const double depth_of_centre = crater.centre.norm() - shape.surface_radius(normal);
  const double rim =
      std::sqrt(std::max(0.0, crater.radius * crater.radius - depth_of_centre * depth_of_centre));
  Rng ejecta_rng = Rng::stream(seed, 2);
  struct Jet {
    Vec3 axis;
    double half_angle;
  };
  std::array<Jet, 4> jets;
  for (std::size_t k = 0; k < jets.size(); ++k) {
    const double tilt = ejecta_rng.uniform(10.0, 35.0) * kDegree;
    const double azimuth = (90.0 * static_cast<double>(k) + ejecta_rng.uniform(-20.0, 20.0)) * kDegree;
    jets[k].axis =
        std::cos(tilt) * normal + std::sin(tilt) * (std::cos(azimuth) * t1 + std::sin(azimuth) * t2);
    jets[k].half_angle = ejecta_rng.uniform(8.0, 15.0) * kDegree;
  }
  const double v_lo = 1.5 * v_esc;
  const double k_exponent = 1.2;
  const double tail = std::pow(p.max_ejecta_speed / v_lo, -k_exponent);
  // A point of the bowl within `reach` of the crater's axis, and the outward unit vector across the axis.
  const auto launch_point = [&](Rng& rng, double reach) -> std::pair<Vec3, Vec3> {
    const double r = reach * std::sqrt(rng.uniform());
    const double phi = rng.uniform(0.0, 2.0 * constants::pi);
    const Vec3 outward = std::cos(phi) * t1 + std::sin(phi) * t2;
    const Vec3 q = crater.centre - crater.radius * normal + r * outward;
    return {crater.centre + crater.radius * (q - crater.centre).normalized(), outward};
  };

  SeparatedPoints placed(kEjectaSeparation * d);
  const std::uint64_t n_fast = out.n_ejecta - out.n_slow;
  const std::size_t first_ejecta = s.position.size();
  for (std::uint64_t e = 0; e < out.n_ejecta; ++e) {
    const bool slow = e >= n_fast;
    Vec3 launch, direction, x;
    double speed = 0.0;
    for (int attempt = 0;; ++attempt) {
      if (attempt >= kMaxEjectaAttempts)
        throw ConfigError("sph_impact: the ejecta do not fit " + format_double(kEjectaSeparation) +
                          " spacings apart near the crater (ejecta_fraction " + format_double(p.ejecta_fraction) +
                          ", age " + format_double(p.age) + " s); lower ejecta_fraction or raise age.");
      Vec3 outward;
      if (slow) {
        // The curtain: a cone opening 25-50 degrees from the crater normal, leaning away from the axis.
        std::tie(launch, outward) = launch_point(ejecta_rng, 0.9 * rim);
        const double lean = ejecta_rng.uniform(25.0, 50.0) * kDegree;
        direction = in_cone(std::cos(lean) * normal + std::sin(lean) * outward, 8.0 * kDegree, ejecta_rng);
        speed = ejecta_rng.uniform(0.3, 1.2) * v_esc;
      } else {
        std::tie(launch, outward) = launch_point(ejecta_rng, 0.5 * rim);
        const Jet& jet =
            jets[std::min<std::size_t>(jets.size() - 1, static_cast<std::size_t>(ejecta_rng.uniform() * 4.0))];
        direction = in_cone(jet.axis, jet.half_angle, ejecta_rng);
        speed = v_lo * std::pow(1.0 - ejecta_rng.uniform() * (1.0 - tail), -1.0 / k_exponent);
      }
      const double flight = p.age - ejecta_rng.uniform(0.0, 0.5 * p.age);
      const double lift = slow ? ejecta_rng.uniform(3.0, 8.0) * d : 3.0 * d;
      x = launch + (lift + speed * flight) * direction;
      if (shape.level(x) >= kEjectaClearance * d && placed.try_add(x)) break;
    }
    s.position.push_back(x);
    s.velocity.push_back(core_velocity(launch) + speed * direction);
    s.mass.push_back(mass);
    s.density.push_back(0.0);  // below, once all ejecta are placed
    s.smoothing_length.push_back(0.0);
    s.material.push_back(ejecta_rng.uniform() < 0.3 ? kImpactorMaterial : kTargetMaterial);
    s.damage.push_back(1.0);
  }
  // What an SPH code would report for the thinned-out ejecta: h at the cap kMaxSmoothing d that SPH codes
  // put on h (the ejecta are too sparse for the neighbour count that sets h in the core), and the summation
  // density of every particle, core and ejecta, within the kernel's support 2 h.
  const double h_max = kMaxSmoothing * d;
  const std::vector<double> rho =
      summation_density(s.position, mass, h_max, std::span(s.position).subspan(first_ejecta));
  for (std::size_t k = 0; k < rho.size(); ++k) {
    s.density[first_ejecta + k] = rho[k];
    s.smoothing_length[first_ejecta + k] = std::min(h_max, p.smoothing_factor * std::cbrt(mass / rho[k]));
  }
  s.time = p.age;
  return out;
}

}  // namespace gravel::ic
