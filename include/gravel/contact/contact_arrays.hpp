// contact: the candidate pairs and their histories as structure-of-arrays — one array per field, indexed
// by pair — so that the pair kernel loads eight pairs' worth of a field in one vector operation.
#pragma once

#include <cstdint>
#include <vector>

#include "gravel/dem/pair_force.hpp"

namespace gravel::contact {

struct ContactArrays {
  std::vector<std::uint32_t> a, b;  // body indices: a local, b local or a ghost; id_a < id_b
  // dem::History, field by field.
  std::vector<double> shear_x, shear_y, shear_z;
  std::vector<double> normal_x, normal_y, normal_z;  // the previous normal (0: a new contact)
  std::vector<double> roll_x, roll_y, roll_z;
  std::vector<double> twist, energy;
  std::vector<std::uint32_t> age;

  [[nodiscard]] std::size_t size() const { return a.size(); }
  void clear() { resize(0); }
  void resize(std::size_t n) {
    a.resize(n), b.resize(n);
    for (auto* v : {&shear_x, &shear_y, &shear_z, &normal_x, &normal_y, &normal_z, &roll_x, &roll_y, &roll_z,
                    &twist, &energy})
      v->resize(n);
    age.resize(n);
  }
  [[nodiscard]] dem::History history(std::size_t k) const {
    dem::History h;
    h.shear = Vec3(shear_x[k], shear_y[k], shear_z[k]);
    h.normal_old = Vec3(normal_x[k], normal_y[k], normal_z[k]);
    h.roll = Vec3(roll_x[k], roll_y[k], roll_z[k]);
    h.twist = twist[k];
    h.energy = energy[k];
    h.age = age[k];
    return h;
  }
  void set_history(std::size_t k, const dem::History& h) {
    shear_x[k] = h.shear.x(), shear_y[k] = h.shear.y(), shear_z[k] = h.shear.z();
    normal_x[k] = h.normal_old.x(), normal_y[k] = h.normal_old.y(), normal_z[k] = h.normal_old.z();
    roll_x[k] = h.roll.x(), roll_y[k] = h.roll.y(), roll_z[k] = h.roll.z();
    twist[k] = h.twist, energy[k] = h.energy, age[k] = h.age;
  }
};

}  // namespace gravel::contact
