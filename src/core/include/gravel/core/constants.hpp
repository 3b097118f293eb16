// core: physical constants and the pkdgrav unit system. SI everywhere inside gravel.
#pragma once

#include <cmath>
#include <numbers>

namespace gravel::constants {

inline constexpr double G = 6.674e-11;                 // m^3 kg^-1 s^-2 (CODATA 2018: 6.67430e-11)
inline constexpr double au = 1.495978707e11;           // m (IAU 2012, exact)
inline constexpr double solar_mass = 1.98847e30;       // kg (IAU nominal GM_sun / G)
inline constexpr double earth_mass = 5.9722e24;        // kg
inline constexpr double julian_year = 365.25 * 86400;  // s
inline constexpr double pi = std::numbers::pi;

}  // namespace gravel::constants
