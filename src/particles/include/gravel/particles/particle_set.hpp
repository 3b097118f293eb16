// particles: the particle store (structure of arrays) and its field registry. Knows no physics and no MPI.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <utility>
#include <vector>

#include "gravel/core/vec3.hpp"

namespace gravel::particles {

/// Optional per-particle fields. A module require()s the ones it uses; a scene without that module never
/// allocates them (no spin arrays in a gravity-only run).
enum class Field : std::uint8_t {
  spin,       // angular velocity [rad/s]            (contacts, merging)
  spin_rate,  // angular acceleration [rad/s^2]      (contacts)
  color,      // material / display tag (pkdgrav colour)
  potential,  // specific gravitational potential [J/kg] (gravity diagnostics)
  work,       // cost of the particle's last force evaluation [interactions] (domain balancing)
  origin,     // the handoff's: the SPH row labelling the group it was made from (the group's smallest row)
  slow_acceleration,  // gravity's acceleration, kicked every k contact steps [m/s^2] (multi-rate stepping)
  count_
};

/// What a column means for I/O: `state` columns change the future and go into checkpoints; `diagnostic`
/// columns are recomputed and only go into snapshots.
enum class Role : std::uint8_t { state, diagnostic };

struct ColumnInfo {
  std::string_view name;  // dataset name in snapshots and checkpoints
  std::string_view unit;  // SI unit, written as an attribute
  Role role;
};

/// All particles of one rank. Every column has size() entries. Indices are local and change (tree
/// order, migration); `id` is the global identity and never changes.
class ParticleSet {
 public:
  // Always present.
  std::vector<std::uint64_t> id;
  std::vector<double> mass;        // kg
  std::vector<double> radius;      // m (sphere radius; also the gravity softening scale)
  std::vector<Vec3> position;      // m
  std::vector<Vec3> velocity;      // m/s
  std::vector<Vec3> acceleration;  // m/s^2, at the current positions (from the last force evaluation)
  // Optional: empty unless has(field).
  std::vector<Vec3> spin;               // rad/s
  std::vector<Vec3> spin_rate;          // rad/s^2
  std::vector<std::int32_t> color;      // pkdgrav colour / material id
  std::vector<double> potential;        // J/kg
  std::vector<double> work;             // interactions (relative cost)
  std::vector<std::uint64_t> origin;    // SPH row (Field::origin)
  std::vector<Vec3> slow_acceleration;  // m/s^2 (Field::slow_acceleration)

  [[nodiscard]] std::size_t size() const { return id.size(); }
  [[nodiscard]] bool empty() const { return id.empty(); }

  /// Allocates `field` (zero-filled to size()) if it is not there yet.
  void require(Field field);
  void require(std::initializer_list<Field> fields) {
    for (Field f : fields) require(f);
  }
  void require(std::span<const Field> fields) {
    for (Field f : fields) require(f);
  }
  [[nodiscard]] bool has(Field field) const { return enabled_[static_cast<std::size_t>(field)]; }
  /// The optional fields this set carries, for creating another set with the same layout.
  [[nodiscard]] std::vector<Field> fields() const;

  void resize(std::size_t n);
  void reserve(std::size_t n);
  void clear() { resize(0); }

  /// Reorders every column: new[i] = old[order[i]]. `order` may also select a subset (len < size()).
  /// `lent`: memory the caller has no use for until after the call (its content is lost), used as the
  /// scratch if it holds order.size() values of the widest column: a tree build reorders every step,
  /// and a fresh buffer pays its page faults each time, on one thread.
  void permute(std::span<const std::size_t> order);
  void permute(std::span<const std::uint32_t> order, std::span<std::byte> lent = {});
  /// Appends particle `i` of `other` (which must carry at least this set's fields).
  void append(const ParticleSet& other, std::size_t i);
  /// Removes the particles whose `remove[i]` is true, keeping the order of the rest.
  void erase_if(std::span<const std::uint8_t> remove);

  /// For a module that keeps row numbers from one step to the next (the contacts' pair list): every change
  /// of the rows (resize, permute, append, erase_if) advances rows_version(). While tracking is on, a
  /// permute of all the rows also keeps its order: after it, last_permutation() is valid exactly when
  /// permutation_version() == rows_version(), and new row i is the old row last_permutation()[i].
  /// Whoever reorders the particles (a tree build) thus tells nobody; the others follow.
  [[nodiscard]] std::uint64_t rows_version() const { return rows_version_; }
  [[nodiscard]] std::uint64_t permutation_version() const { return permutation_version_; }
  [[nodiscard]] std::span<const std::uint32_t> last_permutation() const { return last_permutation_; }
  void track_permutations(bool on) { track_permutations_ = on; }

  /// Calls visit(const ColumnInfo&, std::vector<T>&) for every allocated column, always in the same
  /// order: the single list that resize, permute, MPI migration and file I/O all follow.
  template <class Visitor>
  void for_each_column(Visitor&& visit) {
    visit(ColumnInfo{"id", "", Role::state}, id);
    visit(ColumnInfo{"mass", "kg", Role::state}, mass);
    visit(ColumnInfo{"radius", "m", Role::state}, radius);
    visit(ColumnInfo{"position", "m", Role::state}, position);
    visit(ColumnInfo{"velocity", "m/s", Role::state}, velocity);
    visit(ColumnInfo{"acceleration", "m/s^2", Role::state}, acceleration);
    if (has(Field::spin)) visit(ColumnInfo{"spin", "rad/s", Role::state}, spin);
    if (has(Field::spin_rate)) visit(ColumnInfo{"spin_rate", "rad/s^2", Role::state}, spin_rate);
    if (has(Field::color)) visit(ColumnInfo{"color", "", Role::state}, color);
    if (has(Field::potential)) visit(ColumnInfo{"potential", "J/kg", Role::diagnostic}, potential);
    // State: the next decomposition is computed from it, so a restart must see the same numbers.
    if (has(Field::work)) visit(ColumnInfo{"work", "", Role::state}, work);
    if (has(Field::origin)) visit(ColumnInfo{"origin", "", Role::state}, origin);
    if (has(Field::slow_acceleration))
      visit(ColumnInfo{"slow_acceleration", "m/s^2", Role::state}, slow_acceleration);
  }
  template <class Visitor>
  void for_each_column(Visitor&& visit) const {
    const_cast<ParticleSet*>(this)->for_each_column(
        [&](const ColumnInfo& info, auto& column) { visit(info, std::as_const(column)); });
  }

  /// Dataset name of an optional field, and the field of a name (for readers).
  [[nodiscard]] static std::string_view name_of(Field field);
  [[nodiscard]] static bool field_of(std::string_view name, Field& field);

 private:
  /// Both permute overloads: the columns, then the row bookkeeping.
  template <class Index>
  void permute_rows(std::span<const Index> order, std::span<std::byte> lent);

  std::array<bool, static_cast<std::size_t>(Field::count_)> enabled_{};
  std::uint64_t rows_version_ = 0;
  std::uint64_t permutation_version_ = 0;
  bool track_permutations_ = false;
  std::vector<std::uint32_t> last_permutation_;
};

}  // namespace gravel::particles
