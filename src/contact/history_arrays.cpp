#include "history_arrays.hpp"

#include "gravel/core/error.hpp"

namespace gravel::contact {

std::vector<io::NamedArray> history_arrays(const std::vector<Entry>& entries) {
  std::vector<std::uint64_t> ids;
  std::vector<double> springs;
  ids.reserve(3 * entries.size());
  springs.reserve(11 * entries.size());
  for (const Entry& e : entries) {
    const dem::History& h = e.history;
    ids.insert(ids.end(), {e.id_a, e.id_b, h.age});
    springs.insert(springs.end(), {h.shear.x(), h.shear.y(), h.shear.z(), h.normal_old.x(), h.normal_old.y(),
                                   h.normal_old.z(), h.roll.x(), h.roll.y(), h.roll.z(), h.twist, h.energy});
  }
  return {io::NamedArray{kContactIds, "", 3, std::move(ids)},
          io::NamedArray{kContactSprings, "", 11, std::move(springs)}};
}

std::vector<Entry> histories_of(const std::vector<io::NamedArray>& extras, const std::string& path) {
  const std::vector<std::uint64_t>* ids = nullptr;
  const std::vector<double>* springs = nullptr;
  for (const auto& e : extras) {
    if (e.name == kContactIds && e.components == 3) ids = std::get_if<std::vector<std::uint64_t>>(&e.values);
    if (e.name == kContactSprings && e.components == 11)
      springs = std::get_if<std::vector<double>>(&e.values);
  }
  if (!ids && !springs) return {};
  if (!ids || !springs || ids->size() / 3 != springs->size() / 11)
    throw IoError(path + ": checkpoint contact histories are incomplete (" + kContactIds + " and " +
                  kContactSprings + " must have the same rows).");
  std::vector<Entry> out(ids->size() / 3);
  for (std::size_t k = 0; k < out.size(); ++k) {
    const std::uint64_t* i = &(*ids)[3 * k];
    const double* s = &(*springs)[11 * k];
    Entry& e = out[k];
    e.id_a = i[0], e.id_b = i[1];
    e.history.age = static_cast<std::uint32_t>(i[2]);
    e.history.shear = Vec3(s[0], s[1], s[2]);
    e.history.normal_old = Vec3(s[3], s[4], s[5]);
    e.history.roll = Vec3(s[6], s[7], s[8]);
    e.history.twist = s[9];
    e.history.energy = s[10];
  }
  return out;
}

}  // namespace gravel::contact
