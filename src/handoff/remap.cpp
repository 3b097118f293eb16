// handoff: momentum remap — k nearest SPH neighbours (nanoflann k-d tree, see split.cpp for why not
// tree::Tree), Shepard / linearly corrected interpolation, curl spins, exact P and L corrections.
#include "gravel/handoff/remap.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "gravel/core/compensated_sum.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/timer.hpp"
#include "gravel/handoff/ks.hpp"
#include "point_kdtree.hpp"
#include "sph_kernel.hpp"

namespace gravel::handoff {
namespace {

using detail::KdTree;
using detail::kernel;
using detail::PointCloud;

struct Sum3 {
  CompensatedSum c[3];
  void add(const Vec3& v) {
    for (int d = 0; d < 3; ++d) c[d].add(v[d]);
  }
  [[nodiscard]] Vec3 value() const { return {c[0].value(), c[1].value(), c[2].value()}; }
};

/// The SPH core gathered into contiguous arrays.
struct Core {
  std::vector<Vec3> position, velocity;
  std::vector<double> volume, smoothing_length;
};

Core gather_core(const particles::SphState& sph, std::span<const std::uint8_t> is_core) {
  if (!is_core.empty() && is_core.size() != sph.size())
    throw std::invalid_argument("remap: is_core has " + std::to_string(is_core.size()) + " rows for " +
                                std::to_string(sph.size()) + " SPH particles");
  Core c;
  for (std::size_t i = 0; i < sph.size(); ++i) {
    if (!is_core.empty() && !is_core[i]) continue;
    c.position.push_back(sph.position[i]);
    c.velocity.push_back(sph.velocity[i]);
    c.volume.push_back(sph.mass[i] / sph.density[i]);
    c.smoothing_length.push_back(sph.smoothing_length[i]);
  }
  if (c.position.empty()) throw std::invalid_argument("remap: the SPH core is empty");
  return c;
}

void check(const RemapParams& p) {
  if (p.n_neighbours < 4)
    throw ConfigError("handoff.remap.n_neighbours must be >= 4, got " + std::to_string(p.n_neighbours));
  if (!(p.kernel_support > 0.0 && std::isfinite(p.kernel_support)))
    throw ConfigError("handoff.remap.kernel_support must be finite and > 0, got " +
                      std::to_string(p.kernel_support));
}

/// Weighted velocity of point x from its neighbours: Shepard mean, and the least-squares gradient if
/// wanted. Returns false if the gradient was wanted but the neighbours are too flat for it (then the
/// gradient is 0 and linear == shepard).
struct Local {
  Vec3 shepard = Vec3::Zero();   // the Shepard mean
  Vec3 linear = Vec3::Zero();    // Shepard plus the linear correction (= shepard without a gradient)
  Mat3 gradient = Mat3::Zero();  // J(a, b) = d v_a / d x_b
};
bool fit(const Core& core, const Vec3& x, std::span<const std::uint32_t> index, double support, bool gradient,
         Local& out) {
  const std::size_t k = index.size();
  double w[512];
  std::vector<double> heap;
  double* weight = w;
  if (k > 512) {
    heap.resize(k);
    weight = heap.data();
  }
  std::size_t n_positive = 0;
  for (std::size_t a = 0; a < k; ++a) {
    const std::uint32_t j = index[a];
    weight[a] = core.volume[j] * kernel((core.position[j] - x).norm(), support * core.smoothing_length[j]);
    n_positive += weight[a] > 0.0;
  }
  // Too few neighbours inside their kernels (a point outside the SPH body): volume weights over all k.
  if (n_positive < (gradient ? 4u : 1u))
    for (std::size_t a = 0; a < k; ++a) weight[a] = core.volume[index[a]];
  double total = 0.0;
  Vec3 dx_bar = Vec3::Zero(), v_bar = Vec3::Zero();
  for (std::size_t a = 0; a < k; ++a) {
    total += weight[a];
    dx_bar += weight[a] * (core.position[index[a]] - x);
    v_bar += weight[a] * core.velocity[index[a]];
  }
  dx_bar /= total;
  v_bar /= total;
  out.shepard = v_bar;
  out.linear = v_bar;
  out.gradient.setZero();
  if (!gradient) return true;
  // Centred weighted least squares: v_j - v_bar = J (dx_j - dx_bar); C J^T = S.
  Mat3 c = Mat3::Zero(), s = Mat3::Zero();
  for (std::size_t a = 0; a < k; ++a) {
    const Vec3 e = core.position[index[a]] - x - dx_bar;
    const Vec3 u = core.velocity[index[a]] - v_bar;
    c.noalias() += weight[a] * e * e.transpose();
    s.noalias() += weight[a] * e * u.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Mat3> eigen;
  eigen.computeDirect(c, Eigen::EigenvaluesOnly);
  const Vec3 lambda = eigen.eigenvalues();  // ascending
  if (!(lambda[0] > 1e-8 * lambda[2])) return false;
  out.gradient = c.ldlt().solve(s).transpose();
  // Evaluated at x, i.e. at dx = 0: v_bar + J (0 - dx_bar).
  out.linear = v_bar - out.gradient * dx_bar;
  return true;
}

Vec3 half_curl(const Mat3& j) {
  return 0.5 * Vec3(j(2, 1) - j(1, 2), j(0, 2) - j(2, 0), j(1, 0) - j(0, 1));
}

double relative(const Vec3& error, const Vec3& reference, double scale) {
  const double r = reference.norm();
  const double s = r > 0.0 ? r : scale;
  return s > 0.0 ? error.norm() / s : error.norm();
}

/// Mass-weighted quantile q of values (sorted by the caller together with their weights).
SpeedSummary summarise_speeds(std::span<const Vec3> velocities, std::span<const double> masses,
                              const Vec3& frame, std::vector<double>& speed_out) {
  const std::size_t n = velocities.size();
  speed_out.resize(n);
  for (std::size_t i = 0; i < n; ++i) speed_out[i] = (velocities[i] - frame).norm();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return speed_out[a] < speed_out[b]; });
  double total = 0.0;
  for (double m : masses) total += m;
  SpeedSummary s;
  if (n == 0) return s;
  const double targets[3] = {0.1 * total, 0.5 * total, 0.9 * total};
  double* fields[3] = {&s.p10, &s.median, &s.p90};
  double cumulative = 0.0;
  int t = 0;
  for (std::size_t a = 0; a < n && t < 3; ++a) {
    cumulative += masses[order[a]];
    while (t < 3 && cumulative >= targets[t]) *fields[t++] = speed_out[order[a]];
  }
  for (; t < 3; ++t) *fields[t] = speed_out[order.back()];
  s.max = speed_out[order.back()];
  return s;
}

}  // namespace

Moments sph_core_moments(const particles::SphState& sph, std::span<const std::uint8_t> is_core) {
  if (!is_core.empty() && is_core.size() != sph.size())
    throw std::invalid_argument("sph_core_moments: is_core has " + std::to_string(is_core.size()) +
                                " rows for " + std::to_string(sph.size()) + " SPH particles");
  std::vector<Vec3> x, v;
  std::vector<double> m;
  for (std::size_t i = 0; i < sph.size(); ++i) {
    if (!is_core.empty() && !is_core[i]) continue;
    x.push_back(sph.position[i]);
    v.push_back(sph.velocity[i]);
    m.push_back(sph.mass[i]);
  }
  const Moments first = sphere_moments(x, v, m, {}, {}, Vec3::Zero());
  if (!(first.mass > 0.0)) throw std::invalid_argument("sph_core_moments: the SPH core has no mass");
  return sphere_moments(x, v, m, {}, {}, first.position);
}

Moments sphere_moments(std::span<const Vec3> positions, std::span<const Vec3> velocities,
                       std::span<const double> masses, std::span<const double> radii,
                       std::span<const Vec3> spins, const Vec3& about) {
  const std::size_t n = positions.size();
  if (velocities.size() != n || masses.size() != n ||
      (!spins.empty() && (spins.size() != n || radii.size() != n)))
    throw std::invalid_argument("sphere_moments: arrays of different sizes");
  CompensatedSum mass, p_scale, l_scale;
  Sum3 mx, p, l;
  for (std::size_t i = 0; i < n; ++i) {
    const double m = masses[i];
    const Vec3 r = positions[i] - about;
    mass.add(m);
    mx.add(m * r);
    p.add(m * velocities[i]);
    l.add(m * r.cross(velocities[i]));
    p_scale.add(m * velocities[i].norm());
    double spin_scale = 0.0;
    if (!spins.empty()) {
      const double inertia = 0.4 * m * radii[i] * radii[i];
      l.add(inertia * spins[i]);
      spin_scale = inertia * spins[i].norm();
    }
    l_scale.add(m * r.norm() * velocities[i].norm() + spin_scale);
  }
  Moments out;
  out.mass = mass.value();
  out.about = about;
  out.momentum = p.value();
  out.angular_momentum = l.value();
  out.momentum_scale = p_scale.value();
  out.angular_momentum_scale = l_scale.value();
  if (out.mass > 0.0) {
    out.position = about + mx.value() / out.mass;
    out.velocity = out.momentum / out.mass;
  }
  return out;
}

FieldSample sample_velocity(const particles::SphState& sph, std::span<const std::uint8_t> is_core,
                            std::span<const Vec3> points, const RemapParams& params) {
  check(params);
  const Stopwatch tree_clock;
  const Core core = gather_core(sph, is_core);
  PointCloud cloud{core.position};
  const KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  FieldSample out;
  out.tree_seconds = tree_clock.seconds();

  const Stopwatch sample_clock;
  const bool want_spin = params.spin == SpinEstimate::curl;
  const bool want_gradient = want_spin || params.interpolation == VelocityInterpolation::linear;
  const std::size_t k =
      std::min<std::size_t>(static_cast<std::size_t>(params.n_neighbours), core.position.size());
  const std::size_t n = points.size();
  out.velocity.assign(n, Vec3::Zero());
  if (want_spin) out.spin.assign(n, Vec3::Zero());
  std::size_t n_fallback = 0;
#pragma omp parallel reduction(+ : n_fallback)
  {
    std::vector<std::uint32_t> index(k);
    std::vector<double> distance2(k);
#pragma omp for schedule(dynamic, 256)
    for (std::size_t i = 0; i < n; ++i) {
      const double query[3] = {points[i].x(), points[i].y(), points[i].z()};
      const std::size_t found = tree.knnSearch(query, k, index.data(), distance2.data());
      const std::span<const std::uint32_t> near(index.data(), found);
      Local local;
      const bool ok = fit(core, points[i], near, params.kernel_support, want_gradient, local);
      n_fallback += ok ? 0 : 1;
      switch (params.interpolation) {
        case VelocityInterpolation::nearest:
          out.velocity[i] = core.velocity[index[0]];
          break;
        case VelocityInterpolation::shepard:
          out.velocity[i] = local.shepard;
          break;
        case VelocityInterpolation::linear:
          out.velocity[i] = local.linear;
          break;
      }
      if (want_spin) out.spin[i] = half_curl(local.gradient);
    }
  }
  out.n_fallback = n_fallback;
  out.sample_seconds = sample_clock.seconds();
  return out;
}

Correction conserve_momenta(std::span<const Vec3> positions, std::span<const double> masses,
                            std::span<const double> radii, std::span<const Vec3> spins,
                            std::span<Vec3> velocities, const Vec3& momentum, const Vec3& angular_momentum,
                            const Vec3& about) {
  const std::size_t n = positions.size();
  if (masses.size() != n || velocities.size() != n ||
      (!spins.empty() && (spins.size() != n || radii.size() != n)))
    throw std::invalid_argument("conserve_momenta: arrays of different sizes");
  Correction total;
  for (int pass = 0; pass < 2; ++pass) {
    // (i) linear momentum
    const Moments before = sphere_moments(positions, velocities, masses, radii, spins, about);
    if (!(before.mass > 0.0)) throw std::invalid_argument("conserve_momenta: the spheres have no mass");
    const Vec3 dv = (momentum - before.momentum) / before.mass;
    for (auto& v : velocities) v += dv;
    total.delta_velocity += dv;
    // (ii) angular momentum about `about`, by a rigid rotation about the spheres' own centre of mass
    const Moments now = sphere_moments(positions, velocities, masses, radii, spins, about);
    Mat3 inertia = Mat3::Zero();
    {
      CompensatedSum e[6];
      for (std::size_t i = 0; i < n; ++i) {
        const Vec3 r = positions[i] - now.position;
        const double m = masses[i];
        e[0].add(m * (r.y() * r.y() + r.z() * r.z()));
        e[1].add(m * (r.x() * r.x() + r.z() * r.z()));
        e[2].add(m * (r.x() * r.x() + r.y() * r.y()));
        e[3].add(-m * r.x() * r.y());
        e[4].add(-m * r.x() * r.z());
        e[5].add(-m * r.y() * r.z());
      }
      inertia << e[0].value(), e[3].value(), e[4].value(), e[3].value(), e[1].value(), e[5].value(),
          e[4].value(), e[5].value(), e[2].value();
    }
    const Vec3 dl = angular_momentum - now.angular_momentum;
    const Vec3 dw = inertia.completeOrthogonalDecomposition().solve(dl);
    for (std::size_t i = 0; i < n; ++i) velocities[i] += dw.cross(positions[i] - now.position);
    total.delta_omega += dw;
  }
  return total;
}

Remapped remap_momentum(const particles::SphState& sph, std::span<const std::uint8_t> is_core,
                        std::span<const Vec3> positions, std::span<const double> masses,
                        std::span<const double> radii, const RemapParams& params) {
  check(params);
  const Stopwatch clock;
  const std::size_t n = positions.size();
  if (n == 0) throw std::invalid_argument("remap_momentum: no new particles");
  if (masses.size() != n || radii.size() != n)
    throw std::invalid_argument("remap_momentum: " + std::to_string(n) + " positions but " +
                                std::to_string(masses.size()) + " masses and " +
                                std::to_string(radii.size()) + " radii");
  Remapped out;
  RemapReport& report = out.report;
  const Moments target = sph_core_moments(sph, is_core);

  out.position.assign(positions.begin(), positions.end());
  if (params.translate) {
    const Moments placed =
        sphere_moments(out.position, std::vector<Vec3>(n, Vec3::Zero()), masses, {}, {}, target.position);
    report.translation = target.position - placed.position;
    for (auto& x : out.position) x += report.translation;
  }

  FieldSample field = sample_velocity(sph, is_core, out.position, params);
  out.velocity = std::move(field.velocity);
  out.spin = field.spin.empty() ? std::vector<Vec3>(n, Vec3::Zero()) : std::move(field.spin);
  report.n_fallback = field.n_fallback;
  report.tree_seconds = field.tree_seconds;
  report.sample_seconds = field.sample_seconds;

  const auto errors = [&](double& p_error, double& l_error) {
    const Moments now = sphere_moments(out.position, out.velocity, masses, radii, out.spin, target.position);
    p_error = relative(now.momentum - target.momentum, target.momentum, target.momentum_scale);
    l_error = relative(now.angular_momentum - target.angular_momentum, target.angular_momentum,
                       target.angular_momentum_scale);
    return now;
  };
  errors(report.momentum_error_before, report.angular_momentum_error_before);
  const Stopwatch correction_clock;
  if (params.conserve)
    report.correction = conserve_momenta(out.position, masses, radii, out.spin, out.velocity, target.momentum,
                                         target.angular_momentum, target.position);
  report.correction_seconds = correction_clock.seconds();
  const Moments final_moments = errors(report.momentum_error, report.angular_momentum_error);
  report.mass_error = (final_moments.mass - target.mass) / target.mass;

  // Speed distributions, mass-weighted, relative to each set's centre-of-mass velocity.
  std::vector<Vec3> sph_velocity;
  std::vector<double> sph_mass;
  for (std::size_t i = 0; i < sph.size(); ++i) {
    if (!is_core.empty() && !is_core[i]) continue;
    sph_velocity.push_back(sph.velocity[i]);
    sph_mass.push_back(sph.mass[i]);
  }
  std::vector<double> sph_speed, new_speed;
  report.sph_speeds = summarise_speeds(sph_velocity, sph_mass, target.velocity, sph_speed);
  report.new_speeds = summarise_speeds(out.velocity, masses, final_moments.velocity, new_speed);
  report.speed_ks = ks_distance(sph_speed, sph_mass, new_speed, masses);
  report.seconds = clock.seconds();
  return out;
}

}  // namespace gravel::handoff
