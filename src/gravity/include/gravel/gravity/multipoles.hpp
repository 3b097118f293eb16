// gravity: Cartesian multipole moments of a cell and the field they produce (orders 1..4, PHYSICS.md §4).
//
// About the cell's centre of mass (so the dipole vanishes), the potential at x (field point minus centre of
// mass, r = |x|) is
//     phi(x) = -G sum_n (-1)^n / n! P_n(x) D_n(r),   a(x) = G sum_n (-1)^n / n! [grad P_n D_n + P_n D_{n+1}
//     x],
// with D_0 = 1/r, D_{n+1} = -(2n+1) D_n / r^2 (so D_n x^n is the part of the n-th derivative of 1/r that
// survives a traceless contraction), P_0 = M, P_1 = 0, and P_n(x) = traceless(M^(n)) . x^n for n = 2..4,
// M^(n) being the n-th raw moment sum_k m_k s_k^(n) (s_k relative to the centre of mass).
//
// Made dimensionless with the cell size b (b_max) and unit vector u = x / r, rho = b / r, d_n = (-1)^n
// (2n-1)!!:
//     a = (G M / r^2) [u (-1 + sum_n rho^n d_{n+1} Q_n(u)) + sum_n rho^n d_n grad Q_n(u)],
//     phi = -(G M / r) (1 + sum_n rho^n d_n Q_n(u)),      Q_n = (-1)^n / n! P_n / (M b^n),
// which keeps every float in the kernels near 1 whatever the units. A cell stores the monomial coefficients
// of grad Q_n (terms::n_gradient_coefficients floats): what the kernels read.
#pragma once

#include <array>

#include "gravel/gravity/multipole_terms.hpp"

namespace gravel::gravity {

/// Raw moments sum m s^a s^b s^c of degrees 2..4 (monomial order of terms::monomials_n), in double.
using RawMoments = std::array<double, terms::n_coefficients>;

/// Adds a particle of mass m at offset s from the centre of mass.
void add_particle(RawMoments& moments, double m, const double s[3]);

/// Adds a child's moments (about its own centre of mass, mass m_child) shifted by d = child com - com.
void add_shifted(RawMoments& moments, const RawMoments& child, double m_child, const double d[3]);

/// The stored kernel coefficients (gradients of Q_2..Q_order; zero beyond `order`) of a cell of mass
/// `mass` and size b. A cell with b = 0 or no mass has none.
void kernel_coefficients(const RawMoments& moments, int order, double mass, double b, float* out);

/// Reference evaluation in double of the same expansion (tests; the accuracy of the float kernels):
/// acceleration and potential at x (field point minus centre of mass) per unit G.
void evaluate_reference(const float* coefficients, double mass, double b, int order, const double x[3],
                        double a[3], double& phi);

}  // namespace gravel::gravity
