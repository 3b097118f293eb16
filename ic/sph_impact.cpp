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
#include "sph_impact_internal.hpp"

namespace gravel::ic {

namespace detail {

void require_parameter(bool ok, const char* key, const char* rule, double value) {
  if (!ok)
    throw ConfigError(std::string("sph_impact.") + key + " must be " + rule + ", got " +
                      format_double(value) + ".");
}

namespace {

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

Vec3 unit_vector(Rng& rng) {
  const double z = rng.uniform(-1.0, 1.0);
  const double phi = rng.uniform(0.0, 2.0 * constants::pi);
  const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
  return Vec3(s * std::cos(phi), s * std::sin(phi), z);
}

std::pair<Vec3, Vec3> perpendiculars(const Vec3& axis) {
  const Vec3 helper = std::abs(axis.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 t1 = axis.cross(helper).normalized();
  return {t1, axis.cross(t1)};
}

Vec3 in_cone(const Vec3& axis, double half_angle, Rng& rng) {
  const auto [t1, t2] = perpendiculars(axis);
  const double c = 1.0 - rng.uniform() * (1.0 - std::cos(half_angle));
  const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
  const double phi = rng.uniform(0.0, 2.0 * constants::pi);
  return c * axis + s * (std::cos(phi) * t1 + std::sin(phi) * t2);
}

std::uint64_t cell_key(const Vec3& x, double cell, int dx, int dy, int dz) {
  const auto c = [&](double v, int shift) {
    return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v / cell)) + shift) &
           ((1ULL << 21) - 1);
  };
  return c(x.x(), dx) << 42 | c(x.y(), dy) << 21 | c(x.z(), dz);
}

bool SeparatedPoints::try_add(const Vec3& x) {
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

double PointGrid::nearest(const Vec3& x) const {
  double best = INFINITY;
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const auto it = cells_.find(cell_key(x, cell_, dx, dy, dz));
        if (it == cells_.end()) continue;
        for (const Vec3& y : it->second) best = std::min(best, (x - y).squaredNorm());
      }
  return std::sqrt(best);
}

bool PointGrid::clear_of(const Vec3& x, double r) const {
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const auto it = cells_.find(cell_key(x, cell_, dx, dy, dz));
        if (it == cells_.end()) continue;
        for (const Vec3& y : it->second)
          if ((x - y).squaredNorm() < r * r) return false;
      }
  return true;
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

CoreLattice core_lattice(const CoreShape& shape, std::uint64_t n_core) {
  CoreLattice lattice;
  lattice.spacing = choose_spacing(shape, n_core);
  std::vector<Vec3> sites;
  std::vector<double> levels;
  for_each_inside(shape, lattice.spacing, [&](const Vec3& x, double level) {
    sites.push_back(x);
    levels.push_back(level);
  });
  double cut = 0.0;  // keep level < cut, and as many level == cut as needed
  {
    std::vector<double> sorted = levels;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(n_core - 1), sorted.end());
    cut = sorted[n_core - 1];
  }
  std::uint64_t below = 0;
  for (double level : levels) below += level < cut ? 1 : 0;
  std::uint64_t ties = n_core - below;
  lattice.sites.reserve(n_core);
  for (std::size_t k = 0; k < sites.size(); ++k) {
    if (levels[k] > cut) continue;
    if (levels[k] == cut) {
      if (ties == 0) continue;
      --ties;
    }
    lattice.sites.push_back(sites[k]);
  }
  return lattice;
}

CraterFrame crater_frame(const CoreShape& shape) {
  const CoreShape::Crater& crater = shape.craters[0];
  CraterFrame frame;
  frame.centre = crater.centre;
  frame.radius = crater.radius;
  frame.normal = crater.centre.normalized();
  std::tie(frame.t1, frame.t2) = perpendiculars(frame.normal);
  const double depth_of_centre = crater.centre.norm() - shape.surface_radius(frame.normal);
  frame.rim = std::sqrt(std::max(0.0, crater.radius * crater.radius - depth_of_centre * depth_of_centre));
  return frame;
}

std::pair<Vec3, Vec3> CraterFrame::launch_point(Rng& rng, double reach) const {
  const double r = reach * std::sqrt(rng.uniform());
  const double phi = rng.uniform(0.0, 2.0 * constants::pi);
  const Vec3 outward = std::cos(phi) * t1 + std::sin(phi) * t2;
  const Vec3 q = centre - radius * normal + r * outward;
  return {centre + radius * (q - centre).normalized(), outward};
}

std::vector<SprayParticle> draw_spray(const SphImpact& p, const CraterFrame& crater, const CoreMotion& motion,
                                      double d, double v_esc, std::uint64_t n_spray, std::uint64_t n_slow,
                                      bool slow_first, Rng& rng,
                                      const std::function<bool(const Vec3&)>& accept) {
  struct Jet {
    Vec3 axis;
    double half_angle;
  };
  std::array<Jet, 4> jets;
  for (std::size_t k = 0; k < jets.size(); ++k) {
    const double tilt = rng.uniform(10.0, 35.0) * kDegree;
    const double azimuth = (90.0 * static_cast<double>(k) + rng.uniform(-20.0, 20.0)) * kDegree;
    jets[k].axis = std::cos(tilt) * crater.normal +
                   std::sin(tilt) * (std::cos(azimuth) * crater.t1 + std::sin(azimuth) * crater.t2);
    jets[k].half_angle = rng.uniform(8.0, 15.0) * kDegree;
  }
  const double v_lo = 1.5 * v_esc;
  const double k_exponent = 1.2;
  const double tail = std::pow(p.max_ejecta_speed / v_lo, -k_exponent);

  std::vector<SprayParticle> spray;
  spray.reserve(n_spray);
  const std::uint64_t n_fast = n_spray - n_slow;
  for (std::uint64_t e = 0; e < n_spray; ++e) {
    const bool slow = slow_first ? e < n_slow : e >= n_fast;
    Vec3 launch, direction, x;
    double speed = 0.0;
    for (int attempt = 0;; ++attempt) {
      if (attempt >= kMaxEjectaAttempts)
        throw ConfigError("sph_impact: the ejecta do not fit " + format_double(kEjectaSeparation) +
                          " spacings apart near the crater (ejecta_fraction " +
                          format_double(p.ejecta_fraction) + ", age " + format_double(p.age) +
                          " s); lower ejecta_fraction or raise age.");
      Vec3 outward;
      if (slow) {
        // The curtain: a cone opening 25-50 degrees from the crater normal, leaning away from the axis.
        std::tie(launch, outward) = crater.launch_point(rng, 0.9 * crater.rim);
        const double lean = rng.uniform(25.0, 50.0) * kDegree;
        direction = in_cone(std::cos(lean) * crater.normal + std::sin(lean) * outward, 8.0 * kDegree, rng);
        speed = rng.uniform(0.3, 1.2) * v_esc;
      } else {
        std::tie(launch, outward) = crater.launch_point(rng, 0.5 * crater.rim);
        const Jet& jet =
            jets[std::min<std::size_t>(jets.size() - 1, static_cast<std::size_t>(rng.uniform() * 4.0))];
        direction = in_cone(jet.axis, jet.half_angle, rng);
        speed = v_lo * std::pow(1.0 - rng.uniform() * (1.0 - tail), -1.0 / k_exponent);
      }
      const double flight = p.age - rng.uniform(0.0, 0.5 * p.age);
      const double lift = slow ? rng.uniform(3.0, 8.0) * d : 3.0 * d;
      x = launch + (lift + speed * flight) * direction;
      if (accept(x)) break;
    }
    const bool impactor = rng.uniform() < 0.3;
    spray.push_back({x, motion.at(launch) + speed * direction, impactor});
  }
  if (slow_first)
    std::rotate(spray.begin(), spray.begin() + static_cast<std::ptrdiff_t>(n_slow), spray.end());
  return spray;
}

}  // namespace detail

double CoreShape::surface_radius(const Vec3& direction) const noexcept {
  const Vec3 u = direction.normalized();
  double f = 1.0;
  for (const Lobe& lobe : lobes) f += lobe.amplitude * detail::legendre(lobe.degree, u.dot(lobe.axis));
  return radius * f;
}

double CoreShape::level(const Vec3& x) const noexcept {
  const double r = x.norm();
  double value = r - surface_radius(r > 0.0 ? x : Vec3::UnitZ());
  for (const Crater& crater : craters) value = std::max(value, crater.radius - (x - crater.centre).norm());
  return value;
}

namespace {

/// The sparse style: sph_impact() steps 1-6 of its first list.
SphImpactState sph_impact_sparse(const SphImpact& p, std::uint64_t seed) {
  using namespace detail;
  SphImpactState out;
  out.n_ejecta = static_cast<std::uint64_t>(std::llround(p.ejecta_fraction * static_cast<double>(p.n)));
  out.n_slow =
      static_cast<std::uint64_t>(std::llround(p.slow_ejecta_fraction * static_cast<double>(out.n_ejecta)));
  out.n_core = p.n - out.n_ejecta;

  Rng shape_rng = Rng::stream(seed, 0);
  out.shape = draw_shape(p.core_radius, shape_rng);
  const Vec3 spin_axis = unit_vector(shape_rng);
  const CoreShape& shape = out.shape;
  const CraterFrame crater = crater_frame(shape);

  // Core: lattice sites inside the shape, the outermost extra ones dropped.
  const CoreLattice lattice = core_lattice(shape, out.n_core);
  const double d = lattice.spacing;
  out.spacing = d;

  const double mass = p.density * d * d * d;
  const double volume = static_cast<double>(out.n_core) * d * d * d;
  const double core_mass = p.density * volume;
  const double equal_volume_radius = std::cbrt(3.0 * volume / (4.0 * constants::pi));
  out.escape_speed = std::sqrt(2.0 * constants::G * core_mass / equal_volume_radius);
  const double v_esc = out.escape_speed;
  require_parameter(p.max_ejecta_speed > 3.0 * v_esc, "max_ejecta_speed", "> 3 escape speeds of the core",
                    p.max_ejecta_speed);

  particles::SphState& s = out.state;
  s.resize(0, true);
  s.position.reserve(p.n);
  s.velocity.reserve(p.n);
  s.mass.reserve(p.n);
  s.density.reserve(p.n);
  s.smoothing_length.reserve(p.n);
  s.material.reserve(p.n);
  s.damage.reserve(p.n);
  CoreMotion motion;
  if (p.spin_period > 0.0) motion.omega = 2.0 * constants::pi / p.spin_period * spin_axis;
  motion.expansion_rate = p.expansion_speed / p.core_radius;

  Rng core_rng = Rng::stream(seed, 1);
  for (const Vec3& site : lattice.sites) {
    const Vec3 jitter(core_rng.uniform(-1.0, 1.0), core_rng.uniform(-1.0, 1.0), core_rng.uniform(-1.0, 1.0));
    const Vec3 x = site + 0.12 * d * jitter;
    const Vec3 noise(core_rng.normal(), core_rng.normal(), core_rng.normal());
    const double from_bowl = (x - crater.centre).norm() - crater.radius;
    const double damage = std::clamp(std::exp(-from_bowl / (0.3 * p.core_radius)), 0.0, 1.0);
    const bool impactor = from_bowl < 0.15 * crater.radius && core_rng.uniform() < 0.5;
    s.position.push_back(x);
    s.velocity.push_back(motion.at(x) + 0.02 * noise);
    s.mass.push_back(mass);
    s.density.push_back(p.density * (1.0 - 0.05 * damage) * (1.0 + 0.01 * core_rng.normal()));
    s.smoothing_length.push_back(p.smoothing_factor * d * (1.0 + 0.02 * core_rng.normal()));
    s.material.push_back(impactor ? kImpactorMaterial : kTargetMaterial);
    s.damage.push_back(damage);
  }

  // Ejecta: from the impact crater's bowl, in jets (fast) or a conical curtain (slow), every particle at
  // least kEjectaSeparation d from every other and kEjectaClearance d from the core's surface: an SPH
  // code keeps its particles about a spacing apart, and expanding ejecta only spread further.
  Rng ejecta_rng = Rng::stream(seed, 2);
  SeparatedPoints placed(kEjectaSeparation * d);
  const auto accept = [&](const Vec3& x) {
    return shape.level(x) >= kEjectaClearance * d && placed.try_add(x);
  };
  const std::size_t first_ejecta = s.position.size();
  for (const SprayParticle& e :
       draw_spray(p, crater, motion, d, v_esc, out.n_ejecta, out.n_slow, false, ejecta_rng, accept)) {
    s.position.push_back(e.position);
    s.velocity.push_back(e.velocity);
    s.mass.push_back(mass);
    s.density.push_back(0.0);  // below, once all ejecta are placed
    s.smoothing_length.push_back(0.0);
    s.material.push_back(e.impactor ? kImpactorMaterial : kTargetMaterial);
    s.damage.push_back(1.0);
  }
  // What an SPH code would report for the thinned-out ejecta: h at the cap kMaxSmoothing d that SPH codes
  // put on h (the ejecta are too sparse for the neighbour count that sets h in the core), and the summation
  // density of every particle, core and ejecta, within the kernel's support 2 h.
  const double h_max = kMaxSmoothing * d;
  const std::vector<double> rho = summation_density(
      s.position, [](std::size_t) { return 1.0; }, mass, h_max, std::span(s.position).subspan(first_ejecta));
  for (std::size_t k = 0; k < rho.size(); ++k) {
    s.density[first_ejecta + k] = rho[k];
    s.smoothing_length[first_ejecta + k] = std::min(h_max, p.smoothing_factor * std::cbrt(mass / rho[k]));
  }
  s.time = p.age;
  out.components.push_back({SphComponent::Kind::core, 0, out.n_core, true});
  if (out.n_ejecta > 0)
    out.components.push_back({SphComponent::Kind::spray, out.n_core, out.n_ejecta, false});
  return out;
}

}  // namespace

SphImpactState sph_impact(const SphImpact& p, std::uint64_t seed) {
  using detail::require_parameter;
  require_parameter(p.n >= 1000, "n", ">= 1000", static_cast<double>(p.n));
  require_parameter(p.core_radius > 0.0 && std::isfinite(p.core_radius), "core_radius", "> 0", p.core_radius);
  require_parameter(p.density > 0.0 && std::isfinite(p.density), "density", "> 0", p.density);
  require_parameter(p.ejecta_fraction >= 0.0 && p.ejecta_fraction <= 0.5, "ejecta_fraction", "in [0, 0.5]",
                    p.ejecta_fraction);
  require_parameter(p.slow_ejecta_fraction >= 0.0 && p.slow_ejecta_fraction <= 1.0, "slow_ejecta_fraction",
                    "in [0, 1]", p.slow_ejecta_fraction);
  require_parameter(p.max_ejecta_speed > 0.0 && std::isfinite(p.max_ejecta_speed), "max_ejecta_speed", "> 0",
                    p.max_ejecta_speed);
  require_parameter(p.spin_period >= 0.0 && std::isfinite(p.spin_period), "spin_period", ">= 0",
                    p.spin_period);
  require_parameter(p.expansion_speed >= 0.0 && std::isfinite(p.expansion_speed), "expansion_speed", ">= 0",
                    p.expansion_speed);
  require_parameter(p.age > 0.0 && std::isfinite(p.age), "age", "> 0", p.age);
  require_parameter(p.smoothing_factor >= 1.2 && p.smoothing_factor <= 2.0, "smoothing_factor", "in [1.2, 2]",
                    p.smoothing_factor);
  switch (p.style) {
    case SphImpactStyle::sparse:
      return sph_impact_sparse(p, seed);
    case SphImpactStyle::coherent:
      return detail::sph_impact_coherent(p, seed);
  }
  throw ConfigError("sph_impact.style must be sparse or coherent.");
}

}  // namespace gravel::ic
