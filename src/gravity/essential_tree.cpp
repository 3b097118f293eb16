#include "essential_tree.hpp"

#include <cstring>

#include "gravel/core/error.hpp"
#include "gravel/gravity/opening.hpp"

namespace gravel::gravity::detail {
namespace {

constexpr int kCoefficients = terms::n_gradient_coefficients;

/// A cell as it travels: plain doubles and integers, no padding surprises.
struct PackedCell {
  double lo[3], hi[3], com[3];
  double mass, b_max, r_open, max_radius;
  std::uint32_t count, particles;  // particles: how many of the cell's particles follow it (leaves only)
  std::int32_t left, right;
};

struct PackedParticle {
  double x[3], mass, radius;
};

template <class T>
void append(std::vector<char>& out, const T& value) {
  const auto* bytes = reinterpret_cast<const char*>(&value);
  out.insert(out.end(), bytes, bytes + sizeof(T));
}

template <class T>
T take(std::span<const char> bytes, std::size_t& at) {
  if (at + sizeof(T) > bytes.size()) throw Error("essential tree message is truncated.");
  T value;
  std::memcpy(&value, bytes.data() + at, sizeof(T));
  at += sizeof(T);
  return value;
}

}  // namespace

void pack_essential_tree(const tree::Tree& t, const CellMoments& moments, const particles::ParticleSet& p,
                         const Domain& domain, std::uint32_t min_cell_particles, std::vector<char>& out) {
  if (t.empty() || domain.count == 0) return;
  // Depth first, children after their parent; indices are those of the message's own cell list.
  std::vector<PackedCell> cells;
  std::vector<std::uint32_t> source;  // which local cell each packed cell is
  std::vector<PackedParticle> particles;
  const auto visit = [&](auto&& self, std::uint32_t c) -> std::int32_t {
    const tree::Cell& cell = t.cells()[c];
    const auto index = static_cast<std::int32_t>(cells.size());
    PackedCell packed{};
    for (int a = 0; a < 3; ++a)
      packed.lo[a] = cell.box.lo[a], packed.hi[a] = cell.box.hi[a], packed.com[a] = cell.com[a];
    packed.mass = cell.mass, packed.b_max = cell.b_max, packed.r_open = moments.r_open(c),
    packed.max_radius = cell.max_radius;
    packed.count = cell.count, packed.particles = 0, packed.left = -1, packed.right = -1;
    cells.push_back(packed);
    source.push_back(c);
    if (cell.count >= min_cell_particles && accept(cell, moments.r_open(c), domain.box, domain.max_radius))
      return index;
    if (cell.is_leaf()) {
      cells[index].particles = cell.count;
      for (std::uint32_t j = cell.first; j < cell.first + cell.count; ++j)
        particles.push_back(
            {{p.position[j].x(), p.position[j].y(), p.position[j].z()}, p.mass[j], p.radius[j]});
      return index;
    }
    const std::int32_t left = self(self, static_cast<std::uint32_t>(cell.left));
    const std::int32_t right = self(self, static_cast<std::uint32_t>(cell.right));
    cells[index].left = left;
    cells[index].right = right;
    return index;
  };
  visit(visit, 0);
  append(out, static_cast<std::uint64_t>(cells.size()));
  append(out, static_cast<std::uint64_t>(particles.size()));
  for (const auto& c : cells) append(out, c);
  for (std::uint32_t c : source) {
    const float* g = moments.multipoles(c);
    out.insert(out.end(), reinterpret_cast<const char*>(g), reinterpret_cast<const char*>(g + kCoefficients));
  }
  for (const auto& q : particles) append(out, q);
}

RemoteTree unpack_essential_tree(std::span<const char> bytes) {
  RemoteTree r;
  if (bytes.empty()) return r;
  std::size_t at = 0;
  const auto n_cells = take<std::uint64_t>(bytes, at);
  const auto n_particles = take<std::uint64_t>(bytes, at);
  r.cells.resize(n_cells);
  r.r_open.resize(n_cells);
  std::uint32_t next_particle = 0;
  for (std::uint64_t c = 0; c < n_cells; ++c) {
    tree::Cell& cell = r.cells[c];
    const auto packed = take<PackedCell>(bytes, at);
    cell.box.lo = Vec3(packed.lo[0], packed.lo[1], packed.lo[2]);
    cell.box.hi = Vec3(packed.hi[0], packed.hi[1], packed.hi[2]);
    cell.com = Vec3(packed.com[0], packed.com[1], packed.com[2]);
    cell.mass = packed.mass, cell.b_max = packed.b_max, cell.max_radius = packed.max_radius;
    r.r_open[c] = packed.r_open;
    // A cell sent without children and without particles was accepted for our whole domain: the count
    // keeps it a multipole for the walk; `first` and the particle count say where its particles are.
    cell.count = packed.count;
    cell.left = packed.left, cell.right = packed.right;
    cell.first = packed.particles > 0 ? next_particle : kNoParticles;
    if (packed.particles > 0 && packed.particles != packed.count)
      throw Error("essential tree message is inconsistent.");
    next_particle += packed.particles;
  }
  r.multipoles.resize(n_cells * kCoefficients);
  if (at + r.multipoles.size() * sizeof(float) > bytes.size())
    throw Error("essential tree message is truncated.");
  std::memcpy(r.multipoles.data(), bytes.data() + at, r.multipoles.size() * sizeof(float));
  at += r.multipoles.size() * sizeof(float);
  r.position.resize(n_particles);
  r.mass.resize(n_particles);
  r.radius.resize(n_particles);
  for (std::uint64_t j = 0; j < n_particles; ++j) {
    const auto q = take<PackedParticle>(bytes, at);
    r.position[j] = Vec3(q.x[0], q.x[1], q.x[2]);
    r.mass[j] = q.mass;
    r.radius[j] = q.radius;
  }
  if (next_particle != n_particles) throw Error("essential tree message is inconsistent.");
  return r;
}

}  // namespace gravel::gravity::detail
