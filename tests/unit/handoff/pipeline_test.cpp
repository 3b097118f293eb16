// handoff: the whole pipeline, measured as a scientist would, from the particles alone
// (tests/support/handoff_checks.hpp): every ledger about the centre of mass and per material, the speed
// distributions per material, densities, overlaps, and the mass of every SPH group.
#include "gravel/handoff/pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "gravel/core/error.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/ic/sph_impact.hpp"
#include "handoff_checks.hpp"

namespace gravel::handoff {
namespace {

using testing_util::HandoffFigures;
using testing_util::measure_handoff;

void print(const char* tag, const PipelineReport& r, const HandoffFigures& f) {
  std::printf(
      "[%s] %zu SPH -> %zu (core %zu, %zu in %zu fragments, spray %zu from %zu SPH, thinned %zu, merged "
      "%zu, pushed %zu, shrunk %zu); dM %.1e, dM_mat %.1e, COM %.1e, dP %.1e, dL_com %.1e; KS %.4f "
      "(worst material %.4f); densest %.2f; heaviest sphere %.2e; overlaps %zu; spectrum %.1e; %.1f s\n",
      tag, r.n_sph, r.n_out, r.n_core, r.n_fragment, r.n_fragments, r.n_spray, r.n_spray_sph, r.n_thinned,
      r.n_merges, r.n_pushed, r.n_shrunk, f.mass_rel_error, f.max_material_mass_rel_error, f.com_shift,
      f.momentum_rel_error, f.angular_momentum_com_rel_error, f.ks_speed, f.max_material_ks,
      f.max_density_ratio, f.heaviest_sphere_fraction, f.n_overlaps, f.spectrum_top10_rel_error, r.total_s);
  for (const std::string& note : r.notes) std::printf("[%s]   note: %s\n", tag, note.c_str());
}

/// The acceptance numbers of the handoff (docs/handoff.md, Acceptance).
void expect_acceptance(const HandoffFigures& f, bool check_density = true) {
  constexpr double ks_limit = 0.05;
  EXPECT_LE(f.mass_rel_error, 1e-10);
  EXPECT_LE(f.max_material_mass_rel_error, 1e-10);
  EXPECT_LE(f.com_shift, 1e-10);
  EXPECT_LE(f.momentum_rel_error, 1e-10);
  EXPECT_LE(f.angular_momentum_com_rel_error, 1e-10);
  EXPECT_LE(f.ks_speed, ks_limit);
  EXPECT_LE(f.max_material_ks, ks_limit);
  if (check_density) {
    EXPECT_LE(f.max_density_ratio, 3.0);
  }
  EXPECT_EQ(f.n_overlaps, 0u);
  EXPECT_LE(f.spectrum_top10_rel_error, 0.05);
  EXPECT_LE(f.fragments_mass_rel_error, 0.02);
}

/// The split's linking length of the defaults: 1.5 times the median (m / rho)^(1/3).
double default_link(const particles::SphState& s) {
  return 1.5 * median_spacing(s);
}

class SparsePipeline : public ::testing::Test {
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
    figures_ = measure_handoff(impact_->state, result_->particles, default_link(impact_->state));
    print("sparse 4e4 -> 5e3", result_->report, figures_);
  }
  static void TearDownTestSuite() {
    delete result_;
    delete impact_;
  }
  static ic::SphImpactState* impact_;
  static PipelineResult* result_;
  static HandoffFigures figures_;
};
ic::SphImpactState* SparsePipeline::impact_ = nullptr;
PipelineResult* SparsePipeline::result_ = nullptr;
HandoffFigures SparsePipeline::figures_;

TEST_F(SparsePipeline, CountsAddUpAndIdsAreDense) {
  const PipelineReport& r = result_->report;
  const auto& p = result_->particles;
  // Every synthetic ejecta particle is >= ~2.5 d from the core, beyond the 1.5 d linking length.
  EXPECT_EQ(r.n_core_sph, impact_->n_core);
  EXPECT_EQ(r.n_ejecta_sph, impact_->n_ejecta);
  EXPECT_EQ(r.n_core + r.n_fragment + r.n_spray, r.n_out);
  EXPECT_EQ(r.n_out, p.size());
  EXPECT_NEAR(static_cast<double>(r.n_out), 5000.0, 0.01 * 5000.0);
  std::vector<std::uint64_t> ids = p.id;
  std::sort(ids.begin(), ids.end());
  for (std::size_t i = 0; i < ids.size(); ++i) ASSERT_EQ(ids[i], i);
  ASSERT_TRUE(p.has(particles::Field::spin));
  ASSERT_TRUE(p.has(particles::Field::color));
  ASSERT_TRUE(p.has(particles::Field::origin));
  for (std::size_t i = 0; i < r.n_core; ++i) ASSERT_EQ(p.origin[i], 0u) << i;  // the core's first row is 0
}

TEST_F(SparsePipeline, NoTwoSpheresOverlapByBruteForce) {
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
  EXPECT_DOUBLE_EQ(result_->report.min_gap, min_gap);
}

TEST_F(SparsePipeline, MeetsTheAcceptanceNumbers) {
  // Not the densities: 70 % of this generator's impactor material are isolated jet particles, whose SPH
  // density is a tenth of the solid's, so that material's median is no reference (the spray's spheres are
  // at the solid's density, 2700 kg/m^3).
  expect_acceptance(figures_, false);
  // Spins were set (curl of a rotating field), so the angular momentum check is not orbital only.
  double max_spin = 0.0;
  for (const Vec3& w : result_->particles.spin) max_spin = std::max(max_spin, w.norm());
  EXPECT_GT(max_spin, 0.0);
}

TEST_F(SparsePipeline, ReportAgreesWithTheIndependentFigures) {
  const PipelineReport& r = result_->report;
  EXPECT_NEAR(r.ks_speed, figures_.ks_speed, 1e-12);
  EXPECT_NEAR(r.max_density_ratio, figures_.max_density_ratio, 1e-9 * figures_.max_density_ratio);
  EXPECT_LE(r.angular_momentum_com_rel_error, 1e-10);
  EXPECT_LE(r.com_shift, 1e-10);
  EXPECT_LE(r.material_mass_rel_error, 1e-10);
  ASSERT_EQ(r.materials.size(), 2u);  // target and impactor
}

TEST_F(SparsePipeline, CoreSpheresSitInTheSyntheticCoreShape) {
  // The analytic surface of the synthetic core: carved centres lie inside it, give or take the SPH
  // surface layer (the alpha wrap sits about half an SPH spacing outside the outermost particles).
  const auto& p = result_->particles;
  const double d = impact_->spacing;
  std::size_t outside = 0;
  for (std::size_t i = 0; i < result_->report.n_core; ++i)
    outside += impact_->shape.level(p.position[i]) > 1.0 * d;
  EXPECT_EQ(outside, 0u);
}

TEST(PipelineParamsTest, NOutTooSmallForTheSprayIsAConfigError) {
  ic::SphImpact parameters;
  parameters.n = 2000;
  const auto impact = ic::sph_impact(parameters, 3);
  PipelineParams params;
  params.n_out = 1;
  params.thin = SprayThinning::never;
  EXPECT_THROW((void)run_pipeline(impact.state, params), ConfigError);
}

/// A ball of SPH particles on a jittered cubic lattice (spacing d, density rho) about `centre`, moving at
/// `velocity` plus a rotation `spin` about its centre; material `material`.
void add_ball(particles::SphState& s, const Vec3& centre, double radius, double d, double rho,
              std::int32_t material, const Vec3& velocity, const Vec3& spin, Rng& rng) {
  const int m = static_cast<int>(radius / d) + 1;
  for (int i = -m; i <= m; ++i)
    for (int j = -m; j <= m; ++j)
      for (int k = -m; k <= m; ++k) {
        const Vec3 r =
            d * Vec3(i, j, k) + 0.1 * d * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
        if (r.norm() > radius) continue;
        s.position.push_back(centre + r);
        s.velocity.push_back(velocity + spin.cross(r));
        s.mass.push_back(rho * d * d * d * rng.uniform(0.9, 1.1));
        s.density.push_back(rho);
        s.smoothing_length.push_back(1.5 * d);
        s.material.push_back(material);
      }
}

/// The case that broke the handoff on real end states: an unbound sheet at material density lying on the
/// core (so every sphere at material density overlaps its neighbours), a bound clump just beyond the
/// linking length, two materials of different density. Before fragments were resampled, the sheet's
/// spheres merged one by one into a body that touched the core and was poured into one core sphere: that
/// sphere held a fifth of the mass at hundreds of times the SPH density, and the angular momentum about
/// the centre of mass was off by tens of per cent.
TEST(Pipeline, SheetOnTheCoreIsResampledNotPouredIntoOneSphere) {
  particles::SphState s;
  Rng rng(5);
  const double d = 100.0, rho = 2700.0, R = 20 * d;
  const Vec3 spin(0, 3e-4, 4e-4);  // 1 m/s at the surface; the escape speed is 2.4 m/s
  add_ball(s, Vec3::Zero(), R, d, rho, 0, Vec3::Zero(), spin, rng);
  add_ball(s, Vec3::Zero(), 0.4 * R, 0.7 * d, 7800.0, 1, Vec3::Zero(), spin, rng);  // an iron heart
  // The iron heart replaces the basalt there: drop the basalt particles inside it.
  {
    particles::SphState kept;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (s.material[i] == 0 && s.position[i].norm() < 0.4 * R + 0.5 * d) continue;
      kept.position.push_back(s.position[i]);
      kept.velocity.push_back(s.velocity[i]);
      kept.mass.push_back(s.mass[i]);
      kept.density.push_back(s.density[i]);
      kept.smoothing_length.push_back(s.smoothing_length[i]);
      kept.material.push_back(s.material[i]);
    }
    s = kept;
  }
  // The sheet: three layers at spacing d, from 0.7 d above the core's surface outwards, far above escape.
  const std::size_t sheet_first = s.size();
  for (int i = -12; i <= 12; ++i)
    for (int j = -12; j <= 12; ++j)
      for (int layer = 0; layer < 3; ++layer) {
        const Vec3 x(i * d, j * d, R + (0.7 + layer) * d);
        s.position.push_back(x);
        s.velocity.push_back(Vec3(0, 0, 50.0 + 0.02 * (x.z() - R)));
        s.mass.push_back(rho * d * d * d);
        s.density.push_back(rho);
        s.smoothing_length.push_back(1.5 * d);
        s.material.push_back(0);
      }
  const std::size_t n_sheet = s.size() - sheet_first;
  // A bound clump 2.2 d beyond the core's surface on the other side.
  add_ball(s, Vec3(-(R + 2.2 * d + 5 * d), 0, 0), 5 * d, d, rho, 0, Vec3(0, 0.3, 0), Vec3::Zero(), rng);
  PipelineParams params;
  params.n_out = 20000;
  const PipelineResult result = run_pipeline(s, params);
  const HandoffFigures f = measure_handoff(s, result.particles, default_link(s));
  print("sheet on the core", result.report, f);
  EXPECT_EQ(result.report.n_fragments, 2u);  // the sheet and the clump
  EXPECT_LT(f.heaviest_sphere_fraction, 1e-3);
  EXPECT_GE(result.report.n_fragment_sph, n_sheet);
  expect_acceptance(f);
}

/// The coherent synthetic end states (ic::sph_impact, coherent style): sheets at material density rising
/// from the core, bound clumps touching and nearly touching it, small coherent groups, sparse spray, three
/// materials of different density, unequal masses, a compressed and damaged core. Before fragments were
/// resampled, the sheets' spheres merged into bodies of 8 % of the mass each, and at 4e5 particles one was
/// poured into a core sphere then 2,500 times denser than the median SPH particle, with the angular
/// momentum about the centre of mass off by 6 %.
struct Coherent {
  ic::SphImpactState impact;
  PipelineResult result;
  HandoffFigures figures;
};

/// The coherent end state of n particles (computed once per n and seed: the tests share them).
const ic::SphImpactState& coherent_state(std::uint64_t n, std::uint64_t seed) {
  static std::map<std::pair<std::uint64_t, std::uint64_t>, ic::SphImpactState> states;
  auto it = states.find({n, seed});
  if (it == states.end()) {
    ic::SphImpact parameters;
    parameters.n = n;
    parameters.style = ic::SphImpactStyle::coherent;
    it = states.emplace(std::make_pair(n, seed), ic::sph_impact(parameters, seed)).first;
  }
  return it->second;
}

Coherent coherent_handoff(std::uint64_t n, std::int64_t n_out, std::uint64_t seed, const char* tag,
                          SprayThinning thin = SprayThinning::automatic) {
  Coherent c{coherent_state(n, seed), {}, {}};
  PipelineParams params;
  params.n_out = n_out;
  params.thin = thin;
  c.result = run_pipeline(c.impact.state, params);
  c.figures = measure_handoff(c.impact.state, c.result.particles, default_link(c.impact.state));
  print(tag, c.result.report, c.figures);
  return c;
}

/// Every row's mass is in the output, attributed to the group it was in: the sheets, which a
/// friends-of-friends links to the core but which are unbound, are fragments of their own, each output
/// with its SPH mass.
void expect_sheets_resampled(const Coherent& c) {
  const auto& p = c.result.particles;
  for (const ic::SphComponent& k : c.impact.components) {
    if (k.kind != ic::SphComponent::Kind::sheet) continue;
    double sph = 0.0, out = 0.0;
    for (std::size_t i = k.first; i < k.first + k.count; ++i) sph += c.impact.state.mass[i];
    // The output spheres whose origin row lies in the sheet.
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.origin[i] >= k.first && p.origin[i] < k.first + k.count) out += p.mass[i];
    EXPECT_NEAR(out / sph, 1.0, 1e-9) << "sheet at row " << k.first;
  }
}

TEST(CoherentPipeline, FiftyThousandSphParticlesToFiftyThousandSpheres) {
  const Coherent c = coherent_handoff(50000, 50000, 1, "coherent 5e4 -> 5e4");
  expect_acceptance(c.figures);
  expect_sheets_resampled(c);
  EXPECT_LT(c.figures.heaviest_sphere_fraction, 1e-3);
  EXPECT_GE(c.result.report.n_fragments, 4u);  // three sheets, the near and the far clump, groups
  EXPECT_NEAR(static_cast<double>(c.result.report.n_out), 50000.0, 0.01 * 50000.0);
}

TEST(CoherentPipeline, FourHundredThousandSphParticlesToFiftyThousandSpheres) {
  const Coherent c = coherent_handoff(400000, 50000, 2, "coherent 4e5 -> 5e4");
  expect_acceptance(c.figures);
  expect_sheets_resampled(c);
  EXPECT_LT(c.figures.heaviest_sphere_fraction, 1e-3);
  EXPECT_GT(c.result.report.n_thinned, 0u);  // the spray thinned to the resampled spheres' mass
  EXPECT_NEAR(static_cast<double>(c.result.report.n_out), 50000.0, 0.01 * 50000.0);
}

TEST(CoherentPipeline, NOutBelowTheSprayCountIsMetByThinning) {
  // About 20,900 spray particles (the sparse spray, and groups that carve too few spheres at this
  // resolution) and n_out 20,000: only thinning within the groups can fit them.
  const Coherent c = coherent_handoff(400000, 20000, 2, "coherent 4e5 -> 2e4");
  ASSERT_LT(20000u, c.result.report.n_spray_sph);
  EXPECT_GT(c.result.report.n_thinned, 0u);
  expect_acceptance(c.figures);
  expect_sheets_resampled(c);
  EXPECT_NEAR(static_cast<double>(c.result.report.n_out), 20000.0, 0.01 * 20000.0);
  // Never thinning, the same n_out is refused in one sentence naming the key.
  PipelineParams params;
  params.n_out = 20000;
  params.thin = SprayThinning::never;
  try {
    (void)run_pipeline(c.impact.state, params);
    ADD_FAILURE() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("handoff.spray.thin"), std::string::npos) << e.what();
  }
}

TEST(CoherentPipeline, SettledCoreOfFiveThousandSpheres) {
  // kind = "settled": the core and every fragment carved from one ball settled under its own gravity
  // (fragments wider than the ball from a random packing), 5,000 core spheres.
  PipelineParams params;
  params.n_core = 5000;
  params.aggregate.kind = AggregateKind::settled;
  const ic::SphImpactState& impact = coherent_state(50000, 1);
  const PipelineResult result = run_pipeline(impact.state, params);
  const HandoffFigures f = measure_handoff(impact.state, result.particles, default_link(impact.state));
  print("coherent 5e4, settled n_core 5e3", result.report, f);
  expect_acceptance(f);
  EXPECT_NEAR(static_cast<double>(result.report.n_core), 5000.0, 0.01 * 5000.0);
  // A settled frictional packing (PHYSICS.md §7.1: 0.55-0.64; ours settles at 0.64), not a lattice.
  EXPECT_GT(result.report.packing_fraction, 0.60);
  EXPECT_LT(result.report.packing_fraction, 0.66);
}

TEST(Pipeline, AGroupThatCannotBeShapedIsSprayAndNoted) {
  // A core, and far from it a flat square of 16 particles at material density: a group of more than
  // min_fragment_sph particles whose points all lie in one plane, so no alpha shape.
  particles::SphState s;
  Rng rng(9);
  const double d = 100.0;
  add_ball(s, Vec3::Zero(), 12 * d, d, 2700.0, 0, Vec3::Zero(), Vec3(0, 0, 1e-4), rng);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      s.position.push_back(Vec3(40 * d + i * d, j * d, 0.0));
      s.velocity.push_back(Vec3(20.0, 0, 0));
      s.mass.push_back(2700.0 * d * d * d);
      s.density.push_back(2700.0);
      s.smoothing_length.push_back(1.5 * d);
      s.material.push_back(0);
    }
  PipelineParams params;
  params.n_out = 8000;
  const PipelineResult result = run_pipeline(s, params);
  const HandoffFigures f = measure_handoff(s, result.particles, default_link(s));
  print("flat group", result.report, f);
  EXPECT_EQ(result.report.n_fragments, 0u);
  EXPECT_EQ(result.report.n_spray_sph, 16u);
  ASSERT_EQ(result.report.notes.size(), 1u);
  EXPECT_NE(result.report.notes[0].find("cannot be shaped"), std::string::npos) << result.report.notes[0];
  expect_acceptance(f);
}

TEST(Pipeline, AMaterialIdOutOfRangeIsRefusedNamingTheParticle) {
  ic::SphImpact parameters;
  parameters.n = 2000;
  auto impact = ic::sph_impact(parameters, 3);
  impact.state.material[17] = -2;
  PipelineParams params;
  params.n_out = 500;
  try {
    (void)run_pipeline(impact.state, params);
    ADD_FAILURE() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("SPH particle 17"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gravel::handoff
