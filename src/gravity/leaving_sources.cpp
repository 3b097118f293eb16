#include "gravel/gravity/leaving_sources.hpp"

#include <variant>

#include "gravel/core/compensated_sum.hpp"
#include "gravel/gravity/softening.hpp"

namespace gravel::gravity {
namespace {

/// G and the softening of the configured solver; G = 0 without gravity.
struct Kernel {
  double G = 0.0;
  config::Softening softening;

  [[nodiscard]] PairFactors factors(double r, double radius_sum) const {
    return softening.kernel == config::Softening::Kernel::plummer
               ? plummer_factors(r, softening.plummer_length)
               : spline_factors(r, radius_sum);
  }
};

Kernel kernel_of(const config::Gravity& gravity) {
  if (const auto* d = std::get_if<config::GravityDirect>(&gravity)) return {d->G, d->softening};
  if (const auto* t = std::get_if<config::GravityTree>(&gravity)) return {t->G, t->softening};
  return {};
}

}  // namespace

void subtract_pull(const config::Gravity& gravity, const LeavingSources& sources, particles::ParticleSet& p,
                   std::span<Vec3> acceleration) {
  const Kernel k = kernel_of(gravity);
  if (k.G == 0.0 || sources.mass.empty()) return;
  const bool potentials = p.has(particles::Field::potential);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < p.size(); ++i) {
    Vec3 a = Vec3::Zero();
    double phi = 0.0;
    for (std::size_t j = 0; j < sources.mass.size(); ++j) {
      const Vec3 d = sources.position[j] - p.position[i];
      const PairFactors f = k.factors(d.norm(), p.radius[i] + sources.radius[j]);
      a += sources.mass[j] * f.b * d;
      phi += sources.mass[j] * f.g;
    }
    acceleration[i] -= k.G * a;
    if (potentials) p.potential[i] -= k.G * phi;
  }
}

double mutual_potential_energy(const config::Gravity& gravity, const LeavingSources& sources) {
  const Kernel k = kernel_of(gravity);
  CompensatedSum sum;
  for (std::size_t i = 0; i < sources.mass.size(); ++i)
    for (std::size_t j = i + 1; j < sources.mass.size(); ++j) {
      const double r = (sources.position[j] - sources.position[i]).norm();
      sum.add(sources.mass[i] * sources.mass[j] * k.factors(r, sources.radius[i] + sources.radius[j]).g);
    }
  return k.G * sum.value();
}

}  // namespace gravel::gravity
