// The synthetic SPH impact end state: deterministic, the documented counts, an irregular cratered core at
// SPH spacing, and ejecta that are fast, broad in speed and detached from the core.
#include "gravel/ic/sph_impact.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <vector>

#include "gravel/core/constants.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/rng.hpp"

#include "fof.hpp"

namespace gravel::ic {
namespace {

constexpr std::uint64_t kN = 40000;

const SphImpactState& small_impact() {
  static const SphImpactState state = [] {
    SphImpact p;
    p.n = kN;
    return sph_impact(p, 7);
  }();
  return state;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

/// Nearest-neighbour distances among `points` by a cell list of cell size `cell` (exact while the
/// nearest neighbour is within one cell).
std::vector<double> nearest_distances(const std::vector<Vec3>& points,
                                      const std::vector<std::size_t>& queries, double cell) {
  std::vector<double> out;
  for (std::size_t q : queries) {
    double best = INFINITY;
    for (std::size_t j = 0; j < points.size(); ++j) {
      if (j == q) continue;
      const Vec3 d = points[j] - points[q];
      if (std::abs(d.x()) > cell || std::abs(d.y()) > cell || std::abs(d.z()) > cell) continue;
      best = std::min(best, d.norm());
    }
    out.push_back(best);
  }
  return out;
}

TEST(SphImpact, SameSeedSameStateOtherSeedOtherState) {
  SphImpact p;
  p.n = 5000;
  const SphImpactState a = sph_impact(p, 11);
  const SphImpactState b = sph_impact(p, 11);
  const SphImpactState c = sph_impact(p, 12);
  EXPECT_TRUE(same_bits(a.state.position, b.state.position));
  EXPECT_TRUE(same_bits(a.state.velocity, b.state.velocity));
  EXPECT_TRUE(same_bits(a.state.density, b.state.density));
  EXPECT_TRUE(same_bits(a.state.smoothing_length, b.state.smoothing_length));
  EXPECT_TRUE(same_bits(a.state.material, b.state.material));
  EXPECT_TRUE(same_bits(a.state.damage, b.state.damage));
  EXPECT_FALSE(same_bits(a.state.position, c.state.position));
  EXPECT_NE(a.shape.craters[0].centre, c.shape.craters[0].centre);
}

TEST(SphImpact, CountsAndArraysAsRequested) {
  const SphImpactState& s = small_impact();
  EXPECT_EQ(s.state.size(), kN);
  EXPECT_EQ(s.n_ejecta, 2000u);  // ejecta_fraction 0.05
  EXPECT_EQ(s.n_slow, 200u);     // slow_ejecta_fraction 0.1
  EXPECT_EQ(s.n_core + s.n_ejecta, kN);
  for (std::size_t size : {s.state.velocity.size(), s.state.mass.size(), s.state.density.size(),
                           s.state.smoothing_length.size(), s.state.material.size(), s.state.damage.size()})
    EXPECT_EQ(size, kN);
  EXPECT_TRUE(s.state.source.empty());
  for (std::size_t i = 0; i < kN; ++i) {
    ASSERT_TRUE(s.state.position[i].allFinite() && s.state.velocity[i].allFinite()) << i;
    ASSERT_GT(s.state.mass[i], 0.0);
    ASSERT_GT(s.state.density[i], 0.0);
    ASSERT_GE(s.state.damage[i], 0.0);
    ASSERT_LE(s.state.damage[i], 1.0);
  }
}

TEST(SphImpact, DefaultParametersGiveFourHundredThousandParticles) {
  const SphImpactState s = sph_impact(SphImpact{}, 1);
  EXPECT_EQ(s.state.size(), 400000u);
  EXPECT_EQ(s.n_core, 380000u);
  // 4e5 particles in a ~25 km body: the SPH spacing is of order a kilometre (PHYSICS.md §5.3 seed example).
  EXPECT_GT(s.spacing, 400.0);
  EXPECT_LT(s.spacing, 1000.0);
}

TEST(SphImpact, CoreMassIsDensityTimesShapeVolume) {
  const SphImpactState& s = small_impact();
  const SphImpact p;
  const double core_mass = std::accumulate(s.state.mass.begin(), s.state.mass.begin() + s.n_core, 0.0);
  const double total = std::accumulate(s.state.mass.begin(), s.state.mass.end(), 0.0);
  EXPECT_NEAR(total, static_cast<double>(kN) * p.density * std::pow(s.spacing, 3), 1e-9 * total);
  // Monte Carlo volume of the shape, independent of the lattice.
  Rng rng(99);
  const double box = 1.3 * p.core_radius;
  const int samples = 400000;
  int inside = 0;
  for (int k = 0; k < samples; ++k)
    inside += s.shape.contains(Vec3(rng.uniform(-box, box), rng.uniform(-box, box), rng.uniform(-box, box)));
  const double volume = std::pow(2.0 * box, 3) * inside / samples;
  EXPECT_NEAR(core_mass / (p.density * volume), 1.0, 0.02);
  // Lobes of zero mean and two craters of a few per cent of the volume: close to the sphere's volume.
  const double sphere = 4.0 / 3.0 * constants::pi * std::pow(p.core_radius, 3);
  EXPECT_NEAR(volume / sphere, 1.0, 0.1);
}

TEST(SphImpact, CoreIsIrregularNotASphere) {
  const SphImpactState& s = small_impact();
  // Outermost radius per direction bin (12 x 6 bins in longitude and cos latitude).
  std::vector<double> outer(72, 0.0);
  for (std::size_t i = 0; i < s.n_core; ++i) {
    const Vec3& x = s.state.position[i];
    const double r = x.norm();
    const int lon =
        std::min(11, static_cast<int>((std::atan2(x.y(), x.x()) + constants::pi) / (2 * constants::pi) * 12));
    const int lat = std::min(5, static_cast<int>((x.z() / r + 1.0) / 2.0 * 6));
    outer[lon * 6 + lat] = std::max(outer[lon * 6 + lat], r);
  }
  const auto [lo, hi] = std::minmax_element(outer.begin(), outer.end());
  const double mean = std::accumulate(outer.begin(), outer.end(), 0.0) / outer.size();
  // A lattice ball would vary by about one spacing (~4 % of R here); the shape varies by tens of percent.
  EXPECT_GT((*hi - *lo) / mean, 0.15);
  // The impact crater: along its axis the surface is deeper than the undented shape by most of its depth.
  const auto& crater = s.shape.craters[0];
  const Vec3 axis = crater.centre.normalized();
  double deepest_on_axis = 0.0;
  for (std::size_t i = 0; i < s.n_core; ++i) {
    const Vec3& x = s.state.position[i];
    if ((x - x.dot(axis) * axis).norm() < 1.5 * s.spacing && x.dot(axis) > 0)
      deepest_on_axis = std::max(deepest_on_axis, x.dot(axis));
  }
  const double depth = s.shape.surface_radius(axis) - deepest_on_axis;
  EXPECT_GT(depth, 0.3 * crater.radius);
  EXPECT_LT(depth, 0.6 * crater.radius);
}

TEST(SphImpact, CoreParticlesAreAtSphSpacing) {
  const SphImpactState& s = small_impact();
  const SphImpact p;
  const double d = std::cbrt(s.state.mass[0] / p.density);  // volume per particle = m / rho0
  EXPECT_NEAR(d, s.spacing, 1e-9 * d);
  std::vector<Vec3> core(s.state.position.begin(), s.state.position.begin() + s.n_core);
  std::vector<std::size_t> queries;
  for (std::size_t q = 0; q < core.size(); q += core.size() / 300) queries.push_back(q);
  const auto nn = nearest_distances(core, queries, 2.0 * d);
  EXPECT_GT(percentile(nn, 0.5), 0.75 * d);
  EXPECT_LT(percentile(nn, 0.5), 1.05 * d);
  EXPECT_GT(percentile(nn, 0.0), 0.6 * d);  // jitter of 0.12 d per axis never brings two within 0.6 d
  for (std::size_t i = 0; i < kN; ++i) {
    ASSERT_GE(s.state.smoothing_length[i], 1.2 * d) << i;
    ASSERT_LE(s.state.smoothing_length[i], 2.0 * d) << i;
  }
  for (std::size_t i = 0; i < s.n_core; ++i) ASSERT_NEAR(s.state.density[i] / p.density, 1.0, 0.1) << i;
}

TEST(SphImpact, CoreMovesSlowerThanItsEscapeSpeed) {
  const SphImpactState& s = small_impact();
  const SphImpact p;
  const double m = std::accumulate(s.state.mass.begin(), s.state.mass.begin() + s.n_core, 0.0);
  const double r_eq = std::cbrt(3.0 * m / (4.0 * constants::pi * p.density));
  const double v_esc = std::sqrt(2.0 * constants::G * m / r_eq);
  EXPECT_NEAR(s.escape_speed / v_esc, 1.0, 1e-9);
  double fastest = 0.0;
  for (std::size_t i = 0; i < s.n_core; ++i) fastest = std::max(fastest, s.state.velocity[i].norm());
  EXPECT_LT(fastest, 0.5 * v_esc);
  // Rotation with the 6 h period: the fastest core particle moves at about omega r_max.
  EXPECT_GT(fastest, 2.0 * constants::pi / p.spin_period * 0.5 * p.core_radius);
}

TEST(SphImpact, EjectaAreFastBroadAndDetachedFromTheCore) {
  const SphImpactState& s = small_impact();
  const std::size_t n_fast = s.n_ejecta - s.n_slow;
  std::vector<double> fast, slow;
  for (std::size_t i = s.n_core; i < kN; ++i) {
    const double v = s.state.velocity[i].norm();
    (i < s.n_core + n_fast ? fast : slow).push_back(v);
  }
  const double v_max = *std::max_element(fast.begin(), fast.end());
  EXPECT_GT(v_max, 800.0);
  EXPECT_LT(v_max, 1000.0 + 20.0);  // plus the core's rotation at the launch point
  // Broad: N(>v) ~ v^-1.2 from 1.5 v_esc (~40 m/s) to 1 km/s puts the 5th and 95th percentiles a factor
  // ~8.7 apart; a narrow distribution (say +-30 % about a mean) would give < 2.
  EXPECT_GT(percentile(fast, 0.95) / percentile(fast, 0.05), 6.0);
  // Of 1800 fast ones, N(>v) ~ v^-1.2 would put ~10 % above 300 m/s and ~60 % below 100 m/s; the redraws
  // that keep the ejecta 1.3 d apart thin out the slow end, which crowds near the crater (~14 % left).
  EXPECT_GT(std::count_if(fast.begin(), fast.end(), [](double v) { return v > 300.0; }), 90);
  EXPECT_GT(std::count_if(fast.begin(), fast.end(), [](double v) { return v < 100.0; }), 150);
  // All fast ejecta escape; some slow ones do and some do not (relative to rest, the core's frame).
  EXPECT_GT(*std::min_element(fast.begin(), fast.end()), s.escape_speed);
  EXPECT_GT(std::count_if(slow.begin(), slow.end(), [&](double v) { return v < s.escape_speed; }), 70);
  EXPECT_GT(std::count_if(slow.begin(), slow.end(), [&](double v) { return v > s.escape_speed; }), 10);

  // Every ejecta particle is outside the shape, at least 2 spacings from every core particle, and moving
  // outward from the core's centre; the slow ones stay near the surface.
  const std::vector<Vec3> core(s.state.position.begin(), s.state.position.begin() + s.n_core);
  for (std::size_t i = s.n_core; i < kN; i += 7) {
    const Vec3& x = s.state.position[i];
    ASSERT_FALSE(s.shape.contains(x)) << i;
    double nearest = INFINITY;
    for (const Vec3& c : core) nearest = std::min(nearest, (c - x).squaredNorm());
    nearest = std::sqrt(nearest);
    ASSERT_GT(nearest, 2.0 * s.spacing) << i;
    if (i >= s.n_core + n_fast) {
      ASSERT_LT(nearest, 20.0 * s.spacing) << i;
    }
    ASSERT_GT(x.dot(s.state.velocity[i]), 0.0) << i;
  }
}

TEST(SphImpact, EjectaKeepMoreThanASpacingApart) {
  // SPH particles keep about a spacing apart, and expanding ejecta spread further. Equal-volume spheres at
  // the material density rho0 have radius (3 / (4 pi))^(1/3) d = 0.6204 d, so ejecta pairs closer than
  // 1.2407 d would overlap as spheres; none is (brute force over all pairs).
  const SphImpactState& s = small_impact();
  const double d = s.spacing;
  const double touching = 2.0 * std::cbrt(3.0 / (4.0 * constants::pi)) * d;
  double closest = INFINITY;
  for (std::size_t i = s.n_core; i < kN; ++i)
    for (std::size_t j = i + 1; j < kN; ++j)
      closest = std::min(closest, (s.state.position[i] - s.state.position[j]).norm());
  EXPECT_GT(closest, touching);
  EXPECT_GE(closest, 1.3 * d);
  // Not spread out at random over a huge volume either: most have an ejecta neighbour within 3 d.
  std::vector<Vec3> ejecta(s.state.position.begin() + s.n_core, s.state.position.end());
  std::vector<std::size_t> all(ejecta.size());
  std::iota(all.begin(), all.end(), 0);
  const auto nn = nearest_distances(ejecta, all, 3.0 * d);
  EXPECT_LT(percentile(nn, 0.5), 2.0 * d);
}

TEST(SphImpact, EjectaDensityIsTheSphSumOfTheirNeighbours) {
  // The ejecta's densities are what an SPH code reports for a thinned-out flow: below the intact rho0, so
  // their volumes m / rho exceed d^3. An ejecta particle with no other particle within its kernel's
  // support 2 h has only its own term, rho = m W(0, h) = m / (pi h^3) (cubic spline).
  const SphImpactState& s = small_impact();
  const SphImpact p;
  const double d = s.spacing;
  std::size_t isolated = 0;
  for (std::size_t i = s.n_core; i < kN; ++i) {
    const double rho = s.state.density[i], h = s.state.smoothing_length[i], m = s.state.mass[i];
    ASSERT_LT(rho, p.density) << i;
    ASSERT_GT(std::cbrt(m / rho), d) << i;
    bool alone = true;
    for (std::size_t j = 0; j < kN && alone; ++j)
      alone = j == i || (s.state.position[j] - s.state.position[i]).norm() >= 2.0 * h;
    if (!alone) continue;
    ++isolated;
    ASSERT_NEAR(rho, m / (constants::pi * h * h * h), 1e-12 * rho) << i;
  }
  EXPECT_GT(isolated, 10u);  // the far, fast ends of the jets
}

TEST(SphImpact, FriendsOfFriendsFindsExactlyTheCore) {
  // The split the handoff will make (PHYSICS.md §5.2): with a linking length of 1.5 spacings the core is
  // one group and no ejecta particle belongs to it.
  const SphImpactState& s = small_impact();
  const auto label = testing_util::fof_labels(s.state.position, 1.5 * s.spacing);
  const std::size_t core = label[0];
  for (std::size_t i = 0; i < s.n_core; ++i) ASSERT_EQ(label[i], core) << "core particle " << i;
  for (std::size_t i = s.n_core; i < kN; ++i) ASSERT_NE(label[i], core) << "ejecta particle " << i;
}

TEST(SphImpact, MaterialsAndDamage) {
  const SphImpactState& s = small_impact();
  std::size_t core_impactor = 0, ejecta_impactor = 0;
  for (std::size_t i = 0; i < kN; ++i) {
    const bool impactor = s.state.material[i] == kImpactorMaterial;
    ASSERT_TRUE(impactor || s.state.material[i] == kTargetMaterial);
    (i < s.n_core ? core_impactor : ejecta_impactor) += impactor;
    if (i >= s.n_core) {
      ASSERT_EQ(s.state.damage[i], 1.0);
    }
  }
  EXPECT_GT(core_impactor, 0u);
  EXPECT_LT(core_impactor, s.n_core / 10);
  EXPECT_NEAR(static_cast<double>(ejecta_impactor) / s.n_ejecta, 0.3, 0.05);
  // Damage falls off away from the impact crater: the far side is nearly intact.
  const Vec3 axis = s.shape.craters[0].centre.normalized();
  for (std::size_t i = 0; i < s.n_core; ++i)
    if (s.state.position[i].dot(axis) < -0.5 * SphImpact{}.core_radius) {
      ASSERT_LT(s.state.damage[i], 0.1) << i;
    }
}

TEST(SphImpact, ComponentsAreTheCoreThenTheSpray) {
  const SphImpactState& s = small_impact();
  ASSERT_EQ(s.components.size(), 2u);
  EXPECT_EQ(s.components[0].kind, SphComponent::Kind::core);
  EXPECT_EQ(s.components[0].first, 0u);
  EXPECT_EQ(s.components[0].count, s.n_core);
  EXPECT_TRUE(s.components[0].bound);
  EXPECT_EQ(s.components[1].kind, SphComponent::Kind::spray);
  EXPECT_EQ(s.components[1].first, s.n_core);
  EXPECT_EQ(s.components[1].count, s.n_ejecta);
  EXPECT_FALSE(s.components[1].bound);  // the slow curtain is partly bound, the jets are not
}

TEST(SphImpact, InvalidParametersNameTheKey) {
  SphImpact p;
  p.n = 10;
  try {
    (void)sph_impact(p, 1);
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("sph_impact.n"), std::string::npos) << e.what();
  }
  p = SphImpact{};
  p.n = 2000;
  p.ejecta_fraction = 0.7;
  EXPECT_THROW((void)sph_impact(p, 1), ConfigError);
  p = SphImpact{};
  p.n = 2000;
  p.max_ejecta_speed = 20.0;  // below the escape speed
  EXPECT_THROW((void)sph_impact(p, 1), ConfigError);
}

}  // namespace
}  // namespace gravel::ic
