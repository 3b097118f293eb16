// The vectorised pair kernel (pair_kernel.inc, compiled once per instruction set) against the scalar
// reference dem::contact_response, pair by pair: random touching pairs of very different sizes, fresh and
// old histories with springs on both sides of their slip limits, for several laws and dt = 0. The reference
// is called with Geometry and Motion built as evaluate.cpp builds them for a fixed sphere
// (Boundaries::contact), but with a moving partner: the same equations as the kernel's first stage, written
// out independently here. Every quantity is compared relative to its natural scale (the sum of the sizes of
// the terms that make it up), so that a disagreement means different physics, not round-off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <numbers>
#include <string>
#include <type_traits>
#include <vector>

#include "gravel/contact/bodies.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/dem/pair_force.hpp"
#include "pair_kernel.hpp"

// The kernel's body once more, compiled with this file's flags: only for its cos_sin polynomial.
namespace test_copy {
#include "pair_kernel.inc"
}  // namespace test_copy
static_assert(std::is_same_v<decltype(&test_copy::evaluate_pairs), gravel::contact::detail::PairKernel>);
static_assert(std::is_same_v<decltype(&test_copy::sweep_pairs), gravel::contact::detail::PairSweep>);

using namespace gravel;
using contact::BodyState;
using contact::ContactArrays;
using contact::detail::KernelOutput;
using contact::detail::PairKernels;

namespace {

constexpr double kDensity = 2000.0;  // kg/m^3
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// The tolerances the kernel meets: the largest relative errors (printed by the tests) are 2e-14 over all
// ISAs and laws (a Cundall-Strack spring rebuilt from the force, f - c u over k, at dt = 0), most are below
// 5e-15; these leave a margin of 5 for other compilers. libm's cos and sin are within an ulp.
constexpr double kTolerance = 1e-13;
constexpr double kCosSinTolerance = 4e-16;  // absolute, |angle| up to 100 rad

// ---- laws ---------------------------------------------------------------------------------------------

constexpr double kKn = 1e5;  // N/m

/// Turns on the tangential slot: k_t = 2/7 k_n, mu_s = 0.5.
void set_tangential(dem::Law& law, bool cundall_strack, double eps_t = 0.5) {
  const double k_t = 2.0 / 7.0 * kKn;
  law.tangential = true, law.cundall_strack = cundall_strack;
  law.k_t = k_t, law.tangential_damping = dem::dashpot_factor(k_t, eps_t), law.mu_s = 0.5;
}

dem::Law normal_only() {
  dem::Law law;
  law.k_n = kKn, law.normal_damping = dem::dashpot_factor(kKn, 0.5);
  return law;
}

dem::Law all_slots(bool cundall_strack) {
  dem::Law law = normal_only();
  set_tangential(law, cundall_strack);
  law.rolling = true, law.mu_r = 0.1, law.beta_r = 0.5;
  law.twisting = true, law.mu_t = 0.3, law.beta_t = 0.4;
  return law;
}

struct Variant {
  std::string name;
  dem::Law law;
  double dt;
};

constexpr double kDt = 2e-5;  // s

std::vector<Variant> variants() {
  const double dt = kDt;
  std::vector<Variant> v;
  v.push_back({"all slots, pkdgrav slip", all_slots(false), dt});
  v.push_back({"all slots, Cundall-Strack", all_slots(true), dt});
  v.push_back({"normal only", normal_only(), dt});
  dem::Law t = normal_only();
  set_tangential(t, false);
  v.push_back({"tangential, no rolling or twisting", t, dt});
  set_tangential(t, true, 1.0);
  v.push_back({"tangential without dashpot, Cundall-Strack", t, dt});
  set_tangential(t, false, 1.0);
  v.push_back({"tangential without dashpot, pkdgrav slip", t, dt});
  dem::Law c = all_slots(false);
  c.cohesion = true, c.cohesion_c = 1e6, c.beta_c = 0.45;
  v.push_back({"all slots and cohesion", c, dt});
  v.push_back({"all slots, dt = 0", all_slots(false), 0.0});
  dem::Law c0 = all_slots(true);
  c0.cohesion = true, c0.cohesion_c = 1e6, c0.beta_c = 0.5;
  v.push_back({"all slots, Cundall-Strack, cohesion, dt = 0", c0, 0.0});
  return v;
}

// ---- random touching pairs ----------------------------------------------------------------------------

/// Bodies in random order, pairs of them with histories, and the touching list (most pairs, not all).
struct Pairs {
  std::vector<BodyState> bodies;
  ContactArrays pairs;
  std::vector<std::uint32_t> touching;
  std::size_t n_fresh = 0;
};

Vec3 random_unit(Rng& rng) {
  const double z = rng.uniform(-1.0, 1.0), phi = 2.0 * std::numbers::pi * rng.uniform();
  const double s = std::sqrt(1.0 - z * z);
  return Vec3(s * std::cos(phi), s * std::sin(phi), z);
}

Vec3 random_vector(Rng& rng, double size) {
  return Vec3(rng.uniform(-size, size), rng.uniform(-size, size), rng.uniform(-size, size));
}

/// A unit vector perpendicular to n, in a random direction.
Vec3 random_perpendicular(Rng& rng, const Vec3& n) {
  Vec3 t;
  do t = random_unit(rng).cross(n);
  while (t.norm() < 1e-3);
  return t.normalized();
}

/// n_pairs touching pairs. Radii 5..15 mm for a, b up to 100 times larger or smaller; overlaps up to
/// 5 % of the smaller radius; velocities up to 1 m/s, spins up to 1 m/s / R (one pair in ten 1000 times
/// more: the transport angle then spans several quadrants). A quarter of the histories are new; the others
/// have an old normal up to 0.3 rad from the current one (or exactly it) and springs from zero to twice the
/// slip limit of the full law (tangential, rolling and twisting), so that both branches are taken.
Pairs random_pairs(std::size_t n_pairs, std::uint64_t seed, bool grid = true) {
  Rng rng(seed);
  Pairs s;
  s.bodies.resize(2 * n_pairs);
  s.pairs.resize(n_pairs);
  std::vector<std::uint32_t> slot(2 * n_pairs);  // pair k uses bodies slot[2k], slot[2k + 1]
  for (std::uint32_t i = 0; i < slot.size(); ++i) slot[i] = i;
  for (std::size_t i = slot.size() - 1; i > 0; --i)
    std::swap(slot[i], slot[static_cast<std::size_t>(rng.uniform() * static_cast<double>(i + 1))]);

  const dem::Law law = all_slots(false);
  for (std::size_t k = 0; k < n_pairs; ++k) {
    BodyState A, B;
    A.radius = rng.uniform(0.005, 0.015);
    B.radius = A.radius * std::pow(10.0, rng.uniform(-2.0, 2.0));
    if (k % 50 == 0) B.radius = A.radius;  // equal radii: l_a = l_b, no rolling correction
    if (k % 50 == 1) B.radius = 100.0 * A.radius;
    if (k % 50 == 2) B.radius = 0.01 * A.radius;
    const double r_min = std::min(A.radius, B.radius);
    double fraction = rng.uniform(0.0, 0.05);
    if (k % 20 == 3) fraction = 1e-6 * rng.uniform(0.5, 1.0);  // barely touching
    const double overlap = std::max(fraction, 1e-7) * r_min;
    const Vec3 n = random_unit(rng);
    A.position = random_vector(rng, 0.25);
    B.position = A.position + (A.radius + B.radius - overlap) * n;
    if (grid) {
      // Centres on a grid of 2^-24 m within 2 m of each other: the components of x_b - x_a have at most
      // 25 bits, so d^2 is exact with or without fused multiply-adds, and the overlap R_a + R_b - d is the
      // same double in every ISA and in the reference. (Off the grid it differs by a few ulps of d, which
      // is a relative error eps (R_a + R_b) / x of the overlap: large for a barely touching pair.)
      auto snap = [](const Vec3& x) { return Vec3((x / 0x1p-24).array().round() * 0x1p-24); };
      A.position = snap(A.position), B.position = snap(B.position);
      B.radius = (B.position - A.position).norm() - A.radius + overlap;
    }
    A.mass = kDensity * 4.0 / 3.0 * std::numbers::pi * std::pow(A.radius, 3);
    B.mass = kDensity * 4.0 / 3.0 * std::numbers::pi * std::pow(B.radius, 3);
    A.velocity = random_vector(rng, 1.0), B.velocity = random_vector(rng, 1.0);
    const double fast = k % 10 == 4 ? 1000.0 : 1.0;
    A.spin = random_vector(rng, fast / A.radius), B.spin = random_vector(rng, fast / B.radius);
    A.half_spin = A.spin + random_vector(rng, 0.1 * A.spin.norm());
    B.half_spin = B.spin + random_vector(rng, 0.1 * B.spin.norm());
    s.bodies[slot[2 * k]] = A, s.bodies[slot[2 * k + 1]] = B;
    s.pairs.a[k] = slot[2 * k], s.pairs.b[k] = slot[2 * k + 1];

    dem::History h;
    if (rng.uniform() < 0.25) {
      ++s.n_fresh;  // all zero: a contact that begins this step
    } else {
      // The normal computed as the kernel and the reference will (so that "exactly the old one" holds).
      const Vec3 d = B.position - A.position;
      const Vec3 n_now = d / d.norm();
      if (rng.uniform() < 0.1) {
        h.normal_old = n_now;
      } else {
        const double angle = rng.uniform(0.0, 0.3);
        const Vec3 axis = random_perpendicular(rng, n_now);
        h.normal_old = (std::cos(angle) * n_now + std::sin(angle) * axis.cross(n_now)).normalized();
      }
      const double f_n = kKn * overlap;  // |F_N| but for the dashpot
      const double r_star = A.radius * B.radius / (A.radius + B.radius);
      h.shear = rng.uniform(0.0, 2.0) * law.mu_s * f_n / law.k_t * random_perpendicular(rng, h.normal_old);
      const double br = law.beta_r * r_star, k_r = kKn * br * br;
      h.roll = rng.uniform(0.0, 2.0) * law.mu_r * br * f_n / k_r * random_perpendicular(rng, h.normal_old);
      const double bt = law.beta_t * r_star, k_q = 2.0 * law.k_t * bt * bt;
      h.twist = rng.uniform(-2.0, 2.0) * law.mu_t * law.mu_s * bt * f_n / k_q;
      h.age = 1 + static_cast<std::uint32_t>(100.0 * rng.uniform());
    }
    s.pairs.set_history(k, h);
    if (k % 7 != 5) s.touching.push_back(static_cast<std::uint32_t>(k));  // pairs that do not touch: skipped
  }
  return s;
}

// ---- the reference, as evaluate.cpp calls it ----------------------------------------------------------

/// Geometry and motion of the pair (a, b) from a towards b, as Boundaries::contact builds them for a
/// fixed sphere, with b's own velocity and spins.
void geometry_and_motion(const BodyState& A, const BodyState& B, dem::Geometry& g, dem::Motion& m) {
  const Vec3 d = B.position - A.position;
  const double dist = d.norm();
  g.n = d / dist;
  g.overlap = A.radius + B.radius - dist;
  g.lever_i = (A.radius * A.radius - B.radius * B.radius + dist * dist) / (2.0 * dist);
  g.lever_j = dist - g.lever_i;
  g.reduced_radius = A.radius * B.radius / (A.radius + B.radius);
  g.roll_correction = (g.lever_j - g.lever_i) / (2.0 * g.lever_i * g.lever_j);
  m.relative_velocity =
      (B.velocity - g.lever_j * B.spin.cross(g.n)) - (A.velocity + g.lever_i * A.spin.cross(g.n));
  m.spin_i = A.spin, m.spin_j = B.spin;
  m.half_spin_i = A.half_spin, m.half_spin_j = B.half_spin;
  m.reduced_mass = A.mass * B.mass / (A.mass + B.mass);
}

struct Reference {
  dem::Response response;
  dem::History history;
  double dissipated = 0.0, overlap_ratio = 0.0;
};

Reference reference(const dem::Law& law, double dt, const BodyState& A, const BodyState& B, dem::History h) {
  dem::Geometry g;
  dem::Motion m;
  geometry_and_motion(A, B, g, m);
  Reference out;
  dem::with_slots(law, [&](auto t, auto r, auto q, auto c) {
    out.response =
        dem::contact_response<decltype(t)::value, decltype(r)::value, decltype(q)::value, decltype(c)::value>(
            law, g, m, h, dt);
  });
  out.history = h;
  out.dissipated = out.response.dissipated;
  out.overlap_ratio = g.overlap / std::min(A.radius, B.radius);
  return out;
}

/// The natural size of each compared quantity for one pair: the sum of the sizes of its terms, from the
/// pair's inputs (slots that are off contribute nothing, but for the lever arm times the force).
struct Scales {
  double force, torque, shear, roll, twist, energy, dissipated, overlap_ratio;
};

Scales scales(const dem::Law& k, double dt, const BodyState& A, const BodyState& B, const dem::History& h) {
  dem::Geometry g;
  dem::Motion m;
  geometry_and_motion(A, B, g, m);
  // u = (v_b - v_a) - l_b w_b x n - l_a w_a x n: its round-off scales with its terms, which may be far
  // larger than u (fast spins), and so do those of u_n, u_t and everything made from them.
  const double u = (B.velocity - A.velocity).norm() + g.lever_j * B.spin.norm() + g.lever_i * A.spin.norm();
  const double un = u, ut = u, sqrt_mu = std::sqrt(m.reduced_mass);
  const double w_rel = A.spin.norm() + B.spin.norm();
  const double rate = w_rel;
  const double w_roll = w_rel + std::abs(g.roll_correction) * u;
  const double f_c = k.cohesion ? k.cohesion_c * std::pow(2.0 * k.beta_c * g.reduced_radius, 2) : 0.0;
  double force = k.k_n * g.overlap + k.normal_damping * sqrt_mu * std::abs(un) + f_c;
  double energy = 0.5 * k.k_n * g.overlap * g.overlap + f_c * g.overlap + std::abs(h.energy);
  const double shear = h.shear.norm() + dt * ut;
  double moments = 0.0;
  double shear_scale = shear;
  if (k.tangential) {
    const double f_t = k.k_t * shear + k.tangential_damping * sqrt_mu * ut;
    force += f_t;
    if (k.k_t > 0.0) shear_scale += f_t / k.k_t;  // Cundall-Strack sets the spring from the force
    energy += 0.5 * k.k_t * shear_scale * shear_scale;
  }
  const double roll = h.roll.norm() + dt * w_roll;
  if (k.rolling) {
    const double br = k.beta_r * g.reduced_radius;
    moments += k.k_n * br * br * roll + k.normal_damping * sqrt_mu * br * br * w_roll;
    energy += 0.5 * k.k_n * br * br * roll * roll;
  }
  const double twist = std::abs(h.twist) + dt * rate;
  if (k.twisting) {
    const double bt = k.beta_t * g.reduced_radius;
    moments += 2.0 * k.k_t * bt * bt * twist + 2.0 * k.tangential_damping * sqrt_mu * bt * bt * rate;
    energy += k.k_t * bt * bt * twist * twist;
  }
  Scales s;
  s.force = force;
  s.torque = std::max(g.lever_i, g.lever_j) * force + moments;
  s.shear = shear_scale;
  s.roll = roll;
  s.twist = twist;
  s.energy = energy;
  s.dissipated = energy + dt * (force * u + moments * w_rel);
  s.overlap_ratio = (A.radius + B.radius) / std::min(A.radius, B.radius);
  return s;
}

/// Which slip branches the full law takes for this pair (classified here from the law's definition).
struct Branches {
  bool tangential_slip, rolling_slip, twisting_slip;
};

Branches branches(const dem::Law& law, double dt, const BodyState& A, const BodyState& B,
                  const dem::History& h) {
  dem::Geometry g;
  dem::Motion m;
  geometry_and_motion(A, B, g, m);
  const Vec3& n = g.n;
  const Vec3& u = m.relative_velocity;
  const Vec3 ut = u - u.dot(n) * n;
  const double sqrt_mu = std::sqrt(m.reduced_mass);
  const double f_n = std::abs(-law.k_n * g.overlap + law.normal_damping * sqrt_mu * u.dot(n));
  const Vec3 s = dem::transport(h.shear, h.normal_old, n, m.half_spin_i, m.half_spin_j, dt) + dt * ut;
  const Vec3 w_rel = m.spin_j - m.spin_i;
  const double rate = w_rel.dot(n);
  const Vec3 w_roll = w_rel - rate * n + g.roll_correction * n.cross(u);
  const Vec3 theta = dem::transport(h.roll, h.normal_old, n, m.half_spin_i, m.half_spin_j, dt) + dt * w_roll;
  const double br = law.beta_r * g.reduced_radius, bt = law.beta_t * g.reduced_radius;
  return {(law.k_t * s + law.tangential_damping * sqrt_mu * ut).norm() > law.mu_s * f_n,
          law.k_n * br * br * theta.norm() > law.mu_r * br * f_n,
          std::abs(2.0 * law.k_t * bt * bt * (h.twist + dt * rate)) > law.mu_t * law.mu_s * bt * f_n};
}

// ---- running the kernel and comparing -----------------------------------------------------------------

struct Outputs {
  std::vector<double> fx, fy, fz, tax, tay, taz, tbx, tby, tbz, dissipated, stored, overlap_ratio;
  explicit Outputs(std::size_t n) {
    for (auto* v : all()) v->assign(n, kNan);
  }
  std::vector<std::vector<double>*> all() {
    return {&fx, &fy, &fz, &tax, &tay, &taz, &tbx, &tby, &tbz, &dissipated, &stored, &overlap_ratio};
  }
  KernelOutput view() {
    return {fx.data(),  fy.data(),  fz.data(),  tax.data(),        tay.data(),    taz.data(),
            tbx.data(), tby.data(), tbz.data(), dissipated.data(), stored.data(), overlap_ratio.data()};
  }
};

/// The largest relative error of each quantity over the pairs compared.
struct Errors {
  double force = 0, torque_a = 0, torque_b = 0, shear = 0, normal = 0, roll = 0, twist = 0, energy = 0,
         stored = 0, dissipated = 0, overlap_ratio = 0;
  std::size_t compared = 0;

  [[nodiscard]] double worst() const {
    return std::max(
        {force, torque_a, torque_b, shear, normal, roll, twist, energy, stored, dissipated, overlap_ratio});
  }
  void print(const char* isa, const std::string& what) const {
    std::printf(
        "  %-6s %-44s F %.1e  Ta %.1e  Tb %.1e  S %.1e  n %.1e  roll %.1e  twist %.1e  E %.1e  "
        "stored %.1e  diss %.1e  ov %.1e\n",
        isa, what.c_str(), force, torque_a, torque_b, shear, normal, roll, twist, energy, stored, dissipated,
        overlap_ratio);
  }
};

/// |a - b| / scale (0 when equal, whatever the scale), and NaN (which compares false everywhere) as infinity.
double rel(double a, double b, double scale) {
  if (a == b) return 0.0;
  const double e = std::abs(a - b) / scale;
  return std::isnan(e) ? std::numeric_limits<double>::infinity() : e;
}
double rel(const Vec3& a, const Vec3& b, double scale) {
  if (a == b) return 0.0;
  const double e = (a - b).norm() / scale;
  return std::isnan(e) ? std::numeric_limits<double>::infinity() : e;
}

/// Compares the kernel's results for touching positions [begin, end) with the reference, given the
/// histories before the call. Adds to `e`.
void compare(const dem::Law& law, double dt, const Pairs& s, const std::vector<dem::History>& before,
             const ContactArrays& after, Outputs& out, std::size_t begin, std::size_t end, Errors& e) {
  for (std::size_t t = begin; t < end; ++t) {
    const std::uint32_t p = s.touching[t];
    const BodyState& A = s.bodies[s.pairs.a[p]];
    const BodyState& B = s.bodies[s.pairs.b[p]];
    const Reference ref = reference(law, dt, A, B, before[p]);
    const Scales sc = scales(law, dt, A, B, before[p]);
    const dem::History h = after.history(p);
    const auto& r = ref.response;
    e.force = std::max(e.force, rel(Vec3(out.fx[t], out.fy[t], out.fz[t]), r.force, sc.force));
    e.torque_a = std::max(e.torque_a, rel(Vec3(out.tax[t], out.tay[t], out.taz[t]), r.torque_i, sc.torque));
    e.torque_b = std::max(e.torque_b, rel(Vec3(out.tbx[t], out.tby[t], out.tbz[t]), r.torque_j, sc.torque));
    e.shear = std::max(e.shear, rel(h.shear, ref.history.shear, sc.shear));
    e.normal = std::max(e.normal, rel(h.normal_old, ref.history.normal_old, 1.0));
    e.roll = std::max(e.roll, rel(h.roll, ref.history.roll, sc.roll));
    e.twist = std::max(e.twist, rel(h.twist, ref.history.twist, sc.twist));
    // The records keep the springs, not their energy: it follows from them.
    const double held = contact::detail::held_energy(law, h, A.radius, B.radius);
    e.energy = std::max(e.energy, rel(held, ref.history.energy, sc.energy));
    e.stored = std::max(e.stored, rel(out.stored[t], r.stored, sc.energy));
    e.dissipated = std::max(e.dissipated, rel(out.dissipated[t], ref.dissipated, sc.dissipated));
    e.overlap_ratio =
        std::max(e.overlap_ratio, rel(out.overlap_ratio[t], ref.overlap_ratio, sc.overlap_ratio));
    // The age is the pair pass's (it counts touching steps before the law runs): the kernel leaves it.
    EXPECT_EQ(h.age, before[p].age) << "pair " << p;
    ++e.compared;
  }
}

std::vector<dem::History> histories(const ContactArrays& c) {
  std::vector<dem::History> h(c.size());
  for (std::size_t k = 0; k < c.size(); ++k) h[k] = c.history(k);
  return h;
}

bool same_bits(const dem::History& a, const dem::History& b) {
  return a.shear == b.shear && a.normal_old == b.normal_old && a.roll == b.roll && a.twist == b.twist &&
         a.energy == b.energy && a.age == b.age;
}

/// The ISAs this CPU runs, by name.
bool supported(const std::string& isa) {
  __builtin_cpu_init();
  if (isa == "avx512") return __builtin_cpu_supports("avx512f");
  if (isa == "avx2") return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return true;
}

const PairKernels& kernels(const std::string& isa) {
  if (isa == "avx512") return contact::detail::pair_kernels_avx512();
  if (isa == "avx2") return contact::detail::pair_kernels_avx2();
  return contact::detail::pair_kernels_sse2();
}

/// Every law variant on 4000 random pairs, evaluated in uneven chunks as evaluate.cpp does (chunk bounds
/// that are not multiples of any vector width, so the first chunk is the only one that starts at 0).
void check_isa(const std::string& isa) {
  if (!supported(isa)) GTEST_SKIP() << "this CPU does not run " << isa;
  const PairKernels& kernel = kernels(isa);
  EXPECT_EQ(std::string(kernel.isa), isa);
  const std::vector<std::size_t> bounds = {0, 1, 8, 37, 512, 1031, 1032, 2047, 3001};
  for (const Variant& v : variants()) {
    SCOPED_TRACE(isa + ": " + v.name);
    Pairs s = random_pairs(4000, 20240611);
    ASSERT_GT(s.touching.size(), bounds.back());
    const std::vector<dem::History> before = histories(s.pairs);
    Outputs out(s.touching.size());
    const dem::Law& law = v.law;
    std::vector<std::size_t> chunks = bounds;
    chunks.push_back(s.touching.size());
    for (std::size_t c = 0; c + 1 < chunks.size(); ++c)
      kernel.evaluate(law, v.dt, reinterpret_cast<const double*>(s.bodies.data()), s.pairs, s.touching.data(),
                      chunks[c], chunks[c + 1], out.view());
    Errors e;
    compare(v.law, v.dt, s, before, s.pairs, out, 0, s.touching.size(), e);
    e.print(isa.c_str(), v.name);
    EXPECT_EQ(e.compared, s.touching.size());
    EXPECT_LE(e.worst(), kTolerance);
    EXPECT_LE(e.force, kTolerance);
    EXPECT_LE(e.torque_a, kTolerance);
    EXPECT_LE(e.torque_b, kTolerance);
    EXPECT_LE(e.shear, kTolerance);
    EXPECT_LE(e.normal, kTolerance);
    EXPECT_LE(e.roll, kTolerance);
    EXPECT_LE(e.twist, kTolerance);
    EXPECT_LE(e.energy, kTolerance);
    EXPECT_LE(e.stored, kTolerance);
    EXPECT_LE(e.dissipated, kTolerance);
    EXPECT_LE(e.overlap_ratio, kTolerance);
    // Pairs not in the touching list keep their histories, bit for bit.
    std::size_t changed = 0;
    for (std::size_t k = 0; k < s.pairs.size(); ++k)
      if (!std::binary_search(s.touching.begin(), s.touching.end(), static_cast<std::uint32_t>(k)))
        changed += !same_bits(s.pairs.history(k), before[k]);
    EXPECT_EQ(changed, 0u);
  }
}

}  // namespace

// The random pairs really exercise every branch: new and old contacts, stick and slip of each spring.
TEST(PairKernel, RandomPairsTakeEveryBranch) {
  const Pairs s = random_pairs(4000, 20240611);
  const dem::Law law = all_slots(false);
  std::size_t old = 0, slip[3] = {0, 0, 0}, wide = 0;
  for (const std::uint32_t p : s.touching) {
    const dem::History h = s.pairs.history(p);
    if (h.normal_old.squaredNorm() == 0.0) continue;
    ++old;
    const BodyState& A = s.bodies[s.pairs.a[p]];
    const BodyState& B = s.bodies[s.pairs.b[p]];
    const Vec3 n = (B.position - A.position).normalized();
    wide += std::abs(0.5 * kDt * (A.half_spin + B.half_spin).dot((h.normal_old + n).normalized())) >
            std::numbers::pi / 4;
    const Branches b = branches(law, kDt, s.bodies[s.pairs.a[p]], s.bodies[s.pairs.b[p]], h);
    slip[0] += b.tangential_slip, slip[1] += b.rolling_slip, slip[2] += b.twisting_slip;
  }
  std::printf(
      "  %zu touching pairs, %zu new, %zu old; slipping: tangential %zu, rolling %zu, twisting %zu; "
      "transport angle beyond pi/4: %zu\n",
      s.touching.size(), s.n_fresh, old, slip[0], slip[1], slip[2], wide);
  EXPECT_GT(s.n_fresh, s.touching.size() / 8);
  EXPECT_GT(wide, old / 100);  // the polynomial's range reduction is used
  for (const std::size_t n : slip) {
    EXPECT_GT(n, old / 10);      // slipping
    EXPECT_LT(n, old * 9 / 10);  // sticking
  }
}

TEST(PairKernel, Sse2MatchesReference) {
  check_isa("sse2");
}
TEST(PairKernel, Avx2MatchesReference) {
  check_isa("avx2");
}
TEST(PairKernel, Avx512MatchesReference) {
  check_isa("avx512");
}

// A range [begin, end) in the middle of the list: only its pairs and its output positions change, and
// they agree with the reference; the same pairs evaluated as part of the whole list give the same results.
TEST(PairKernel, RangeInTheMiddleTouchesOnlyItself) {
  const dem::Law law = all_slots(true);
  const double dt = kDt;
  for (const std::string isa : {"sse2", "avx2", "avx512"}) {
    if (!supported(isa)) continue;
    SCOPED_TRACE(isa);
    const PairKernels& kernel = kernels(isa);
    const std::pair<std::size_t, std::size_t> ranges[] = {{13, 114}, {3, 4}, {40, 71}, {5, 5}};
    for (const auto& [begin, end] : ranges) {
      Pairs s = random_pairs(200, 99);
      Pairs whole = s;
      const std::vector<dem::History> before = histories(s.pairs);
      Outputs out(s.touching.size()), all(s.touching.size());
      kernel.evaluate(law, dt, reinterpret_cast<const double*>(s.bodies.data()), s.pairs, s.touching.data(),
                      begin, end, out.view());
      kernel.evaluate(law, dt, reinterpret_cast<const double*>(whole.bodies.data()), whole.pairs,
                      whole.touching.data(), 0, whole.touching.size(), all.view());
      Errors e;
      compare(law, dt, s, before, s.pairs, out, begin, end, e);
      Errors same;  // the range against the same pairs in the whole list
      for (std::size_t t = 0; t < s.touching.size(); ++t) {
        const std::uint32_t p = s.touching[t];
        const bool inside = t >= begin && t < end;
        for (std::size_t f = 0; f < out.all().size(); ++f) {
          const std::vector<double>* mine = out.all()[f];
          const std::vector<double>* theirs = all.all()[f];
          if (inside) {
            same.force = std::max(same.force, std::abs((*mine)[t] - (*theirs)[t]) /
                                                  (std::abs((*theirs)[t]) + std::abs((*mine)[t]) + 1e-300));
          } else {
            EXPECT_TRUE(std::isnan((*mine)[t]))
                << "output " << t << " outside [" << begin << ", " << end << ")";
          }
        }
        if (!inside) {
          EXPECT_TRUE(same_bits(s.pairs.history(p), before[p])) << "pair " << p;
        }
      }
      e.print(isa.c_str(), "range [" + std::to_string(begin) + ", " + std::to_string(end) + ")");
      EXPECT_EQ(e.compared, end - begin);
      EXPECT_LE(e.worst(), kTolerance);
      EXPECT_LE(same.force, 1e-14) << "a pair's result depends on where its block starts";
    }
  }
}

// A pair's result has the same bits wherever it falls in a block (first lane, last, or a short block's):
// the same pairs in reverse order, in uneven pieces, give bit-identical forces, torques, energies and
// springs. domain.reproducible relies on it: another rank count lists the pairs in another order.
TEST(PairKernel, APairsBitsDoNotDependOnItsLane) {
  for (const std::string isa : {"sse2", "avx2", "avx512"}) {
    if (!supported(isa)) continue;
    const PairKernels& kernel = kernels(isa);
    for (const Variant& v : variants()) {
      SCOPED_TRACE(isa + ": " + v.name);
      const dem::Law& law = v.law;
      Pairs forward = random_pairs(1000, 4242);
      Pairs backward = forward;
      std::reverse(backward.touching.begin(), backward.touching.end());
      const std::size_t n = forward.touching.size();
      Outputs in_order(n), reversed(n);
      kernel.evaluate(law, v.dt, reinterpret_cast<const double*>(forward.bodies.data()), forward.pairs,
                      forward.touching.data(), 0, n, in_order.view());
      // Pieces of 1, 2, 3, ... pairs: every lane position and many short blocks.
      for (std::size_t begin = 0, size = 1; begin < n; begin += size, ++size)
        kernel.evaluate(law, v.dt, reinterpret_cast<const double*>(backward.bodies.data()), backward.pairs,
                        backward.touching.data(), begin, std::min(n, begin + size), reversed.view());
      std::size_t differ = 0;
      for (std::size_t t = 0; t < n; ++t) {
        const std::size_t u = n - 1 - t;  // the same pair's place in the reversed list
        for (std::size_t f = 0; f < in_order.all().size(); ++f)
          differ += std::memcmp(&(*in_order.all()[f])[t], &(*reversed.all()[f])[u], sizeof(double)) != 0;
        const std::uint32_t p = forward.touching[t];
        differ += !same_bits(forward.pairs.history(p), backward.pairs.history(p));
      }
      EXPECT_EQ(differ, 0u) << "of " << n << " pairs' results and springs";
    }
  }
}

// Centres off the grid: the overlap R_a + R_b - d then differs between ISAs by the round-off of d (fused
// multiply-adds in d^2), which is small against R_a + R_b, its natural scale — but not against a tiny
// overlap. (Why the comparisons above put the centres on a grid.)
TEST(PairKernel, OffGridOverlapAgreesToTheRoundOffOfTheDistance) {
  const dem::Law law = normal_only();
  for (const std::string isa : {"sse2", "avx2", "avx512"}) {
    if (!supported(isa)) continue;
    Pairs s = random_pairs(4000, 7, /*grid=*/false);
    const std::vector<dem::History> before = histories(s.pairs);
    Outputs out(s.touching.size());
    kernels(isa).evaluate(law, kDt, reinterpret_cast<const double*>(s.bodies.data()), s.pairs,
                          s.touching.data(), 0, s.touching.size(), out.view());
    Errors e;
    compare(law, kDt, s, before, s.pairs, out, 0, s.touching.size(), e);
    e.print(isa.c_str(), "off the grid (only the overlap is asserted)");
    EXPECT_LE(e.overlap_ratio, kTolerance) << isa;
  }
}

// The sweep over candidates (what the pair pass runs): the pairs left out of the touching list are moved
// apart, so the sweep must find the touching ones itself, count their ages up, give the reference's
// results at their candidate index, end the others' contacts (history cleared, the springs' energy
// reported as ended) and list the candidates with a fast body.
TEST(PairKernel, SweepFindsTheTouchingPairsAndEndsTheOthers) {
  const dem::Law law = all_slots(false);
  for (const std::string isa : {"sse2", "avx2", "avx512"}) {
    if (!supported(isa)) continue;
    SCOPED_TRACE(isa);
    Pairs s = random_pairs(3000, 4242);
    std::vector<std::uint8_t> is_listed(s.pairs.size(), 0);
    for (const std::uint32_t p : s.touching) is_listed[p] = 1;
    double ended_expected = 0.0;
    std::size_t ended_count = 0;
    std::vector<std::uint8_t> fast(s.bodies.size(), 0);
    std::vector<std::uint32_t> fast_expected;
    for (std::uint32_t p = 0; p < s.pairs.size(); ++p) {
      BodyState& A = s.bodies[s.pairs.a[p]];
      BodyState& B = s.bodies[s.pairs.b[p]];
      if (!is_listed[p]) {  // apart by a tenth of the radii (each body belongs to one pair only)
        B.position = A.position + 1.1 * (A.radius + B.radius) * (B.position - A.position).normalized();
        // The springs' energy: 1/2 k_t |s|^2 + 1/2 k_r |theta_r|^2 + 1/2 k_q theta_t^2 (PHYSICS.md §2.3-2.4).
        const dem::History h = s.pairs.history(p);
        const double r_star = A.radius * B.radius / (A.radius + B.radius);
        const double k_r = law.k_n * std::pow(law.beta_r * r_star, 2),
                     k_q = 2.0 * law.k_t * std::pow(law.beta_t * r_star, 2);
        const double held =
            0.5 * (law.k_t * h.shear.squaredNorm() + k_r * h.roll.squaredNorm() + k_q * h.twist * h.twist);
        if (h.age > 0) ended_expected += held, ++ended_count;
      }
      if (p % 97 == 3) fast[s.pairs.b[p]] = 1, fast_expected.push_back(p);
    }
    ASSERT_GT(ended_count, 100u);
    const std::vector<dem::History> before = histories(s.pairs);
    Outputs by_pair(s.pairs.size());
    const std::size_t split = 1111;  // two sweeps, as two chunks of the pair pass
    std::vector<std::uint32_t> fast_found;
    const auto* bodies = reinterpret_cast<const double*>(s.bodies.data());
    const contact::SweepResult first = kernels(isa).sweep(law, kDt, bodies, s.pairs, 0, split, 0.0,
                                                          fast.data(), &fast_found, by_pair.view());
    const contact::SweepResult second = kernels(isa).sweep(law, kDt, bodies, s.pairs, split, s.pairs.size(),
                                                           0.0, fast.data(), &fast_found, by_pair.view());
    EXPECT_EQ(first.touching + second.touching, s.touching.size());
    EXPECT_EQ(fast_found, fast_expected);
    EXPECT_NEAR(first.ended + second.ended, ended_expected, 1e-14 * ended_expected);

    std::size_t counted = 0, cleared = 0;
    for (std::uint32_t p = 0; p < s.pairs.size(); ++p) {
      const dem::History h = s.pairs.history(p);
      if (is_listed[p]) {
        counted += h.age == before[p].age + 1;
      } else {
        cleared += same_bits(h, dem::History{});
      }
    }
    EXPECT_EQ(counted, s.touching.size());
    EXPECT_EQ(cleared, s.pairs.size() - s.touching.size());

    // The touching pairs against the reference: their results moved to touching positions, and their
    // ages as the list kernel leaves them (compare's convention).
    Outputs by_position(s.touching.size());
    for (std::size_t t = 0; t < s.touching.size(); ++t)
      for (std::size_t f = 0; f < by_position.all().size(); ++f)
        (*by_position.all()[f])[t] = (*by_pair.all()[f])[s.touching[t]];
    ContactArrays after = s.pairs;
    for (const std::uint32_t p : s.touching) --after.age[p];
    Errors e;
    compare(law, kDt, s, before, after, by_position, 0, s.touching.size(), e);
    e.print(isa.c_str(), "sweep over candidates");
    EXPECT_EQ(e.compared, s.touching.size());
    EXPECT_LE(e.worst(), kTolerance);
  }
}

TEST(PairKernel, BestIsTheWidestThisCpuRuns) {
  if (std::getenv("GRAVEL_SIMD")) GTEST_SKIP() << "GRAVEL_SIMD chooses the kernel";
  const std::string expected = supported("avx512") ? "avx512" : supported("avx2") ? "avx2" : "sse2";
  EXPECT_EQ(std::string(contact::detail::best_pair_kernels().isa), expected);
}

// The transport's polynomial cos and sin against libm, over many quadrants and at tiny angles.
TEST(PairKernel, PolynomialCosSinMatchesLibm) {
  Rng rng(5);
  double worst = 0.0, worst_angle = 0.0, worst_small = 0.0;
  auto check = [&](double angle) {
    double c, s;
    test_copy::cos_sin(angle, c, s);
    // In units of the angle's own ulp beyond pi/4: the reduction subtracts q pi/2 in two doubles, and
    // q * (pi/2)_hi rounds for q > 2, which is the error of an angle known to one ulp.
    const double e = std::max(std::abs(c - std::cos(angle)), std::abs(s - std::sin(angle))) /
                     std::max(1.0, std::abs(angle));
    if (!(e <= worst)) worst = e, worst_angle = angle;
    if (std::abs(angle) <= std::numbers::pi / 4 && !(e <= worst_small)) worst_small = e;
  };
  for (int i = 0; i < 200000; ++i) check(rng.uniform(-100.0, 100.0));
  for (int i = 0; i < 20000; ++i) check(rng.uniform(-1.0, 1.0) * std::pow(10.0, rng.uniform(-12.0, 0.0)));
  for (int q = -64; q <= 64; ++q)  // quadrant boundaries and their neighbours
    for (const double d : {-1e-9, 0.0, 1e-9}) check(q * std::numbers::pi / 4 + d);
  check(0.0);
  std::printf(
      "  cos_sin: max |error| %.2e for |angle| <= pi/4; max |error| / max(1, |angle|) %.2e (at %.6g)\n",
      worst_small, worst, worst_angle);
  EXPECT_LE(worst_small, kCosSinTolerance);
  EXPECT_LE(worst, kCosSinTolerance);
}
