// handoff: the momentum remap on an SPH ball in rigid rotation plus translation (a linear velocity field):
// nearest = the brute-force nearest SPH particle, Shepard exact for a uniform field and a convex average
// otherwise, the linearly corrected interpolant and the curl spins exact for any linear field, and the
// momentum and angular momentum of the SPH core reproduced to round-off after the corrections.
#include "gravel/handoff/remap.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>
#include <vector>

#include "gravel/core/error.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/core/timer.hpp"

namespace gravel::handoff {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDensity = 2700.0;

/// A linear velocity field v(x) = V + A (x - X0).
struct LinearField {
  Vec3 translation = Vec3::Zero();
  Mat3 gradient = Mat3::Zero();
  Vec3 origin = Vec3::Zero();
  [[nodiscard]] Vec3 operator()(const Vec3& x) const { return translation + gradient * (x - origin); }
};

Mat3 cross_matrix(const Vec3& w) {
  Mat3 m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

const Vec3 kOmega = (2.0 * kPi / (5.0 * 3600.0)) * Vec3(0.3, -0.5, 0.8).normalized();  // rad/s

LinearField rigid() {
  return {Vec3(3.0, -2.0, 1.5), cross_matrix(kOmega), Vec3(120.0, -40.0, 75.0)};
}

/// A jittered simple-cubic ball of radius `radius` spacings (spacing d), centred off the origin, moving
/// with `field`; h = 1.5 d, masses rho d^3 (1 + 10 % noise) so the centre of mass is not the lattice centre.
particles::SphState sph_ball(double radius, double d, const LinearField& field, std::uint64_t seed) {
  particles::SphState s;
  Rng rng(seed);
  const Vec3 centre(5e3, -3e3, 2e3);
  const int n = static_cast<int>(std::ceil(radius));
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k) {
        if (i * i + j * j + k * k > radius * radius) continue;
        const Vec3 jitter(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
        const Vec3 x = centre + d * (Vec3(i, j, k) + jitter);
        s.position.push_back(x);
        s.velocity.push_back(field(x));
        s.mass.push_back(kDensity * d * d * d * rng.uniform(0.9, 1.1));
        s.density.push_back(kDensity);
        s.smoothing_length.push_back(1.5 * d);
        s.material.push_back(0);
      }
  return s;
}

struct NewSpheres {
  std::vector<Vec3> position;
  std::vector<double> mass, radius;
};

/// n points uniform in the ball of radius r about the SPH ball's centre, masses summing to `total`.
NewSpheres new_spheres(std::size_t n, double r, double total, std::uint64_t seed) {
  NewSpheres p;
  Rng rng(seed);
  const Vec3 centre(5e3, -3e3, 2e3);
  while (p.position.size() < n) {
    const Vec3 u(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    if (u.squaredNorm() > 1.0) continue;
    p.position.push_back(centre + r * u);
    p.mass.push_back(rng.uniform(0.8, 1.2));
  }
  double sum = 0.0;
  for (double m : p.mass) sum += m;
  for (double& m : p.mass) {
    m *= total / sum;
    p.radius.push_back(std::cbrt(3.0 * m / (4.0 * kPi * kDensity)));
  }
  return p;
}

double total_mass(const particles::SphState& s) {
  double m = 0.0;
  for (double x : s.mass) m += x;
  return m;
}

/// Momentum and angular momentum about `about` in long double, independently of the code under test.
struct Exact {
  long double p[3] = {0, 0, 0}, l[3] = {0, 0, 0}, m = 0, mx[3] = {0, 0, 0};
  void add(double mass, const Vec3& x, const Vec3& v, const Vec3& about, double inertia = 0.0,
           const Vec3& spin = Vec3::Zero()) {
    const long double r[3] = {static_cast<long double>(x.x()) - about.x(),
                              static_cast<long double>(x.y()) - about.y(),
                              static_cast<long double>(x.z()) - about.z()};
    m += mass;
    for (int d = 0; d < 3; ++d) {
      p[d] += static_cast<long double>(mass) * v[d];
      mx[d] += static_cast<long double>(mass) * r[d];
    }
    l[0] += mass * (r[1] * v.z() - r[2] * v.y()) + static_cast<long double>(inertia) * spin.x();
    l[1] += mass * (r[2] * v.x() - r[0] * v.z()) + static_cast<long double>(inertia) * spin.y();
    l[2] += mass * (r[0] * v.y() - r[1] * v.x()) + static_cast<long double>(inertia) * spin.z();
  }
};
double distance(const long double (&a)[3], const long double (&b)[3]) {
  long double s = 0;
  for (int d = 0; d < 3; ++d) s += (a[d] - b[d]) * (a[d] - b[d]);
  return static_cast<double>(std::sqrt(s));
}
double norm(const long double (&a)[3]) {
  long double s = 0;
  for (int d = 0; d < 3; ++d) s += a[d] * a[d];
  return static_cast<double>(std::sqrt(s));
}

constexpr double kD = 500.0;      // m: SPH spacing
constexpr double kRadius = 14.0;  // spacings: ~11 500 SPH particles

TEST(SampleVelocity, NearestIsTheBruteForceNearestParticle) {
  const LinearField field = rigid();
  const particles::SphState sph = sph_ball(kRadius, kD, field, 1);
  const NewSpheres q = new_spheres(500, (kRadius + 0.5) * kD, total_mass(sph), 2);  // some just outside
  RemapParams p;
  p.interpolation = VelocityInterpolation::nearest;
  const FieldSample f = sample_velocity(sph, {}, q.position, p);
  for (std::size_t i = 0; i < q.position.size(); ++i) {
    std::size_t best = 0;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < sph.size(); ++j) {
      const double d2 = (sph.position[j] - q.position[i]).squaredNorm();
      if (d2 < best_d2) best_d2 = d2, best = j;
    }
    ASSERT_EQ(f.velocity[i], sph.velocity[best]) << i;
    // So the error against the rigid field is omega x (x_j - x): at most |omega| times the distance.
    EXPECT_LE((f.velocity[i] - field(q.position[i])).norm(), kOmega.norm() * std::sqrt(best_d2) * (1 + 1e-9));
  }
  EXPECT_TRUE(f.spin.empty());
}

TEST(SampleVelocity, ShepardIsExactForAUniformFieldAndAConvexAverageOtherwise) {
  LinearField uniform;
  uniform.translation = Vec3(3.0, -2.0, 1.5);
  const NewSpheres q = new_spheres(2000, kRadius * kD, 1.0, 3);
  {
    const particles::SphState sph = sph_ball(kRadius, kD, uniform, 1);
    const FieldSample f = sample_velocity(sph, {}, q.position, RemapParams{});
    double worst = 0.0;
    for (std::size_t i = 0; i < q.position.size(); ++i)
      worst = std::max(worst, (f.velocity[i] - uniform.translation).norm() / uniform.translation.norm());
    EXPECT_LT(worst, 4e-15);  // a weighted mean of equal values: a few ulps
  }
  // Rigid rotation: v - v(x) = omega x (x_bar_w - x), x_bar_w a weighted mean of the neighbours with
  // positive weight, which lie inside the kernel support 2 h = 3 d: |error| < |omega| 3 d, less inside.
  const LinearField field = rigid();
  const particles::SphState sph = sph_ball(kRadius, kD, field, 1);
  const FieldSample f = sample_velocity(sph, {}, q.position, RemapParams{});
  double worst = 0.0, rms = 0.0;
  for (std::size_t i = 0; i < q.position.size(); ++i) {
    const double e = (f.velocity[i] - field(q.position[i])).norm() / (kOmega.norm() * kD);
    worst = std::max(worst, e);
    rms += e * e;
  }
  rms = std::sqrt(rms / static_cast<double>(q.position.size()));
  std::printf("[ remap ] Shepard on a rigid rotation: error / (|omega| d) max %.3f rms %.3f\n", worst, rms);
  EXPECT_LT(worst, 3.0);
  EXPECT_GT(worst, 1e-6) << "Shepard is not exact for a rotation: if it were, this test would be wrong";
}

TEST(SampleVelocity, LinearCorrectionAndCurlAreExactForLinearFields) {
  const NewSpheres q = new_spheres(2000, (kRadius + 0.3) * kD, 1.0, 4);  // the surface layer included
  RemapParams p;
  p.interpolation = VelocityInterpolation::linear;
  p.spin = SpinEstimate::curl;
  // A rigid rotation + translation, and a general linear field (shear + expansion + rotation).
  LinearField general = rigid();
  general.gradient << 1e-4, 3e-5, -2e-5, -4e-5, -5e-5, 6e-5, 1e-5, 2e-5, 7e-5;
  for (const LinearField& field : {rigid(), general}) {
    const particles::SphState sph = sph_ball(kRadius, kD, field, 5);
    const FieldSample f = sample_velocity(sph, {}, q.position, p);
    const Mat3& a = field.gradient;
    const Vec3 omega = 0.5 * Vec3(a(2, 1) - a(1, 2), a(0, 2) - a(2, 0), a(1, 0) - a(0, 1));
    const double v_scale = field.translation.norm() + a.norm() * kRadius * kD;
    double worst_v = 0.0, worst_w = 0.0;
    for (std::size_t i = 0; i < q.position.size(); ++i) {
      worst_v = std::max(worst_v, (f.velocity[i] - field(q.position[i])).norm() / v_scale);
      worst_w = std::max(worst_w, (f.spin[i] - omega).norm() / a.norm());
    }
    EXPECT_EQ(f.n_fallback, 0u);
    EXPECT_LT(worst_v, 1e-12);
    EXPECT_LT(worst_w, 1e-12);  // a gradient: round-off of v, differenced over ~2 d
    std::printf("[ remap ] linear field: velocity error %.2e (of |V| + |A| R), spin error %.2e (of |A|)\n",
                worst_v, worst_w);
  }
}

/// Checks P and L of the remapped spheres against the SPH core's, about its centre of mass; returns the
/// independently measured relative errors {P, L}.
std::pair<double, double> expect_conserved(const particles::SphState& sph, const Remapped& r,
                                           const NewSpheres& q, double tolerance) {
  Exact first;
  for (std::size_t i = 0; i < sph.size(); ++i)
    first.add(sph.mass[i], sph.position[i], sph.velocity[i], Vec3::Zero());
  const Vec3 x_cm(static_cast<double>(first.mx[0] / first.m), static_cast<double>(first.mx[1] / first.m),
                  static_cast<double>(first.mx[2] / first.m));
  Exact a, b;
  for (std::size_t i = 0; i < sph.size(); ++i) a.add(sph.mass[i], sph.position[i], sph.velocity[i], x_cm);
  for (std::size_t i = 0; i < r.position.size(); ++i)
    b.add(q.mass[i], r.position[i], r.velocity[i], x_cm, 0.4 * q.mass[i] * q.radius[i] * q.radius[i],
          r.spin[i]);
  const double p_error = distance(a.p, b.p) / norm(a.p), l_error = distance(a.l, b.l) / norm(a.l);
  EXPECT_LT(p_error, tolerance);
  EXPECT_LT(l_error, tolerance);
  EXPECT_LT(static_cast<double>(std::abs(a.m - b.m) / a.m), 1e-14);
  EXPECT_LT(r.report.momentum_error, tolerance);
  EXPECT_LT(r.report.angular_momentum_error, tolerance);
  EXPECT_LT(std::abs(r.report.mass_error), 1e-14);
  return {p_error, l_error};
}

TEST(RemapMomentum, CorrectionsReproduceTheSphMomentaToRoundOff) {
  const LinearField field = rigid();
  const particles::SphState sph = sph_ball(kRadius, kD, field, 6);
  // Off-centre and smaller than the SPH ball, so the translation and both corrections have work to do.
  NewSpheres q = new_spheres(3000, (kRadius - 1.0) * kD, total_mass(sph), 7);
  for (auto& x : q.position) x += Vec3(300.0, -200.0, 100.0);
  for (const auto interpolation :
       {VelocityInterpolation::nearest, VelocityInterpolation::shepard, VelocityInterpolation::linear}) {
    for (const auto spin : {SpinEstimate::none, SpinEstimate::curl}) {
      for (const bool translate : {true, false}) {
        RemapParams p;
        p.interpolation = interpolation;
        p.spin = spin;
        p.translate = translate;
        const Remapped r = remap_momentum(sph, {}, q.position, q.mass, q.radius, p);
        SCOPED_TRACE(::testing::Message() << "interpolation " << int(interpolation) << " spin " << int(spin)
                                          << " translate " << translate);
        expect_conserved(sph, r, q, 1e-12);
        EXPECT_GT(r.report.angular_momentum_error_before, 1e-6) << "the corrections had something to correct";
        if (translate) {
          Exact c;
          for (std::size_t i = 0; i < q.mass.size(); ++i)
            c.add(q.mass[i], r.position[i], Vec3::Zero(), Vec3::Zero());
          Exact s;
          for (std::size_t i = 0; i < sph.size(); ++i)
            s.add(sph.mass[i], sph.position[i], Vec3::Zero(), Vec3::Zero());
          Exact placed;
          for (std::size_t i = 0; i < q.mass.size(); ++i)
            placed.add(q.mass[i], q.position[i], Vec3::Zero(), Vec3::Zero());
          for (int d = 0; d < 3; ++d) {
            EXPECT_NEAR(static_cast<double>(c.mx[d] / c.m), static_cast<double>(s.mx[d] / s.m), 1e-9);
            EXPECT_NEAR(r.report.translation[d], static_cast<double>(s.mx[d] / s.m - placed.mx[d] / placed.m),
                        1e-9);
          }
        } else {
          EXPECT_EQ(r.position, q.position);
        }
        if (spin == SpinEstimate::curl) {  // the remapped spins are the rotation rate (linear field)
          for (std::size_t i = 0; i < r.spin.size(); i += 97)
            EXPECT_LT((r.spin[i] - kOmega).norm(), 1e-12 * kOmega.norm());
        }
      }
    }
  }
}

TEST(RemapMomentum, ACoreSubsetIsUsedAlone) {
  const LinearField field = rigid();
  particles::SphState sph = sph_ball(kRadius, kD, field, 8);
  std::vector<std::uint8_t> core(sph.size(), 1);
  // Ejecta far away and fast: if they leaked into the core's moments, P and L would be far off.
  for (int e = 0; e < 50; ++e) {
    sph.position.push_back(Vec3(1e5 + 10.0 * e, 0.0, 0.0));
    sph.velocity.push_back(Vec3(0.0, 300.0, 0.0));
    sph.mass.push_back(sph.mass[0]);
    sph.density.push_back(kDensity);
    sph.smoothing_length.push_back(1.5 * kD);
    sph.material.push_back(0);
    core.push_back(0);
  }
  particles::SphState core_only = sph;
  core_only.resize(core.size() - 50, false);
  const NewSpheres q = new_spheres(1000, kRadius * kD, total_mass(core_only), 9);
  const Remapped r = remap_momentum(sph, core, q.position, q.mass, q.radius);
  expect_conserved(core_only, r, q, 1e-12);
  EXPECT_LT(r.report.speed_ks, 0.2);
}

TEST(RemapMomentum, FiftyThousandFromFourHundredThousandInWellUnderAFewSeconds) {
  const LinearField field = rigid();
  const double radius = 45.7;  // spacings: (4/3) pi 45.7^3 = 4.0e5 particles
  const particles::SphState sph = sph_ball(radius, kD, field, 10);
  ASSERT_GT(sph.size(), 390000u);
  const NewSpheres q = new_spheres(50000, (radius - 0.5) * kD, total_mass(sph), 11);
  RemapParams p;
  p.spin = SpinEstimate::curl;
  const Stopwatch clock;
  const Remapped r = remap_momentum(sph, {}, q.position, q.mass, q.radius, p);
  const double seconds = clock.seconds();
  std::printf(
      "[ remap ] %zu new from %zu SPH (Shepard k = %d + curl spins): tree %.3f s, sample %.3f s, "
      "corrections %.3f s, total %.3f s; |dP|/P %.1e, |dL|/L %.1e; speeds p50 %.2f / %.2f m/s, KS %.4f\n",
      q.position.size(), sph.size(), p.n_neighbours, r.report.tree_seconds, r.report.sample_seconds,
      r.report.correction_seconds, seconds, r.report.momentum_error, r.report.angular_momentum_error,
      r.report.sph_speeds.median, r.report.new_speeds.median, r.report.speed_ks);
  EXPECT_LT(seconds, 5.0);
  const auto [p_error, l_error] = expect_conserved(sph, r, q, 1e-12);
  std::printf("[ remap ] measured in long double: |dP|/P %.1e, |dL|/L %.1e\n", p_error, l_error);
  // Both sets sample the same rigid rotation over the same ball: the mass-weighted speed CDFs agree.
  EXPECT_LT(r.report.speed_ks, 0.02);
  EXPECT_NEAR(r.report.new_speeds.median, r.report.sph_speeds.median, 0.02 * r.report.sph_speeds.median);
}

TEST(RemapMomentum, RejectsBadInput) {
  const particles::SphState sph = sph_ball(4.0, kD, rigid(), 1);
  const NewSpheres q = new_spheres(10, 3.0 * kD, total_mass(sph), 2);
  RemapParams p;
  p.n_neighbours = 3;
  EXPECT_THROW((void)remap_momentum(sph, {}, q.position, q.mass, q.radius, p), ConfigError);
  EXPECT_THROW((void)remap_momentum(sph, {}, q.position, std::vector<double>(3, 1.0), q.radius),
               std::invalid_argument);
  EXPECT_THROW(
      (void)remap_momentum(sph, std::vector<std::uint8_t>(sph.size(), 0), q.position, q.mass, q.radius),
      std::invalid_argument);
}

}  // namespace
}  // namespace gravel::handoff
