// Sine, cosine and arctangent from the basic IEEE operations alone (+, -, *, / and comparisons),
// so that the estimator computes the same bits on every platform. libm's sin, cos and atan2
// round differently in the last bit for some arguments on glibc's x86-64, aarch64 and armhf
// builds and on newlib; everything else the estimator computes is the basic operations and sqrt,
// which IEEE 754 rounds exactly, and the builds neither contract a * b + c nor use Eigen's SIMD
// (docs/targets.md, "Same results everywhere"). Each is within a few ulp of the exact value on
// its domain (below; tests/portable_math_test.cpp), and cheaper than newlib's on a Cortex-M4F.
#pragma once

#include <cmath>
#include <limits>
#include <numbers>
#include <type_traits>

namespace vse::model::portable {

namespace detail {

// Taylor coefficients in T, rounded once at compile time (a conversion from double at run time
// would be a software call on a single-precision FPU). Terms kept: the first left out is below
// 2e-18 (double) or 7e-10 (float) at |x| = pi/2.
template <typename T, int N>
struct Terms {
  T c[N];
};

// (-1)^k / (2k+P)!, k < N: the Taylor coefficients of sin (P = 1) and cos (P = 0).
template <typename T, int N, int P>
constexpr Terms<T, N> alternatingFactorialTerms() {
  Terms<T, N> t{};
  double factorial = 1.0;  // (2k+P)!, exact in double up to 22!
  for (int k = 0; k < N; ++k) {
    if (k > 0) factorial *= (2.0 * k + P - 1.0) * (2.0 * k + P);
    t.c[k] = T((k % 2 == 0 ? 1.0 : -1.0) / factorial);
  }
  return t;
}

// sin to x^21 (double) or x^13 (float), cos to x^22 or x^14.
template <typename T>
inline constexpr auto kSinTerms =
    alternatingFactorialTerms<T, std::is_same_v<T, float> ? 7 : 11, 1>();
template <typename T>
inline constexpr auto kCosTerms =
    alternatingFactorialTerms<T, std::is_same_v<T, float> ? 8 : 12, 0>();

// (-1)^k / (2k+1), to w^29 (double) or w^15 (float).
template <typename T>
inline constexpr auto kAtanTerms = [] {
  constexpr int n = std::is_same_v<T, float> ? 8 : 15;
  Terms<T, n> t{};
  for (int k = 0; k < n; ++k) t.c[k] = T((k % 2 == 0 ? 1.0 : -1.0) / (2.0 * k + 1.0));
  return t;
}();

// sum_k c[k] s^k, in Horner form.
template <typename T, typename C, int N>
[[gnu::always_inline]] inline T horner(const Terms<C, N>& t, const T& s) {
  T sum = T(t.c[N - 1]);
  for (int k = N - 2; k >= 0; --k) sum = T(t.c[k]) + s * sum;
  return sum;
}

// atan(z) for 0 <= z <= 1. Above tan(pi/12), atan(z) = pi/6 + atan((z sqrt 3 - 1) / (sqrt 3 + z)),
// which brings the argument to |w| <= tan(pi/12) = 0.268; there the series w - w^3/3 + ... is
// kept to the first term below 2^-53 (double) or 2^-24 (float) of w.
template <typename T>
T atanUnit(T z) {
  constexpr T kSqrt3 = T(1.7320508075688772935);
  constexpr T kTanPiOver12 = T(0.26794919243112270647);
  T base = T(0);
  if (z > kTanPiOver12) {
    z = (z * kSqrt3 - T(1)) / (kSqrt3 + z);
    base = T(std::numbers::pi / 6.0);
  }
  return base + z * horner(kAtanTerms<T>, z * z);
}

// The coefficients' type: float for float, double for double and for the automatic
// differentiation the Jacobian tests run the model in.
template <typename T>
using Coefficient = std::conditional_t<std::is_same_v<T, float>, float, double>;

}  // namespace detail

// sin(x) and cos(x) of the model's road-wheel angle, clamped to ModelOptions::max_steering_angle
// (1 rad by default, below pi/2): within 2 ulp (float) or 4 ulp (double) of the exact value, and
// cos within 4 epsilon absolute near pi/2, where it nears 0.
template <typename T>
T sin(T x) {
  return x * detail::horner(detail::kSinTerms<detail::Coefficient<T>>, T(x * x));
}

template <typename T>
T cos(T x) {
  return detail::horner(detail::kCosTerms<detail::Coefficient<T>>, T(x * x));
}

// atan2(y, x) within 3 ulp (float) or 6 ulp (double) of the exact value, with std::atan2's
// quadrants, signed zeros and infinities; NaN if either is NaN.
template <typename T>
T atan2(T y, T x) {
  constexpr T kPi = T(std::numbers::pi);
  constexpr T kHalfPi = T(std::numbers::pi / 2.0);
  if (std::isnan(x) || std::isnan(y)) return std::numeric_limits<T>::quiet_NaN();
  const T ax = std::fabs(x);
  const T ay = std::fabs(y);
  T a;
  if (std::isinf(ax) && std::isinf(ay)) {
    a = T(std::numbers::pi / 4.0);
  } else if (ay > ax) {
    a = kHalfPi - detail::atanUnit(ax / ay);  // ax / ay is +0 when only ay is infinite
  } else if (ay == T(0)) {
    a = T(0);  // atan2(+-0, x): +-0 for x >= +0, +-pi for x <= -0, as std::atan2
  } else {
    a = detail::atanUnit(ay / ax);
  }
  if (std::signbit(x)) a = ay == T(0) ? kPi : kPi - a;
  return std::signbit(y) ? -a : a;
}

}  // namespace vse::model::portable
