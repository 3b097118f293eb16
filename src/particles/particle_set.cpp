#include "gravel/particles/particle_set.hpp"

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <type_traits>
#include <utility>

#include "gravel/core/huge_pages.hpp"
#include "gravel/core/streaming_stores.hpp"

namespace gravel::particles {

void ParticleSet::require(Field field) {
  if (has(field)) return;
  enabled_[static_cast<std::size_t>(field)] = true;
  const std::size_t n = size();
  switch (field) {
    case Field::spin:
      spin.assign(n, Vec3::Zero());
      break;
    case Field::spin_rate:
      spin_rate.assign(n, Vec3::Zero());
      break;
    case Field::color:
      color.assign(n, 0);
      break;
    case Field::potential:
      potential.assign(n, 0.0);
      break;
    case Field::work:
      work.assign(n, 0.0);
      break;
    case Field::origin:
      origin.assign(n, 0);
      break;
    case Field::slow_acceleration:
      slow_acceleration.assign(n, Vec3::Zero());
      break;
    case Field::count_:
      break;
  }
}

std::vector<Field> ParticleSet::fields() const {
  std::vector<Field> out;
  for (std::size_t f = 0; f < enabled_.size(); ++f)
    if (enabled_[f]) out.push_back(static_cast<Field>(f));
  return out;
}

namespace {
template <class T>
T zero_value() {
  if constexpr (std::is_same_v<T, Vec3>)
    return Vec3::Zero();
  else
    return T{};
}
}  // namespace

void ParticleSet::resize(std::size_t n) {
  ++rows_version_;
  for_each_column([n](const ColumnInfo&, auto& column) {
    using T = typename std::decay_t<decltype(column)>::value_type;
    column.resize(n, zero_value<T>());
  });
}

void ParticleSet::reserve(std::size_t n) {
  for_each_column([n](const ColumnInfo&, auto& column) { column.reserve(n); });
}

namespace {

// The reorder is bound by memory bandwidth on two threads: its gather writes the scratch and its copy
// back writes the column with streaming stores, which do not read either first.
template <class T>
void copy_rows(std::byte* to, const std::byte* from, std::size_t bytes) {
  if constexpr (sizeof(T) % 8 == 0 && alignof(T) >= 8)  // all but the 4-byte colours
    copy_streaming(to, from, bytes);
  else
    std::memcpy(to, from, bytes);
}

template <class Index>
void permute_columns(ParticleSet& p, std::span<const Index> order, std::span<std::byte> lent) {
  // One scratch buffer for all columns, and every column keeps its own allocation: reallocating each
  // column per tree build would fragment the heap and let the resident size creep up run after run.
  // The caller's memory if it lent enough, else a fresh buffer on huge pages (on 4 KiB ones it costs a page
  // fault per 4 KiB, each longer than copying them), zeroed on one thread: faulting it in from both
  // threads at once took longer still.
  std::size_t widest = 0;
  p.for_each_column([&](const ColumnInfo&, auto& column) { widest = std::max(widest, sizeof(column[0])); });
  HugeVector<std::byte> own;
  std::byte* scratch = lent.data();
  if (lent.size() < order.size() * widest) {
    own.resize(order.size() * widest);
    scratch = own.data();
  }
  // On all threads for a large set (a tree build reorders every column of 10^6 particles); each row is a
  // copy of its own, so the result is the same on any number of threads.
  const auto n = static_cast<std::ptrdiff_t>(order.size());
  const bool many = n > 20000;
  p.for_each_column([&](const ColumnInfo&, auto& column) {
    using T = typename std::decay_t<decltype(column)>::value_type;
    // Every column type is plain data (integers, doubles, Vec3 = three doubles), so bytes may be copied.
    static_assert(std::is_trivially_destructible_v<T>);
    std::byte* out = scratch;
    const auto* from = reinterpret_cast<const std::byte*>(column.data());
#pragma omp parallel if (many)
    {
#pragma omp for schedule(static) nowait
      for (std::ptrdiff_t i = 0; i < n; ++i)
        copy_rows<T>(out + i * sizeof(T), from + std::size_t{order[i]} * sizeof(T), sizeof(T));
      fence_streaming_stores();
    }
    column.resize(order.size());
    const std::size_t bytes = order.size() * sizeof(T), block = std::size_t{1} << 20;
    const auto blocks = static_cast<std::ptrdiff_t>((bytes + block - 1) / block);
    auto* to = reinterpret_cast<std::byte*>(column.data());
#pragma omp parallel if (many)
    {
#pragma omp for schedule(static) nowait
      for (std::ptrdiff_t b = 0; b < blocks; ++b) {
        const std::size_t at = static_cast<std::size_t>(b) * block;
        copy_rows<T>(to + at, out + at, std::min(block, bytes - at));
      }
      fence_streaming_stores();
    }
  });
}

}  // namespace

template <class Index>
void ParticleSet::permute_rows(std::span<const Index> order, std::span<std::byte> lent) {
  const bool all = order.size() == size();
  permute_columns(*this, order, lent);
  ++rows_version_;
  if (track_permutations_ && all) {
    last_permutation_.assign(order.begin(), order.end());
    permutation_version_ = rows_version_;
  }
}

void ParticleSet::permute(std::span<const std::size_t> order) {
  permute_rows(order, {});
}
void ParticleSet::permute(std::span<const std::uint32_t> order, std::span<std::byte> lent) {
  permute_rows(order, lent);
}

void ParticleSet::append(const ParticleSet& other, std::size_t i) {
  ++rows_version_;
  id.push_back(other.id[i]);
  mass.push_back(other.mass[i]);
  radius.push_back(other.radius[i]);
  position.push_back(other.position[i]);
  velocity.push_back(other.velocity[i]);
  acceleration.push_back(other.acceleration[i]);
  if (has(Field::spin)) spin.push_back(other.spin[i]);
  if (has(Field::spin_rate)) spin_rate.push_back(other.spin_rate[i]);
  if (has(Field::color)) color.push_back(other.color[i]);
  if (has(Field::potential)) potential.push_back(other.potential[i]);
  if (has(Field::work)) work.push_back(other.work[i]);
  if (has(Field::origin)) origin.push_back(other.origin[i]);
  if (has(Field::slow_acceleration)) slow_acceleration.push_back(other.slow_acceleration[i]);
}

void ParticleSet::erase_if(std::span<const std::uint8_t> remove) {
  std::vector<std::size_t> keep;
  keep.reserve(size());
  for (std::size_t i = 0; i < size(); ++i)
    if (!remove[i]) keep.push_back(i);
  permute(keep);
}

std::string_view ParticleSet::name_of(Field field) {
  switch (field) {
    case Field::spin:
      return "spin";
    case Field::spin_rate:
      return "spin_rate";
    case Field::color:
      return "color";
    case Field::potential:
      return "potential";
    case Field::work:
      return "work";
    case Field::origin:
      return "origin";
    case Field::slow_acceleration:
      return "slow_acceleration";
    case Field::count_:
      break;
  }
  return "";
}

bool ParticleSet::field_of(std::string_view name, Field& field) {
  for (std::size_t f = 0; f < static_cast<std::size_t>(Field::count_); ++f) {
    if (name_of(static_cast<Field>(f)) == name) {
      field = static_cast<Field>(f);
      return true;
    }
  }
  return false;
}

}  // namespace gravel::particles
