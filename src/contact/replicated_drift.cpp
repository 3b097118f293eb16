#include "replicated_drift.hpp"

#include <algorithm>
#include <vector>

#include "gravel/core/error.hpp"
#include "gravel/parallel/gather_by_id.hpp"

namespace gravel::contact {
namespace {

using particles::Field;
using particles::ParticleSet;

constexpr std::size_t kValues = 14;  // position, velocity, spin, acceleration (3 each), mass, radius

/// Every rank's spheres, sorted by id: the order that makes the drift independent of the rank count.
ParticleSet gather_in_id_order(const ParticleSet& p, const parallel::Communicator& comm) {
  const bool coloured = p.has(Field::color);
  const std::size_t width = kValues + (coloured ? 1 : 0);  // a colour travels as a double (exact)
  const std::size_t n = p.size();
  std::vector<double> mine(width * n);
  for (std::size_t i = 0; i < n; ++i) {
    double* row = &mine[width * i];
    for (int k = 0; k < 3; ++k) {
      row[k] = p.position[i][k];
      row[3 + k] = p.velocity[i][k];
      row[6 + k] = p.spin[i][k];
      row[9 + k] = p.acceleration[i][k];
    }
    row[12] = p.mass[i];
    row[13] = p.radius[i];
    if (coloured) row[14] = p.color[i];
  }
  const parallel::RowsById rows = parallel::all_gather_by_id(p.id, mine, width, comm);
  ParticleSet all;
  all.require(Field::spin);
  if (coloured) all.require(Field::color);
  all.resize(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (k > 0 && rows.ids[k] == rows.ids[k - 1])
      throw PhysicsError("hard spheres: particle id " + std::to_string(rows.ids[k]) +
                         " is on more than one rank.");
    const double* row = rows.row(k);
    all.id[k] = rows.ids[k];
    all.position[k] = Vec3(row[0], row[1], row[2]);
    all.velocity[k] = Vec3(row[3], row[4], row[5]);
    all.spin[k] = Vec3(row[6], row[7], row[8]);
    all.acceleration[k] = Vec3(row[9], row[10], row[11]);
    all.mass[k] = row[12];
    all.radius[k] = row[13];
    if (coloured) all.color[k] = static_cast<std::int32_t>(row[14]);
  }
  return all;
}

}  // namespace

merge::CollideReport drift_everywhere(ParticleSet& p, double dt, const merge::CollideParams& params,
                                      const parallel::Communicator& comm) {
  p.require(Field::spin);
  ParticleSet all = gather_in_id_order(p, comm);
  merge::CollideReport report = merge::drift_and_collide(all, dt, params);
  // The survivors keep id order (drift_and_collide erases without reordering): find each local one.
  std::vector<std::uint8_t> absorbed(p.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto it = std::lower_bound(all.id.begin(), all.id.end(), p.id[i]);
    if (it == all.id.end() || *it != p.id[i]) {
      absorbed[i] = 1;
      continue;
    }
    const auto k = static_cast<std::size_t>(it - all.id.begin());
    p.position[i] = all.position[k];
    p.velocity[i] = all.velocity[k];
    p.spin[i] = all.spin[k];
    p.mass[i] = all.mass[k];
    p.radius[i] = all.radius[k];
    if (p.has(Field::color)) p.color[i] = all.color[k];
  }
  if (std::find(absorbed.begin(), absorbed.end(), 1) != absorbed.end()) p.erase_if(absorbed);
  return report;
}

}  // namespace gravel::contact
