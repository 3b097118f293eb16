// analysis: the outcome of the whole system when some escapers have been retired from the run
// (run.escape_radius, sim/escapers.hpp): the shares of the mass are of all of it, not of what is left.
#include <algorithm>
#include <functional>

#include "gravel/analysis/outcome.hpp"

namespace gravel::analysis {

void count_retired(Outcome& o, std::size_t count, double mass) {
  const double whole = o.total_mass + mass;
  if (count == 0 || !(whole > 0.0)) return;
  const double scale = o.total_mass / whole;
  o.largest.mass_fraction *= scale;
  o.largest.body_fraction *= scale;
  o.second_fraction *= scale;
  for (Satellite& s : o.satellites) s.mass_fraction *= scale;
  for (Binary& b : o.binaries) b.mass_fractions[0] *= scale, b.mass_fractions[1] *= scale;
  o.escaping_fraction = o.escaping_fraction * scale + mass / whole;
  o.total_mass = whole;
  o.n_retired += count;
  o.retired_mass += mass;
}

void count_retired(Outcome& o, std::span<const double> masses, std::span<const double> radii) {
  double mass = 0.0, heaviest = 0.0;
  for (const double m : masses) mass += m, heaviest = std::max(heaviest, m);
  count_retired(o, masses.size(), mass);
  for (const double r : radii) o.retired_diameters.push_back(2.0 * r);
  // A retired escaper is a body too: on a real end state the second largest (7 % of the mass) had left.
  if (o.total_mass > 0.0 && heaviest <= o.largest.mass_fraction * o.total_mass)
    o.second_fraction = std::max(o.second_fraction, heaviest / o.total_mass);
}

std::vector<double> cumulative_sizes(const Outcome& o) {
  std::vector<double> d = cumulative_sizes(o.aggregates);
  d.insert(d.end(), o.retired_diameters.begin(), o.retired_diameters.end());
  std::sort(d.begin(), d.end(), std::greater<>());
  return d;
}

}  // namespace gravel::analysis
