#include "gravel/gravity/direct_sum.hpp"

#include <algorithm>

#include "direct_kernel.hpp"
#include "gravel/gravity/softening.hpp"

namespace gravel::gravity {
namespace {

using detail::Coordinates;

Coordinates coordinates_of(const particles::ParticleSet& p) {
  Coordinates c;
  c.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    c.x[i] = p.position[i].x();
    c.y[i] = p.position[i].y();
    c.z[i] = p.position[i].z();
    c.radius[i] = p.radius[i];
    c.mass[i] = p.mass[i];
  }
  return c;
}

/// Passes a block one step around the ring: send to rank + 1, receive from rank - 1.
void rotate(Coordinates& block, const parallel::Communicator& comm) {
  const int to = (comm.rank() + 1) % comm.size();
  const int from = (comm.rank() + comm.size() - 1) % comm.size();
  Coordinates next;
  for (auto [mine, theirs] : {std::pair{&block.x, &next.x},
                              {&block.y, &next.y},
                              {&block.z, &next.z},
                              {&block.radius, &next.radius},
                              {&block.mass, &next.mass}}) {
    comm.send_receive<double>(*mine, to, *theirs, from);
  }
  block = std::move(next);
}

}  // namespace

void DirectSum::add_accelerations(particles::ParticleSet& local, const parallel::Communicator& comm,
                                  bool with_potential) {
  const std::size_t n = local.size();
  const Coordinates targets = coordinates_of(local);
  Coordinates sources = targets;
  detail::Accumulators acc;
  acc.reset(n);

  detail::KernelParams kp;
  kp.spline = params_.softening.kernel == config::Softening::Kernel::spline;
  kp.plummer_eps2 = params_.softening.plummer_length * params_.softening.plummer_length;
  kp.with_potential = with_potential;

  constexpr std::size_t tile = detail::kTileSize;
  pairs_ = 0;
  for (int step = 0; step < comm.size(); ++step) {
    kp.self_offset = step == 0 ? 0 : -1;  // step 0 is our own block
    // Tiles are independent (each owns its targets' accumulators): threads change nothing in the result.
#pragma omp parallel for schedule(dynamic, 1)
    for (std::size_t begin = 0; begin < n; begin += tile)
      detail::accumulate(targets, begin, std::min(n, begin + tile), sources, kp, acc);
    pairs_ += static_cast<std::uint64_t>(n) * sources.size();
    if (step + 1 < comm.size()) rotate(sources, comm);
  }

  const double G = params_.G;
  for (std::size_t i = 0; i < n; ++i) {
    local.acceleration[i] +=
        G * Vec3(acc.ax[i] + acc.ax_err[i], acc.ay[i] + acc.ay_err[i], acc.az[i] + acc.az_err[i]);
  }
  if (with_potential) {
    for (std::size_t i = 0; i < n; ++i) local.potential[i] = G * (acc.phi[i] + acc.phi_err[i]);
  }
}

DirectField direct_field(const particles::ParticleSet& sources, std::span<const std::size_t> targets,
                         const config::GravityDirect& params, bool with_potential) {
  detail::Coordinates t;
  t.resize(targets.size());
  for (std::size_t k = 0; k < targets.size(); ++k) {
    const std::size_t i = targets[k];
    t.x[k] = sources.position[i].x(), t.y[k] = sources.position[i].y(), t.z[k] = sources.position[i].z();
    t.radius[k] = sources.radius[i], t.mass[k] = sources.mass[i];
  }
  const Coordinates all = coordinates_of(sources);
  detail::Accumulators acc;
  acc.reset(targets.size());
  detail::KernelParams kp;
  kp.spline = params.softening.kernel == config::Softening::Kernel::spline;
  kp.plummer_eps2 = params.softening.plummer_length * params.softening.plummer_length;
  kp.with_potential = with_potential;
  kp.self_offset = -1;  // the self pair has r = 0 and contributes no force; its potential is removed below
  // Targets in tiles, in parallel: each tile's accumulators are its own.
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t begin = 0; begin < targets.size(); begin += detail::kTileSize)
    detail::accumulate(t, begin, std::min(targets.size(), begin + detail::kTileSize), all, kp, acc);
  DirectField out;
  out.acceleration.resize(targets.size());
  for (std::size_t k = 0; k < targets.size(); ++k)
    out.acceleration[k] =
        params.G * Vec3(acc.ax[k] + acc.ax_err[k], acc.ay[k] + acc.ay_err[k], acc.az[k] + acc.az_err[k]);
  if (with_potential) {
    // The kernel skips only self pairs at a fixed offset (j == i + offset), not those of a sample of
    // targets, so each target's softened potential of itself is taken back out here: like DirectSum's,
    // a particle's potential excludes its own mass.
    const bool spline = kp.spline;
    const double eps = params.softening.plummer_length;
    out.potential.resize(targets.size());
    for (std::size_t k = 0; k < targets.size(); ++k) {
      const double m = t.mass[k], T = 2.0 * t.radius[k];
      const double self =
          spline ? (T > 0.0 ? m * spline_factors(0.0, T).g : 0.0) : m * plummer_factors(0.0, eps).g;
      out.potential[k] = params.G * ((acc.phi[k] - self) + acc.phi_err[k]);
    }
  }
  return out;
}

std::vector<Vec3> direct_accelerations(const particles::ParticleSet& sources,
                                       std::span<const std::size_t> targets,
                                       const config::GravityDirect& params) {
  return direct_field(sources, targets, params, false).acceleration;
}

}  // namespace gravel::gravity
