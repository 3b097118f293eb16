// Shared scenes of the contact tests: a pressed dense cluster with random spins, and the law with every
// slot on. Header-only; used by tests/unit/contact and tests/mpi/contact.
#pragma once

#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "gravel/config/config.hpp"
#include "gravel/contact/ssdem.hpp"
#include "gravel/core/rng.hpp"
#include "gravel/ic/dense_cluster.hpp"

namespace gravel::test {

/// About n unit spheres of a random close packing (periodic cell of `cell` spheres), positions scaled by
/// `compression` so that neighbours overlap, speeds up to 1 m/s and spins up to 1 rad/s per axis (spins
/// from per-id streams of seed + 1). The same on every rank.
inline particles::ParticleSet pressed_cluster(std::int64_t n, std::int64_t cell, std::uint64_t seed,
                                              double compression = 0.99) {
  ic::DenseCluster c;
  c.n = n;
  c.cell = cell;
  c.max_speed = 1.0;
  particles::ParticleSet p = ic::dense_cluster(c, seed, ic::whole(static_cast<std::uint64_t>(c.n)));
  contact::Ssdem::require_fields(p);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.position[i] *= compression;
    Rng rng = Rng::stream(seed + 1, p.id[i]);
    p.spin[i] = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  }
  return p;
}

/// A random order of n rows (Fisher-Yates), as a tree build would put the particles in, for p.permute.
inline std::vector<std::uint32_t> shuffled_rows(std::size_t n, Rng& rng) {
  std::vector<std::uint32_t> order(n);
  for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  for (std::size_t i = n > 0 ? n - 1 : 0; i > 0; --i)
    std::swap(order[i],
              order[static_cast<std::size_t>(rng.uniform() * static_cast<double>(i + 1)) % (i + 1)]);
  return order;
}

/// The full law: tangential (pkdgrav slip), rolling, twisting and cohesion; k_n from a 2 % overlap at 1 m/s.
inline config::Ssdem all_slots_law() {
  config::Ssdem c;
  c.max_overlap = 0.02;
  c.max_speed = 1.0;
  c.eps_n = 0.5;
  c.eps_t = 0.5;
  c.mu_s = 0.5;
  c.mu_r = 0.1;
  c.mu_t = 0.3;
  c.beta = 0.5;
  c.cohesion = 1e3;
  return c;
}

/// Pairs of spheres (centres x, radii r) that overlap, by a test of every pair: the answer the pair list's
/// contacts must give.
inline std::uint64_t touching_by_all_pairs(std::span<const Vec3> x, std::span<const double> r) {
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (std::size_t j = i + 1; j < x.size(); ++j) {
      const double sum = r[i] + r[j];
      n += (x[j] - x[i]).squaredNorm() < sum * sum;
    }
  }
  return n;
}

}  // namespace gravel::test
