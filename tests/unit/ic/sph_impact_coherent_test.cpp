// The coherent style of the synthetic SPH end state: what real end states hold and the handoff must cope
// with — three materials at their densities, unequal masses, sheets at material density touching the core
// and escaping, bound clumps near and far, small groups, a sparse spray — checked by the test's own
// friends-of-friends, two-body energies and distances. The sparse style's bits are sph_impact_test.cpp's.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <set>
#include <vector>

#include <Eigen/Eigenvalues>

#include "gravel/core/constants.hpp"
#include "gravel/core/error.hpp"
#include "gravel/ic/sph_impact.hpp"

#include "fof.hpp"

namespace gravel::ic {
namespace {

using Kind = SphComponent::Kind;
using particles::SphState;
constexpr std::uint64_t kN = 50000;

SphImpact coherent(std::uint64_t n) {
  SphImpact p;
  p.n = n;
  p.style = SphImpactStyle::coherent;
  return p;
}

const SphImpactState& impact() {
  static const SphImpactState state = sph_impact(coherent(kN), 7);
  return state;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool same_state(const SphState& a, const SphState& b) {
  return same_bits(a.position, b.position) && same_bits(a.velocity, b.velocity) &&
         same_bits(a.mass, b.mass) && same_bits(a.density, b.density) &&
         same_bits(a.smoothing_length, b.smoothing_length) && same_bits(a.material, b.material) &&
         same_bits(a.damage, b.damage);
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

double reference_density(std::int32_t material) {
  const SphImpact p;
  return material == kIronMaterial       ? p.iron_density
         : material == kImpactorMaterial ? p.impactor_density
                                         : p.density;
}

std::vector<SphComponent> of_kind(const SphImpactState& s, Kind kind) {
  std::vector<SphComponent> out;
  for (const SphComponent& c : s.components)
    if (c.kind == kind) out.push_back(c);
  return out;
}

/// Mass, centre of mass and mean velocity of rows [first, first + count).
struct Body {
  double mass = 0.0;
  Vec3 centre = Vec3::Zero();
  Vec3 velocity = Vec3::Zero();
};
Body body_of(const SphState& s, std::size_t first, std::size_t count) {
  Body b;
  for (std::size_t i = first; i < first + count; ++i) {
    b.mass += s.mass[i];
    b.centre += s.mass[i] * s.position[i];
    b.velocity += s.mass[i] * s.velocity[i];
  }
  b.centre /= b.mass;
  b.velocity /= b.mass;
  return b;
}
Body core_of(const SphImpactState& s) {
  return body_of(s.state, 0, s.n_core);
}

/// Two-body energy test: does a body of mass m at x moving at v escape from the core?
bool escapes(const Body& core, double m, const Vec3& x, const Vec3& v) {
  return (v - core.velocity).squaredNorm() > 2.0 * constants::G * (core.mass + m) / (x - core.centre).norm();
}

/// Points in cubic cells of edge `cell`: visit(j) for every point j in the 27 cells around x.
class CellList {
 public:
  CellList(const std::vector<Vec3>& points, std::vector<std::size_t> rows, double cell)
      : points_(points), rows_(std::move(rows)), cell_(cell) {
    for (std::size_t j : rows_) cells_[key(points_[j])].push_back(j);
  }
  template <class Visit>
  void near(const Vec3& x, Visit&& visit) const {
    const auto c = key(x);
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it != cells_.end())
            for (std::size_t j : it->second) visit(j);
        }
  }
  /// Distance from x to the nearest listed point other than row `self` (infinity beyond one cell).
  double nearest(const Vec3& x, std::size_t self = SIZE_MAX) const {
    double best = INFINITY;
    near(x, [&](std::size_t j) {
      if (j != self) best = std::min(best, (points_[j] - x).norm());
    });
    return best;
  }

 private:
  std::array<long, 3> key(const Vec3& x) const {
    return {static_cast<long>(std::floor(x.x() / cell_)), static_cast<long>(std::floor(x.y() / cell_)),
            static_cast<long>(std::floor(x.z() / cell_))};
  }
  const std::vector<Vec3>& points_;
  std::vector<std::size_t> rows_;
  double cell_;
  std::map<std::array<long, 3>, std::vector<std::size_t>> cells_;
};

std::vector<std::size_t> rows(std::size_t first, std::size_t count) {
  std::vector<std::size_t> r(count);
  std::iota(r.begin(), r.end(), first);
  return r;
}

const std::vector<std::size_t>& labels() {
  static const std::vector<std::size_t> label =
      testing_util::fof_labels(impact().state.position, 1.5 * impact().spacing);
  return label;
}

/// Least distance between a particle of rows `a` and one of rows `b` (infinity beyond `cell`).
double least_distance(const SphState& s, const SphComponent& a, const SphComponent& b, double cell) {
  const CellList list(s.position, rows(b.first, b.count), cell);
  double least = INFINITY;
  for (std::size_t i = a.first; i < a.first + a.count; ++i)
    least = std::min(least, list.nearest(s.position[i]));
  return least;
}

TEST(SphImpactCoherent, SameSeedSameStateOtherSeedOtherState) {
  const SphImpactState a = sph_impact(coherent(10000), 11);
  const SphImpactState b = sph_impact(coherent(10000), 11);
  const SphImpactState c = sph_impact(coherent(10000), 12);
  EXPECT_TRUE(same_state(a.state, b.state));
  ASSERT_EQ(a.components.size(), b.components.size());
  for (std::size_t k = 0; k < a.components.size(); ++k) {
    EXPECT_EQ(a.components[k].first, b.components[k].first);
    EXPECT_EQ(a.components[k].count, b.components[k].count);
  }
  EXPECT_FALSE(same_bits(a.state.position, c.state.position));
  EXPECT_FALSE(same_bits(a.state.mass, c.state.mass));
}

TEST(SphImpactCoherent, SparseIsTheDefaultAndIgnoresTheCoherentParameters) {
  SphImpact p;
  EXPECT_EQ(p.style, SphImpactStyle::sparse);
  p.n = 5000;
  const SphImpactState a = sph_impact(p, 3);
  p.iron_density = 9000.0;
  p.mass_spread = 0.5;
  p.sheet_fraction = 0.3;
  p.n_groups = 7;
  const SphImpactState b = sph_impact(p, 3);
  EXPECT_TRUE(same_state(a.state, b.state));
}

TEST(SphImpactCoherent, CountsAddUpAndTheStateIsValid) {
  const SphImpactState& s = impact();
  const SphState& st = s.state;
  ASSERT_EQ(st.size(), kN);
  EXPECT_EQ(s.n_core + s.n_ejecta, kN);
  EXPECT_EQ(s.n_slow, 250u);  // 10 % of the 5 % spray
  // Every row in exactly one component, in row order: core, 3 clumps, 3 sheets, 40 groups, spray.
  std::vector<Kind> kinds;
  std::size_t next = 0;
  for (const SphComponent& c : s.components) {
    EXPECT_EQ(c.first, next);
    EXPECT_GT(c.count, 0u);
    next = c.first + c.count;
    kinds.push_back(c.kind);
  }
  EXPECT_EQ(next, kN);
  std::vector<Kind> expected = {Kind::core,  Kind::clump, Kind::clump, Kind::clump,
                                Kind::sheet, Kind::sheet, Kind::sheet};
  expected.insert(expected.end(), 40, Kind::group);
  expected.push_back(Kind::spray);
  EXPECT_EQ(kinds, expected);
  EXPECT_EQ(s.components[0].count, s.n_core);
  for (const SphComponent& c : of_kind(s, Kind::clump)) EXPECT_EQ(c.count, 1500u);  // 3 % each
  std::size_t sheets = 0;
  for (const SphComponent& c : of_kind(s, Kind::sheet)) sheets += c.count;
  EXPECT_EQ(sheets, 10000u);  // 20 %
  for (const SphComponent& c : of_kind(s, Kind::group)) {
    EXPECT_GE(c.count, 3u);
    EXPECT_LE(c.count, 40u);
  }
  EXPECT_EQ(s.components.back().count, 2500u);  // the spray: 5 %
  EXPECT_GT(s.n_core, kN / 2);
  for (std::size_t i = 0; i < kN; ++i) {
    ASSERT_TRUE(st.position[i].allFinite() && st.velocity[i].allFinite()) << i;
    ASSERT_TRUE(std::isfinite(st.mass[i]) && st.mass[i] > 0.0) << i;
    ASSERT_TRUE(std::isfinite(st.density[i]) && st.density[i] > 0.0) << i;
    ASSERT_TRUE(std::isfinite(st.smoothing_length[i]) && st.smoothing_length[i] > 0.0) << i;
    ASSERT_TRUE(st.damage[i] >= 0.0 && st.damage[i] <= 1.0) << i;
  }
}

TEST(SphImpactCoherent, MaterialsAtTheirDensitiesWithACompressedCentreAndAnIronCore) {
  const SphImpactState& s = impact();
  const SphState& st = s.state;
  // Median SPH density / (reference density x compression), compression 1 + 0.1 (1 - (r / r_s)^2) in the
  // core and 1 outside it; spray excluded (its density is a sum over sparse neighbours). Damage takes up
  // to 5 % off: within a few per cent, and within 1 % once the damage's 1 - 0.05 D is divided out too.
  std::map<std::int32_t, std::vector<double>> in_core, outside, undamaged;
  for (std::size_t i = 0; i < s.components.back().first; ++i) {
    const Vec3& x = st.position[i];
    const double r = x.norm() / s.shape.surface_radius(x);
    const double compression = i < s.n_core ? 1.0 + 0.1 * (1.0 - std::min(1.0, r * r)) : 1.0;
    const double ratio = st.density[i] / (reference_density(st.material[i]) * compression);
    (i < s.n_core ? in_core : outside)[st.material[i]].push_back(ratio);
    undamaged[st.material[i]].push_back(ratio / (1.0 - 0.05 * st.damage[i]));
  }
  for (std::int32_t m : {kTargetMaterial, kImpactorMaterial, kIronMaterial}) {
    ASSERT_GT(in_core[m].size(), 100u) << m;
    ASSERT_GT(outside[m].size(), 100u) << m;
    EXPECT_NEAR(median(in_core[m]), 0.975, 0.03) << m;
    EXPECT_NEAR(median(outside[m]), 0.975, 0.03) << m;
    EXPECT_NEAR(median(undamaged[m]), 1.0, 0.01) << m;
  }
  // The iron occupies the centre: inside 0.3 of the surface radius all iron, beyond 0.4 none.
  std::vector<double> centre, rim;
  for (std::size_t i = 0; i < s.n_core; ++i) {
    const double r = st.position[i].norm() / s.shape.surface_radius(st.position[i]);
    if (r < 0.3) {
      ASSERT_EQ(st.material[i], kIronMaterial) << i;
    }
    if (r > 0.4) {
      ASSERT_NE(st.material[i], kIronMaterial) << i;
    }
    if (st.material[i] == kTargetMaterial) (r < 0.6 ? centre : rim).push_back(st.density[i]);
  }
  // Compressed centre: basalt inside 0.6 r_s is ~7 % denser than the outer basalt (~1 %).
  EXPECT_GT(median(centre) / median(rim), 1.04);
  // The impactor is about 30 % of the ejecta.
  std::size_t impactor = 0;
  for (std::size_t i = s.n_core; i < kN; ++i) impactor += st.material[i] == kImpactorMaterial;
  EXPECT_NEAR(static_cast<double>(impactor) / static_cast<double>(s.n_ejecta), 0.3, 0.07);
}

TEST(SphImpactCoherent, MassesAreUnequalVolumesEqual) {
  const SphImpactState& s = impact();
  const SphState& st = s.state;
  const double d3 = std::pow(s.spacing, 3);
  std::map<std::int32_t, std::vector<double>> factor;  // m / (rho0 d^3): 1 + 0.2 u, u uniform in [-0.5, 0.5]
  for (std::size_t i = 0; i < kN; ++i)
    factor[st.material[i]].push_back(st.mass[i] / (reference_density(st.material[i]) * d3));
  std::map<std::int32_t, double> mean_mass;
  for (auto& [material, f] : factor) {
    const double mean = std::accumulate(f.begin(), f.end(), 0.0) / static_cast<double>(f.size());
    double variance = 0.0;
    for (double v : f) variance += (v - mean) * (v - mean);
    const double sd = std::sqrt(variance / static_cast<double>(f.size()));
    EXPECT_NEAR(mean, 1.0, 0.01) << material;
    EXPECT_NEAR(sd, 0.2 / std::sqrt(12.0), 0.006) << material;
    const auto [lo, hi] = std::minmax_element(f.begin(), f.end());
    EXPECT_GE(*lo, 0.9 - 1e-12) << material;
    EXPECT_LE(*hi, 1.1 + 1e-12) << material;
    EXPECT_GT(*hi / *lo, 1.18) << material;
    EXPECT_GT(std::set<double>(f.begin(), f.end()).size(), f.size() / 2) << material;
    mean_mass[material] = mean * reference_density(material) * d3;
  }
  // Equal volumes: iron particles are 7800 / 2700 = 2.9 times as heavy as basalt ones.
  EXPECT_NEAR(mean_mass[kIronMaterial] / mean_mass[kTargetMaterial], 7800.0 / 2700.0, 0.05);
  // The SPH density is the smooth local density, not mass / d^3: it does not follow the mass.
  std::size_t apart = 0;
  for (std::size_t i = 0; i < s.n_core; ++i) apart += std::abs(st.density[i] * d3 / st.mass[i] - 1.0) > 0.03;
  EXPECT_GT(apart, s.n_core / 2);
}

TEST(SphImpactCoherent, DamageIsHighAtTheBowlAndTheSurface) {
  const SphImpactState& s = impact();
  const SphState& st = s.state;
  const auto& crater = s.shape.craters[0];
  std::size_t surface = 0, deep = 0;
  for (std::size_t i = 0; i < s.n_core; ++i) {
    const Vec3& x = st.position[i];
    const double below_surface = s.shape.surface_radius(x) - x.norm();
    const double from_bowl = (x - crater.centre).norm() - crater.radius;
    if (from_bowl < 0.5 * s.spacing || below_surface < 0.5 * s.spacing) {
      ++surface;
      ASSERT_GT(st.damage[i], 0.5) << i;
    }
    if (x.norm() < 0.5 * s.shape.surface_radius(x) && from_bowl > 0.5 * s.shape.radius) {
      ++deep;
      ASSERT_LT(st.damage[i], 0.25) << i;
    }
  }
  EXPECT_GT(surface, 1000u);
  EXPECT_GT(deep, 1000u);
}

TEST(SphImpactCoherent, NoTwoParticlesCloserThanSevenTenthsOfASpacing) {
  const SphImpactState& s = impact();
  const double d = s.spacing;
  const CellList cells(s.state.position, rows(0, kN), d);
  double least = INFINITY;
  for (std::size_t i = 0; i < kN; ++i) least = std::min(least, cells.nearest(s.state.position[i], i));
  EXPECT_GE(least, 0.7 * d);
}

TEST(SphImpactCoherent, SheetsTouchTheCoreAtMaterialDensityAndEscape) {
  const SphImpactState& s = impact();
  const SphState& st = s.state;
  const double d = s.spacing;
  const auto& label = labels();
  const std::size_t core_label = label[0];
  for (std::size_t i = 0; i < s.n_core; ++i) ASSERT_EQ(label[i], core_label) << i;  // the core: one group
  std::map<std::size_t, std::size_t> group_size;
  for (std::size_t l : label) ++group_size[l];
  for (const auto& [l, size] : group_size) EXPECT_LE(size, group_size[core_label]);  // and the largest

  const Body core = core_of(s);
  const double r_eq = std::cbrt(3.0 * static_cast<double>(s.n_core) * d * d * d / (4.0 * constants::pi));
  const double v_esc = std::sqrt(2.0 * constants::G * core.mass / r_eq);
  EXPECT_NEAR(s.escape_speed / v_esc, 1.0, 1e-9);
  const CellList all(st.position, rows(0, kN), 1.3 * d);
  const SphComponent core_rows{Kind::core, 0, s.n_core, true};
  for (const SphComponent& sheet : of_kind(s, Kind::sheet)) {
    // Linked to the core by a friends-of-friends at 1.5 d, its root within a spacing of the core.
    for (std::size_t i = sheet.first; i < sheet.first + sheet.count; ++i)
      ASSERT_EQ(label[i], core_label) << i;
    EXPECT_LT(least_distance(st, sheet, core_rows, 2.0 * d), 1.0 * d);
    EXPECT_FALSE(sheet.bound);
    double slowest = INFINITY, fastest = 0.0;
    std::vector<std::size_t> overlapping;  // per particle: neighbours whose material-density spheres overlap
    std::vector<double> distance, speed;
    for (std::size_t i = sheet.first; i < sheet.first + sheet.count; ++i) {
      ASSERT_TRUE(escapes(core, 0.0, st.position[i], st.velocity[i])) << i;
      const double v = (st.velocity[i] - core.velocity).norm();
      slowest = std::min(slowest, v);
      fastest = std::max(fastest, v);
      distance.push_back((st.position[i] - core.centre).norm());
      speed.push_back(v);
      // Equal-volume spheres at the material density, radius (3 / (4 pi))^(1/3) d0, d0 = (m / rho0)^(1/3):
      // neighbours closer than 1.2407 d0 overlap.
      const double d0 = std::cbrt(st.mass[i] / reference_density(st.material[i]));
      std::size_t n = 0;
      all.near(st.position[i],
               [&](std::size_t j) { n += j != i && (st.position[j] - st.position[i]).norm() < 1.24 * d0; });
      overlapping.push_back(n);
    }
    // From ~1.3 escape speeds at the root to several at the tip, faster with distance from the core.
    EXPECT_GT(slowest, 1.2 * v_esc);
    EXPECT_LT(slowest, 1.6 * v_esc);
    EXPECT_GT(fastest, 3.0 * v_esc);
    const double mean_r = std::accumulate(distance.begin(), distance.end(), 0.0) / distance.size();
    const double mean_v = std::accumulate(speed.begin(), speed.end(), 0.0) / speed.size();
    double rv = 0.0, rr = 0.0, vv = 0.0;
    for (std::size_t k = 0; k < speed.size(); ++k) {
      rv += (distance[k] - mean_r) * (speed[k] - mean_v);
      rr += (distance[k] - mean_r) * (distance[k] - mean_r);
      vv += (speed[k] - mean_v) * (speed[k] - mean_v);
    }
    EXPECT_GT(rv / std::sqrt(rr * vv), 0.95);
    // Coherent: every particle's sphere overlaps a neighbour's.
    EXPECT_GE(*std::min_element(overlapping.begin(), overlapping.end()), 1u);
    // 2-4 layers d apart: the particles within 2.5 d of one span (layers - 1) d across the sheet (the
    // direction of least spread), plus jitter and curvature; a monolayer would span ~0.2 d.
    const CellList near(st.position, rows(sheet.first, sheet.count), 2.5 * d);
    std::vector<double> thickness;
    for (std::size_t i = sheet.first; i < sheet.first + sheet.count; i += 37) {
      std::vector<Vec3> around;
      near.near(st.position[i], [&](std::size_t j) {
        if ((st.position[j] - st.position[i]).norm() < 2.5 * d) around.push_back(st.position[j]);
      });
      Vec3 mean = Vec3::Zero();
      for (const Vec3& x : around) mean += x / static_cast<double>(around.size());
      Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
      for (const Vec3& x : around) covariance += (x - mean) * (x - mean).transpose();
      const Vec3 across = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance).eigenvectors().col(0);
      double lo = INFINITY, hi = -INFINITY;
      for (const Vec3& x : around) {
        lo = std::min(lo, (x - mean).dot(across));
        hi = std::max(hi, (x - mean).dot(across));
      }
      thickness.push_back((hi - lo) / d);
    }
    EXPECT_GT(median(thickness), 0.8);
    EXPECT_LT(median(thickness), 3.5);
  }
}

TEST(SphImpactCoherent, ClumpsAreBoundTouchingNearAndFar) {
  const SphImpactState& s = impact();
  const SphState& st = s.state;
  const double d = s.spacing;
  const auto& label = labels();
  const Body core = core_of(s);
  const SphComponent core_rows{Kind::core, 0, s.n_core, true};
  const auto clumps = of_kind(s, Kind::clump);
  ASSERT_EQ(clumps.size(), 3u);
  bool iron = false;
  for (const SphComponent& c : clumps) {
    const Body b = body_of(st, c.first, c.count);
    EXPECT_TRUE(c.bound);
    EXPECT_FALSE(escapes(core, b.mass, b.centre, b.velocity));
    // A lattice ball: its particles within about the radius of count spheres of volume d^3.
    double radius = 0.0;
    for (std::size_t i = c.first; i < c.first + c.count; ++i) {
      radius = std::max(radius, (st.position[i] - b.centre).norm());
      iron = iron || st.material[i] == kIronMaterial;
    }
    EXPECT_LT(radius, std::cbrt(3.0 * c.count / (4.0 * constants::pi)) * d + 1.5 * d);
    // Its own spin: the particles do not all move alike.
    double spread = 0.0;
    for (std::size_t i = c.first; i < c.first + c.count; ++i)
      spread = std::max(spread, (st.velocity[i] - b.velocity).norm());
    EXPECT_GT(spread, 0.1);
  }
  EXPECT_TRUE(iron);
  // Touching: within a spacing of the core, so one friends-of-friends group with it.
  const double touching = least_distance(st, clumps[0], core_rows, 3.0 * d);
  EXPECT_GE(touching, 0.7 * d);
  EXPECT_LT(touching, 1.0 * d);
  for (std::size_t i = clumps[0].first; i < clumps[0].first + clumps[0].count; ++i)
    ASSERT_EQ(label[i], label[0]);
  // Near: beyond a 1.5 d linking length from everything of the core's group, but closer than 3 d.
  const double near = least_distance(st, clumps[1], core_rows, 3.0 * d);
  EXPECT_GT(near, 1.6 * d);
  EXPECT_LT(near, 3.0 * d);
  for (std::size_t i = clumps[1].first; i < clumps[1].first + clumps[1].count; ++i) {
    ASSERT_NE(label[i], label[0]) << i;
    ASSERT_EQ(label[i], label[clumps[1].first]) << i;  // and one group of its own
  }
  // Far: a fraction of a core radius away.
  EXPECT_TRUE(std::isinf(least_distance(st, clumps[2], core_rows, 0.1 * s.shape.radius)));
  for (std::size_t i = clumps[2].first; i < clumps[2].first + clumps[2].count; ++i)
    ASSERT_NE(label[i], label[0]);
}

TEST(SphImpactCoherent, GroupsAreSmallCoherentAndFlyAway) {
  const SphImpactState& s = impact();
  const SphState& st = s.state;
  const double d = s.spacing;
  const auto& label = labels();
  const Body core = core_of(s);
  const CellList all(st.position, rows(0, kN), 1.3 * d);
  const auto groups = of_kind(s, Kind::group);
  EXPECT_EQ(groups.size(), 40u);
  for (const SphComponent& g : groups) {
    const Body b = body_of(st, g.first, g.count);
    EXPECT_FALSE(g.bound);
    EXPECT_TRUE(escapes(core, b.mass, b.centre, b.velocity));
    EXPECT_GT((b.centre - core.centre).dot(b.velocity - core.velocity), 0.0);  // outward
    // Exactly one friends-of-friends group at 1.5 d, of its own.
    for (std::size_t i = g.first; i < g.first + g.count; ++i) {
      ASSERT_EQ(label[i], label[g.first]) << i;
      const double d0 = std::cbrt(st.mass[i] / reference_density(st.material[i]));
      ASSERT_LT(all.nearest(st.position[i], i), 1.24 * d0) << i;  // at material density
    }
    EXPECT_EQ(std::count(label.begin(), label.end(), label[g.first]), static_cast<std::ptrdiff_t>(g.count));
  }
}

TEST(SphImpactCoherent, SprayIsSparseAndClearOfEverythingCoherent) {
  const SphImpactState& s = impact();
  const SphState& st = s.state;
  const double d = s.spacing;
  const SphComponent& spray = s.components.back();
  ASSERT_EQ(spray.kind, Kind::spray);
  const CellList coherent(st.position, rows(0, spray.first), 2.5 * d);
  const CellList sparse(st.position, rows(spray.first, spray.count), 1.3 * d);
  std::size_t slow_bound = 0;
  const Body core = core_of(s);
  for (std::size_t i = spray.first; i < kN; ++i) {
    ASSERT_GE(coherent.nearest(st.position[i]), 2.5 * d) << i;
    ASSERT_GE(sparse.nearest(st.position[i], i), 1.3 * d) << i;
    ASSERT_LT(st.density[i], 0.5 * reference_density(st.material[i])) << i;
    slow_bound += !escapes(core, 0.0, st.position[i], st.velocity[i]);
  }
  EXPECT_GT(slow_bound, 10u);  // the slow curtain's bound particles
}

TEST(SphImpactCoherent, CoreIsBound) {
  const SphImpactState& s = impact();
  const Body core = core_of(s);
  double fastest = 0.0;
  for (std::size_t i = 0; i < s.n_core; ++i)
    fastest = std::max(fastest, (s.state.velocity[i] - core.velocity).norm());
  EXPECT_LT(fastest, 0.5 * s.escape_speed);
}

TEST(SphImpactCoherent, InvalidParametersNameTheKey) {
  const auto key_of = [](const SphImpact& p) -> std::string {
    try {
      (void)sph_impact(p, 1);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  SphImpact p = coherent(5000);
  EXPECT_NE(key_of(p).find("sph_impact.n "), std::string::npos) << key_of(p);
  p = coherent(10000);
  p.sheet_layers = 5;
  EXPECT_NE(key_of(p).find("sph_impact.sheet_layers"), std::string::npos) << key_of(p);
  p = coherent(10000);
  p.sheet_fraction = 0.4;
  p.clump_fraction = 0.05;
  EXPECT_NE(key_of(p).find("sheet_fraction"), std::string::npos) << key_of(p);
  p = coherent(10000);
  p.mass_spread = 1.0;
  EXPECT_NE(key_of(p).find("sph_impact.mass_spread"), std::string::npos) << key_of(p);
}

}  // namespace
}  // namespace gravel::ic
