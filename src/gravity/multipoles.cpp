#include "gravel/gravity/multipoles.hpp"

#include <cmath>
#include <vector>

namespace gravel::gravity {
namespace {

double factorial(int n) {
  double f = 1.0;
  for (int k = 2; k <= n; ++k) f *= k;
  return f;
}
double double_factorial(int n) {  // n!! for odd n >= -1
  double f = 1.0;
  for (int k = n; k > 1; k -= 2) f *= k;
  return f;
}
double binomial(int n, int k) {
  return factorial(n) / (factorial(k) * factorial(n - k));
}

template <class F>
void for_each_monomial(int n, F&& f) {
  for (int a = n; a >= 0; --a)
    for (int b = n - a; b >= 0; --b) f(a, b, n - a - b);
}

/// Everything that does not depend on the cell, computed once: monomial indices, the terms of the moment
/// shift, and the linear map from raw moments to the coefficients of P'_n = (-1)^n/n! traceless(M^(n)).x^n.
struct Tables {
  int index[5][5][5];                      // storage slot of monomial (a, b, c), -1 if not degree 2..4
  int exponent[terms::n_coefficients][3];  // the inverse
  struct ShiftTerm {
    int target, source;  // source = -1: the child's mass (degree 0)
    double weight;       // C(alpha, beta)
    int power[3];        // d^(alpha - beta)
  };
  std::vector<ShiftTerm> shift;
  double detrace[terms::n_coefficients][terms::n_coefficients] = {};  // P' coefficient k from raw moment l

  Tables() {
    for (auto& p : index)
      for (auto& q : p)
        for (int& r : q) r = -1;
    int slot = 0;
    for (int n = 2; n <= 4; ++n)
      for_each_monomial(n, [&](int a, int b, int c) {
        index[a][b][c] = slot;
        exponent[slot][0] = a, exponent[slot][1] = b, exponent[slot][2] = c;
        ++slot;
      });
    // sum m (s + d)^alpha = sum_{beta <= alpha} C(alpha, beta) d^(alpha-beta) M^beta; |beta| = 1 vanishes
    // (moments about the child's centre of mass), |beta| = 0 is the child's mass.
    for (int t = 0; t < terms::n_coefficients; ++t) {
      const int* e = exponent[t];
      for (int i = 0; i <= e[0]; ++i)
        for (int j = 0; j <= e[1]; ++j)
          for (int k = 0; k <= e[2]; ++k) {
            const int degree = i + j + k;
            if (degree == 1) continue;
            shift.push_back({t,
                             degree == 0 ? -1 : index[i][j][k],
                             binomial(e[0], i) * binomial(e[1], j) * binomial(e[2], k),
                             {e[0] - i, e[1] - j, e[2] - k}});
          }
    }
    // P_n(x) = sum_k alpha_{n,k} r^(2k) (tr^k M^(n)) . x^(n-2k), the traceless projection, with
    // alpha_{n,k} = n! / (2^k k! (n-2k)!) (-1)^k (2n-2k-1)!! / (2n-1)!!; here as a matrix on raw moments.
    for (int n = 2; n <= 4; ++n) {
      const double sign = (n % 2 ? -1.0 : 1.0) / factorial(n);
      for (int k = 0; 2 * k <= n; ++k) {
        const int m = n - 2 * k;
        const double alpha = factorial(n) / (std::pow(2.0, k) * factorial(k) * factorial(m)) *
                             (k % 2 ? -1.0 : 1.0) * double_factorial(2 * n - 2 * k - 1) /
                             double_factorial(2 * n - 1);
        for_each_monomial(m, [&](int a, int b, int c) {
          const double contraction = factorial(m) / (factorial(a) * factorial(b) * factorial(c));
          // (tr^k M)_beta = sum_{|gamma| = k} k!/gamma! M_{beta + 2 gamma}, times r^(2k) = sum k!/delta! x^(2
          // delta)
          for_each_monomial(k, [&](int ga, int gb, int gc) {
            const double trace = factorial(k) / (factorial(ga) * factorial(gb) * factorial(gc));
            const int raw = index[a + 2 * ga][b + 2 * gb][c + 2 * gc];
            for_each_monomial(k, [&](int da, int db, int dc) {
              const double r2k = factorial(k) / (factorial(da) * factorial(db) * factorial(dc));
              const int out = index[a + 2 * da][b + 2 * db][c + 2 * dc];
              detrace[out][raw] += sign * alpha * contraction * trace * r2k;
            });
          });
        });
      }
    }
  }
};

const Tables& tables() {
  static const Tables t;
  return t;
}

}  // namespace

void add_particle(RawMoments& moments, double m, const double s[3]) {
  const double x = s[0], y = s[1], z = s[2];
  const double xx = x * x, xy = x * y, xz = x * z, yy = y * y, yz = y * z, zz = z * z;
  const double deg2[6] = {xx, xy, xz, yy, yz, zz};
  const double deg3[10] = {xx * x, xx * y, xx * z, xy * y, xy * z, xz * z, yy * y, yy * z, yz * z, zz * z};
  const double deg4[15] = {xx * xx, xx * xy, xx * xz, xx * yy, xx * yz, xx * zz, xy * yy, xy * yz,
                           xy * zz, xz * zz, yy * yy, yy * yz, yy * zz, yz * zz, zz * zz};
  for (int k = 0; k < 6; ++k) moments[terms::offset_2 + k] += m * deg2[k];
  for (int k = 0; k < 10; ++k) moments[terms::offset_3 + k] += m * deg3[k];
  for (int k = 0; k < 15; ++k) moments[terms::offset_4 + k] += m * deg4[k];
}

void add_shifted(RawMoments& moments, const RawMoments& child, double m_child, const double d[3]) {
  double power[3][5];
  for (int axis = 0; axis < 3; ++axis) {
    power[axis][0] = 1.0;
    for (int k = 1; k < 5; ++k) power[axis][k] = power[axis][k - 1] * d[axis];
  }
  for (const auto& t : tables().shift) {
    const double source = t.source < 0 ? m_child : child[t.source];
    moments[t.target] +=
        t.weight * power[0][t.power[0]] * power[1][t.power[1]] * power[2][t.power[2]] * source;
  }
}

void kernel_coefficients(const RawMoments& moments, int order, double mass, double b, float* out) {
  for (int k = 0; k < terms::n_gradient_coefficients; ++k) out[k] = 0.0f;
  if (order < 2 || !(mass > 0.0) || !(b > 0.0)) return;
  const auto& T = tables();
  double p[terms::n_coefficients] = {};
  const int top = order >= 4 ? terms::n_coefficients : order == 3 ? terms::offset_4 : terms::offset_3;
  // The map is block diagonal: degree n of P' only involves the raw moments of degree n.
  const auto degree_begin = [](int k) {
    return k < terms::offset_3 ? 0 : k < terms::offset_4 ? terms::offset_3 : terms::offset_4;
  };
  const auto degree_end = [](int k) {
    return k < terms::offset_3   ? terms::offset_3
           : k < terms::offset_4 ? terms::offset_4
                                 : terms::n_coefficients;
  };
  for (int k = 0; k < top; ++k)
    for (int l = degree_begin(k); l < degree_end(k); ++l) p[k] += T.detrace[k][l] * moments[l];
  // Q_n = P'_n / (M b^n)
  const double scale[3] = {1.0 / (mass * b * b), 1.0 / (mass * b * b * b), 1.0 / (mass * b * b * b * b)};
  for (int k = 0; k < top; ++k) p[k] *= scale[k < terms::offset_3 ? 0 : k < terms::offset_4 ? 1 : 2];
  double g[terms::n_gradient_coefficients];
  terms::gradient_coefficients(p, g);
  for (int k = 0; k < terms::gradient_coefficients_for_order(order); ++k) out[k] = static_cast<float>(g[k]);
}

void evaluate_reference(const float* coefficients, double mass, double b, int order, const double x[3],
                        double a[3], double& phi) {
  double g[terms::n_gradient_coefficients];
  for (int k = 0; k < terms::n_gradient_coefficients; ++k) g[k] = coefficients[k];
  const double r = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
  const double u[3] = {x[0] / r, x[1] / r, x[2] / r};
  double grad[3][3] = {}, value[3] = {};
  terms::field<4>(g, u[0], u[1], u[2], grad, value);
  constexpr double d[6] = {1, -1, 3, -15, 105, -945};  // (-1)^n (2n-1)!!
  const double rho = b / r;
  double s = -1.0, p = 1.0, e[3] = {0, 0, 0};
  for (int n = 2; n <= std::min(order, 4); ++n) {
    const double w = std::pow(rho, n);
    s += w * d[n + 1] * value[n - 2];
    p += w * d[n] * value[n - 2];
    for (int i = 0; i < 3; ++i) e[i] += w * d[n] * grad[n - 2][i];
  }
  const double mono = mass / (r * r);
  for (int i = 0; i < 3; ++i) a[i] = mono * (u[i] * s + e[i]);
  phi = -mass / r * p;
}

}  // namespace gravel::gravity
