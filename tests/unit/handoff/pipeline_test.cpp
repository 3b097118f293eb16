// handoff: the whole pipeline on a synthetic SPH impact (4e4 SPH particles -> ~5e3 spheres). Checked
// independently of the pipeline's own report: overlaps by brute force over all pairs, and mass, momentum
// and angular momentum (about the origin, spins included) summed here in long double against the input.
#include "gravel/handoff/pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <array>
#include <cstdio>
#include <map>
#include <numeric>
#include <vector>

#include "gravel/core/error.hpp"
#include "gravel/ic/sph_impact.hpp"

namespace gravel::handoff {
namespace {

struct LongTotals {
  long double mass = 0;
  long double p[3] = {0, 0, 0};
  long double l[3] = {0, 0, 0};
};

LongTotals long_totals(std::span<const Vec3> x, std::span<const Vec3> v, std::span<const double> m,
                       std::span<const double> r, std::span<const Vec3> w) {
  LongTotals t;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const long double mi = m[i];
    t.mass += mi;
    const long double xi[3] = {x[i].x(), x[i].y(), x[i].z()}, vi[3] = {v[i].x(), v[i].y(), v[i].z()};
    for (int k = 0; k < 3; ++k) t.p[k] += mi * vi[k];
    t.l[0] += mi * (xi[1] * vi[2] - xi[2] * vi[1]);
    t.l[1] += mi * (xi[2] * vi[0] - xi[0] * vi[2]);
    t.l[2] += mi * (xi[0] * vi[1] - xi[1] * vi[0]);
    if (!w.empty()) {
      const long double inertia = 0.4L * mi * r[i] * r[i];
      for (int k = 0; k < 3; ++k) t.l[k] += inertia * w[i][k];
    }
  }
  return t;
}

long double norm3(const long double* a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }
long double diff3(const long double* a, const long double* b) {
  const long double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  return norm3(d);
}

class Pipeline : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ic::SphImpact parameters;
    parameters.n = 40000;
    impact_ = new ic::SphImpactState(ic::sph_impact(parameters, 11));
    PipelineParams params;
    params.n_out = 5000;
    params.remap.interpolation = VelocityInterpolation::linear;
    params.remap.spin = SpinEstimate::curl;  // spins enter the angular momentum check
    result_ = new PipelineResult(run_pipeline(impact_->state, params));
    const PipelineReport& r = result_->report;
    std::printf("[pipeline] ejecta sph %zu, merges %zu, absorbed %zu\n", r.n_ejecta_sph, r.n_merges, r.n_absorbed);
    std::printf("[pipeline] n_sph %zu -> n_core %zu + n_ejecta %zu = %zu; overlaps %zu, min gap %.3g m; "
                "dM %.2g dP %.2g dL %.2g; ks %.4f (core %.4f); %.1f s\n",
                r.n_sph, r.n_core, r.n_ejecta, r.n_out, r.n_overlaps, r.min_gap, r.mass_rel_error,
                r.momentum_rel_error, r.angular_momentum_rel_error, r.ks_speed, r.ks_speed_core, r.total_s);
  }
  static void TearDownTestSuite() {
    delete result_;
    delete impact_;
  }
  static ic::SphImpactState* impact_;
  static PipelineResult* result_;
};
ic::SphImpactState* Pipeline::impact_ = nullptr;
PipelineResult* Pipeline::result_ = nullptr;

TEST_F(Pipeline, SplitMatchesTheSyntheticCoreAndCountsAddUp) {
  const PipelineReport& r = result_->report;
  const auto& p = result_->particles;
  EXPECT_EQ(r.n_sph, impact_->state.size());
  EXPECT_EQ(r.n_core_sph + r.n_ejecta_sph, r.n_sph);
  // Every synthetic ejecta particle is >= ~2.5 d from the core, beyond the 1.5 d linking length, and the
  // split keeps only particles connected to the core: the split is the synthetic one.
  EXPECT_EQ(r.n_core_sph, impact_->n_core);
  EXPECT_EQ(r.n_ejecta_sph, impact_->n_ejecta);
  EXPECT_EQ(r.n_out, p.size());
  EXPECT_EQ(r.n_core + r.n_ejecta, r.n_out);
  // Each merge or absorption removes exactly one ejecta sphere.
  EXPECT_EQ(r.n_ejecta_sph - r.n_ejecta, r.n_merges + r.n_absorbed);
  // n_out = 5000 asks for n_core = 5000 - (ejecta spheres after their mutual merges, which are the
  // survivors plus the ones absorbed later), which the carve reaches within 1 %.
  const double wanted = 5000.0 - static_cast<double>(r.n_ejecta + r.n_absorbed);
  EXPECT_NEAR(static_cast<double>(r.n_core), wanted, 0.01 * wanted);
  EXPECT_LE(r.n_out, 5000u + static_cast<std::size_t>(0.01 * wanted));
  std::vector<std::uint64_t> ids = p.id;
  std::sort(ids.begin(), ids.end());
  for (std::size_t i = 0; i < ids.size(); ++i) ASSERT_EQ(ids[i], i);
  ASSERT_TRUE(p.has(particles::Field::spin));
}

TEST_F(Pipeline, NoTwoSpheresOverlapByBruteForce) {
  const auto& p = result_->particles;
  std::size_t overlaps = 0;
  double min_gap = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double gap = (p.position[i] - p.position[j]).norm() - (p.radius[i] + p.radius[j]);
      min_gap = std::min(min_gap, gap);
      overlaps += gap < 0.0;
    }
  EXPECT_EQ(overlaps, 0u);
  EXPECT_EQ(result_->report.n_overlaps, 0u);
  EXPECT_GE(min_gap, 0.0);
  EXPECT_DOUBLE_EQ(result_->report.min_gap, min_gap);
}

TEST_F(Pipeline, MassMomentumAndAngularMomentumOfTheInputAreKept) {
  const auto& s = impact_->state;
  const auto& p = result_->particles;
  const LongTotals in = long_totals(s.position, s.velocity, s.mass, {}, {});
  const LongTotals out = long_totals(p.position, p.velocity, p.mass, p.radius, p.spin);
  EXPECT_LT(std::abs(out.mass - in.mass) / in.mass, 1e-12L);
  ASSERT_GT(norm3(in.p), 0.0L);
  ASSERT_GT(norm3(in.l), 0.0L);
  EXPECT_LT(diff3(out.p, in.p) / norm3(in.p), 1e-10L);
  EXPECT_LT(diff3(out.l, in.l) / norm3(in.l), 1e-10L);
  // Spins were set (curl of a rotating field), so the check above is not trivially orbital only.
  double max_spin = 0.0;
  for (const Vec3& w : p.spin) max_spin = std::max(max_spin, w.norm());
  EXPECT_GT(max_spin, 0.0);
  EXPECT_LT(result_->report.mass_rel_error, 1e-12);
  EXPECT_LT(result_->report.momentum_rel_error, 1e-10);
  EXPECT_LT(result_->report.angular_momentum_rel_error, 1e-10);
}

TEST_F(Pipeline, SpeedDistributionIsReproduced) {
  const PipelineReport& r = result_->report;
  // The remapped core against the SPH core: the seed's claim.
  EXPECT_LE(r.ks_speed_core, 0.05);
  // All particles: ejecta spheres that kept their SPH particle's mass and position are in both samples
  // unchanged, so (triangle inequality on the mass-weighted CDFs)
  //   M D_all <= M_core D_core + (mass of ejecta SPH particles that merged) + (mass of core spheres that
  //   absorbed ejecta).
  // The synthetic ejecta are >= 1.3 d apart and their spheres 1.24 d across, so few merge (the printed
  // values), and D_all stays near M_core D_core / M.
  const auto& s = impact_->state;
  const auto& p = result_->particles;
  std::map<std::array<double, 4>, double> ejecta_sph;  // (x, y, z, m) of the input
  double total = 0.0, core_sph = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    total += s.mass[i];
    if (i < impact_->n_core) core_sph += s.mass[i];  // the split gives exactly the synthetic core (tested above)
    else ejecta_sph[{s.position[i].x(), s.position[i].y(), s.position[i].z(), s.mass[i]}] = s.mass[i];
  }
  double unchanged = 0.0, ejecta_total = total - core_sph, hosts = 0.0;
  for (std::size_t i = r.n_core; i < p.size(); ++i)
    if (ejecta_sph.count({p.position[i].x(), p.position[i].y(), p.position[i].z(), p.mass[i]})) unchanged += p.mass[i];
  const double m0 = *std::min_element(p.mass.begin(), p.mass.begin() + static_cast<std::ptrdiff_t>(r.n_core));
  for (std::size_t i = 0; i < r.n_core; ++i)
    if (p.mass[i] > m0 * (1.0 + 1e-6)) hosts += p.mass[i];  // hcp: equal masses (to ~1e-9) unless a guest was absorbed
  const double bound = (core_sph * r.ks_speed_core + (ejecta_total - unchanged) + hosts) / total;
  std::printf("[pipeline] ks_speed %.4f <= bound %.4f (core %.4f, merged ejecta mass %.4f, hosts %.2g)\n",
              r.ks_speed, bound, r.ks_speed_core, (ejecta_total - unchanged) / total, hosts / total);
  EXPECT_LE(r.ks_speed, bound + 1e-12);
  EXPECT_GT(r.ks_speed, 0.0);
  EXPECT_LE(r.ks_speed, 0.05);
}

TEST_F(Pipeline, CoreSpheresSitInTheSyntheticCoreShape) {
  // The analytic surface of the synthetic core: carved centres lie inside it, give or take the SPH
  // surface layer (the alpha wrap sits about half an SPH spacing outside the outermost particles).
  const auto& p = result_->particles;
  const double d = impact_->spacing;
  std::size_t outside = 0;
  for (std::size_t i = 0; i < result_->report.n_core; ++i)
    outside += impact_->shape.level(p.position[i]) > 1.0 * d;
  EXPECT_EQ(outside, 0u);
}

// No runaway merging: the synthetic ejecta keep >= 1.3 d apart (as SPH particles do) and become spheres of
// radius 0.62 d at the material density (the default ejecta density), so no chain of overlaps runs through
// a stream into one body. Before both fixes one body held ~10 % of the mass. The heaviest sphere may be
// a core sphere that absorbed a few ejecta; each core sphere holds ~1 / n_core of the core.
TEST_F(Pipeline, NoSphereHoldsAPercentOfTheMass) {
  const auto& p = result_->particles;
  double total = 0.0, largest = 0.0;
  for (double m : p.mass) total += m, largest = std::max(largest, m);
  EXPECT_LT(largest, 0.01 * total);
}

// The default ejecta density is the SPH core's median density: every ejecta sphere that kept its SPH
// particle's mass has radius (3 m / (4 pi rho0))^(1/3), whatever its own (thinned) SPH density.
TEST_F(Pipeline, EjectaSpheresAreAtTheMaterialDensity) {
  const auto& s = impact_->state;
  const auto& p = result_->particles;
  std::vector<double> core_density(s.density.begin(), s.density.begin() + static_cast<std::ptrdiff_t>(impact_->n_core));
  std::nth_element(core_density.begin(), core_density.begin() + core_density.size() / 2, core_density.end());
  const double rho0 = core_density[core_density.size() / 2];
  ASSERT_GT(result_->report.n_ejecta, 0u);
  for (std::size_t i = result_->report.n_core; i < p.size(); ++i) {
    const double rho = p.mass[i] / (4.0 / 3.0 * std::acos(-1.0) * std::pow(p.radius[i], 3));
    ASSERT_NEAR(rho / rho0, 1.0, 1e-12) << i;
  }
}

TEST(PipelineParamsTest, NOutNotAboveTheEjectaIsAConfigError) {
  ic::SphImpact parameters;
  parameters.n = 2000;
  const auto impact = ic::sph_impact(parameters, 3);
  PipelineParams params;
  params.n_out = 1;  // not more than the ejecta spheres, whatever their merges
  EXPECT_THROW((void)run_pipeline(impact.state, params), ConfigError);
}

TEST(CountOverlaps, AgreesWithKnownPairs) {
  // Three unit spheres on a line at 0, 1.5, 4: one overlap (gap -0.5), smallest gap -0.5.
  const std::vector<Vec3> x = {Vec3(0, 0, 0), Vec3(1.5, 0, 0), Vec3(4, 0, 0)};
  const std::vector<double> r = {1, 1, 1};
  const OverlapCount c = count_overlaps(x, r);
  EXPECT_EQ(c.n_overlaps, 1u);
  EXPECT_DOUBLE_EQ(c.min_gap, -0.5);
  const std::vector<Vec3> apart = {Vec3(0, 0, 0), Vec3(2, 0, 0)};  // touching is not an overlap
  EXPECT_EQ(count_overlaps(apart, std::vector<double>{1, 1}).n_overlaps, 0u);
}

}  // namespace
}  // namespace gravel::handoff
