// The firmware starts its filter from the first measured speed and raises the R floors to its
// signals' quantisation with FilterCore::restartFrom and raiseMeasurementFloors, instead of
// configuring a copy of the whole configuration (704 B it no longer holds): the same filter, bit
// for bit, as one configured with those values, for every technique in float and double.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>

#include "test_support.hpp"
#include "vse/estimator/techniques.hpp"

namespace {

using namespace vse::estimator;

template <typename F>
class FilterRestart : public ::testing::Test {};

using Techniques =
    ::testing::Types<FixedEkf<double>, CmRaekf<double>, MlpRaekf<double>, FixedUkf<double>,
                     CmRaukf<double>, MlpRaukf<double>, FixedEkf<float>, CmRaekf<float>,
                     MlpRaekf<float>, FixedUkf<float>, CmRaukf<float>, MlpRaukf<float>>;
TYPED_TEST_SUITE(FilterRestart, Techniques);

template <typename F>
bool sameBits(const F& a, const F& b) {
  const auto xa = a.state(), xb = b.state();
  const auto pa = a.covariance(), pb = b.covariance();
  const auto ra = a.measurementNoise(), rb = b.measurementNoise();
  return std::memcmp(xa.data(), xb.data(), sizeof xa) == 0 &&
         std::memcmp(pa.data(), pb.data(), sizeof pa) == 0 &&
         std::memcmp(ra.data(), rb.data(), sizeof ra) == 0;
}

TYPED_TEST(FilterRestart, RestartFromAndRaisedFloorsAreConfiguringThoseValues) {
  using F = TypeParam;
  using T = typename F::Scalar;
  FilterConfig c = vse::test::defaultConfigAdapting(true);  // R adapted, so its floors act
  constexpr double kSpeed = 23.4;                           // m/s
  // Above the defaults for the yaw rate and ay (and above R0's yaw rate), below for the speed.
  const std::array<double, 3> floors = {1e-9, 3e-4, 2e-3};
  FilterConfig configured = c;
  configured.x0[0] = kSpeed;
  for (std::size_t i = 0; i < floors.size(); ++i)
    configured.bounds.r_floor[i] = std::max(c.bounds.r_floor[i], floors[i]);

  F expected(configured);
  F f(c);
  f.raiseMeasurementFloors(floors);
  f.restartFrom(0, kSpeed);
  ASSERT_TRUE(sameBits(expected, f)) << "after the start";
  for (int k = 0; k < 400; ++k) {
    const double r = 0.02 + 0.15 * std::sin(0.03 * k);  // rad/s
    const typename F::Input u(T(0.0015 + 0.01 * std::sin(0.03 * k)), T(0.3));
    typename F::Measurement y;
    y.value << T(kSpeed + 0.01 * k), T(r), T(kSpeed * r);
    y.present = 0b111;
    expected.step(u, y);
    f.step(u, y);
    ASSERT_TRUE(sameBits(expected, f)) << "step " << k;
  }
  // The floors held where they were raised: R's yaw-rate row never went below 3e-4 rad^2/s^2.
  EXPECT_GE(f.measurementNoise()(1, 1), T(3e-4));
  EXPECT_EQ(f.limits().r_floor[1], T(3e-4));
  f.reset();
  expected.reset();
  EXPECT_TRUE(sameBits(expected, f)) << "a reset returns to the moved initial state";
  EXPECT_EQ(static_cast<double>(f.state()(0)), static_cast<double>(T(kSpeed)));
}

// Every way to restart a running filter forgets what its last step left: the UKF draws its first
// sigma points from the factor of P that the previous step's health check computed, which a
// restart must not reuse.
TYPED_TEST(FilterRestart, EveryRestartStartsAfreshFromTheNewCovariance) {
  using F = TypeParam;
  using T = typename F::Scalar;
  const FilterConfig c = vse::test::defaultConfigAdapting(true);
  constexpr double kSpeed = 23.4;  // m/s
  const std::array<double, 3> floors = {1e-9, 3e-4, 2e-3};
  const auto input = [](int k) {
    return typename F::Input(T(0.0015 + 0.01 * std::sin(0.03 * k)), T(0.3));
  };
  const auto measurement = [](int k) {
    const double r = 0.02 + 0.15 * std::sin(0.03 * k);  // rad/s
    typename F::Measurement y;
    y.value << T(kSpeed + 0.01 * k), T(r), T(kSpeed * r);
    y.present = 0b111;
    return y;
  };
  enum class Restart { kReset, kConfigure, kRestartFrom, kRaiseFloors };
  for (const Restart how :
       {Restart::kReset, Restart::kConfigure, Restart::kRestartFrom, Restart::kRaiseFloors}) {
    const auto restart = [&](F& g) {
      switch (how) {
        case Restart::kReset:
          g.reset();
          break;
        case Restart::kConfigure:
          g.configure(c);
          break;
        case Restart::kRestartFrom:
          g.restartFrom(0, kSpeed);
          break;
        case Restart::kRaiseFloors:
          g.raiseMeasurementFloors(floors);
          break;
      }
    };
    F fresh(c);
    restart(fresh);
    F running(c);
    for (int k = 0; k < 200; ++k) running.step(input(k), measurement(k));
    restart(running);
    ASSERT_TRUE(sameBits(fresh, running)) << "restart " << static_cast<int>(how);
    for (int k = 0; k < 5; ++k) {
      fresh.step(input(k), measurement(k));
      running.step(input(k), measurement(k));
      ASSERT_TRUE(sameBits(fresh, running))
          << "restart " << static_cast<int>(how) << ", step " << k;
    }
  }
}

}  // namespace
