// contact: the histories <-> checkpoint extras (two arrays: ids and ages, spring state), so a restart
// continues every contact where it was.
#pragma once

#include <vector>

#include "gravel/contact/pair_list.hpp"
#include "gravel/io/named_array.hpp"

namespace gravel::contact {

inline constexpr const char* kContactIds = "contact_ids";  // uint64 [rows, 3]: id_a, id_b, age
inline constexpr const char* kContactSprings =
    "contact_springs";  // double [rows, 11]: S, n_old, theta_r, theta_t, energy

[[nodiscard]] std::vector<io::NamedArray> history_arrays(const std::vector<Entry>& entries);
/// The entries of the two arrays among `extras` (none if absent). Throws IoError if their rows disagree.
[[nodiscard]] std::vector<Entry> histories_of(const std::vector<io::NamedArray>& extras,
                                              const std::string& path);

}  // namespace gravel::contact
