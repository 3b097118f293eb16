#include "push_apart.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include "gravel/core/error.hpp"
#include "sphere_grid.hpp"

namespace gravel::merge::detail {
namespace {

/// Closer than contact by more than round-off (the drift's own test); pushed pairs end at contact
/// x (1 + kMargin), apart by more than that.
constexpr double kTolerance = 1e-10, kMargin = 1e-9;

bool overlapping(const Vec3& r, double contact) {
  return r.squaredNorm() < contact * contact * (1.0 - kTolerance);
}

}  // namespace

std::size_t push_apart(particles::ParticleSet& p, int max_passes) {
  const auto n = static_cast<std::uint32_t>(p.size());
  if (n < 2) return 0;
  SphereGrid grid(n, median_cell(p.radius), lowest_corner(p.position));
  for (std::uint32_t i = 0; i < n; ++i) grid.insert(i, p.position[i], p.radius[i]);

  std::size_t pushes = 0;
  std::vector<std::uint32_t> candidates;
  for (int pass = 0; pass < max_passes; ++pass) {
    std::size_t this_pass = 0;
    for (std::uint32_t i = 0; i < n; ++i) {
      candidates.clear();
      grid.for_each_candidate(p.position[i], p.radius[i], [&](std::uint32_t j) {
        if (j > i) candidates.push_back(j);
      });
      std::sort(candidates.begin(), candidates.end());
      candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
      for (const std::uint32_t j : candidates) {
        const Vec3 r = p.position[j] - p.position[i];
        const double contact = p.radius[i] + p.radius[j];
        if (!overlapping(r, contact)) continue;
        const double d = r.norm();
        // Coincident centres have no line between them: take the x axis (any fixed choice will do).
        const Vec3 n_hat = d > 0.0 ? Vec3(r / d) : Vec3::UnitX();
        const double shift = contact * (1.0 + kMargin) - d;
        const double total = p.mass[i] + p.mass[j];
        const double fi = total > 0.0 ? p.mass[j] / total : 0.5, fj = 1.0 - fi;
        grid.remove(i);
        grid.remove(j);
        p.position[i] -= (fi * shift) * n_hat;
        p.position[j] += (fj * shift) * n_hat;
        grid.insert(i, p.position[i], p.radius[i]);
        grid.insert(j, p.position[j], p.radius[j]);
        ++this_pass;
      }
    }
    pushes += this_pass;
    if (this_pass == 0) return pushes;
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    std::uint32_t other = n;
    grid.for_each_candidate(p.position[i], p.radius[i], [&](std::uint32_t j) {
      if (j != i && overlapping(p.position[j] - p.position[i], p.radius[i] + p.radius[j])) other = j;
    });
    if (other < n)
      throw PhysicsError("hard spheres: particles " + std::to_string(p.id[i]) + " and " +
                         std::to_string(p.id[other]) + " still overlap after " + std::to_string(max_passes) +
                         " passes of pushing overlapping spheres apart (contacts.hard_sphere.overlap = "
                         "\"push_apart\"); they are packed too densely to part: use overlap = \"merge\".");
  }
  return pushes;
}

}  // namespace gravel::merge::detail
