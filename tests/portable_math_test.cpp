// vse/model/portable_math.hpp: the estimator's sin, cos and atan2 from the basic operations, which
// make every platform compute the same bits (the golden tests check that part). Here: they are
// accurate, in ulp of the result against a reference of higher precision (float against double;
// double against long double, which is double itself on armhf, hence the looser double bounds),
// and atan2 keeps std::atan2's quadrants, signed zeros, infinities and NaN.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "vse/model/portable_math.hpp"

namespace {

namespace portable = vse::model::portable;

// |value - reference| in units of value's type's spacing at the reference.
template <typename T>
double ulps(T value, long double reference) {
  const T r = static_cast<T>(reference);
  const T spacing = std::nextafter(std::fabs(r), std::numeric_limits<T>::infinity()) - std::fabs(r);
  return static_cast<double>(std::fabs(static_cast<long double>(value) - reference) /
                             static_cast<long double>(spacing));
}

template <typename T>
void expectSinCosWithin(double max_ulps) {
  SCOPED_TRACE(sizeof(T) == 4 ? "float" : "double");
  double worst_sin = 0.0, worst_cos = 0.0;
  for (int i = -20000; i <= 20000; ++i) {
    const T x = static_cast<T>(i) / T(20000);  // the model's road-wheel angle, |x| <= 1 rad
    const auto xl = static_cast<long double>(x);
    worst_sin = std::max(worst_sin, ulps(portable::sin(x), std::sin(xl)));
    worst_cos = std::max(worst_cos, ulps(portable::cos(x), std::cos(xl)));
  }
  EXPECT_LE(worst_sin, max_ulps);
  EXPECT_LE(worst_cos, max_ulps);
  // Up to pi/2 cos nears 0: there the bound is absolute.
  for (int i = 0; i <= 1000; ++i) {
    const T x = T(1) + static_cast<T>(i) * static_cast<T>(std::numbers::pi / 2.0 - 1.0) / T(1000);
    const auto xl = static_cast<long double>(x);
    EXPECT_NEAR(static_cast<double>(portable::cos(x)), static_cast<double>(std::cos(xl)),
                4.0 * static_cast<double>(std::numeric_limits<T>::epsilon()))
        << x;
    EXPECT_LE(ulps(portable::sin(x), std::sin(xl)), max_ulps) << x;
  }
}

TEST(PortableMath, SinAndCosOfASteeringAngleAreWithinAFewUlp) {
  expectSinCosWithin<float>(2.0);
  expectSinCosWithin<double>(4.0);
}

template <typename T>
void expectAtan2Within(double max_ulps) {
  SCOPED_TRACE(sizeof(T) == 4 ? "float" : "double");
  double worst = 0.0;
  for (int i = -300; i <= 300; ++i) {
    for (int j = -300; j <= 300; ++j) {
      // Vy of +-30 m/s, Vx from 0.01 to 60 m/s and its negative: every octant, every reduction.
      const T y = static_cast<T>(i) / T(10);
      const T x = static_cast<T>(j) / T(5) + (j >= 0 ? T(0.01) : T(-0.01));
      const long double reference =
          std::atan2(static_cast<long double>(y), static_cast<long double>(x));
      if (reference == 0.0L) {
        EXPECT_EQ(portable::atan2(y, x), T(0));
        continue;
      }
      worst = std::max(worst, ulps(portable::atan2(y, x), reference));
    }
  }
  EXPECT_LE(worst, max_ulps);
}

TEST(PortableMath, Atan2IsWithinAFewUlp) {
  expectAtan2Within<float>(3.0);
  expectAtan2Within<double>(6.0);
}

template <typename T>
void expectAtan2Specials() {
  const T inf = std::numeric_limits<T>::infinity();
  const T values[] = {T(0), -T(0), T(2), T(-2), inf, -inf};
  for (const T y : values) {
    for (const T x : values) {
      if (std::isfinite(x) && std::isfinite(y) && x != T(0) && y != T(0)) continue;  // above
      const T got = portable::atan2(y, x);
      const T want = std::atan2(y, x);
      EXPECT_EQ(got, want) << "atan2(" << y << ", " << x << ")";
      EXPECT_EQ(std::signbit(got), std::signbit(want)) << "atan2(" << y << ", " << x << ")";
    }
  }
  EXPECT_TRUE(std::isnan(portable::atan2(std::numeric_limits<T>::quiet_NaN(), T(1))));
  EXPECT_TRUE(std::isnan(portable::atan2(T(1), std::numeric_limits<T>::quiet_NaN())));
}

TEST(PortableMath, Atan2KeepsTheQuadrantsZerosAndInfinities) {
  expectAtan2Specials<float>();
  expectAtan2Specials<double>();
}

}  // namespace
