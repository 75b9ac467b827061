// Point 6: no heap allocation in 100,000 steps of each of the six techniques, in float and
// double. Two independent checks: this program counts every allocation
// (tools/common/allocation_counter.hpp: operator new and, outside AddressSanitizer builds,
// malloc/calloc/realloc), and it is
// compiled with EIGEN_RUNTIME_NO_MALLOC so that any Eigen allocation while forbidden aborts.
#define EIGEN_RUNTIME_NO_MALLOC
#include <gtest/gtest.h>

#include <cstdlib>

#include "allocation_counter.hpp"
#include "firmware_test_support.hpp"
#include "test_support.hpp"
#include "vse/estimator/techniques.hpp"

namespace {

using namespace vse::estimator;
using vse::tools::kCountsMalloc;
long allocations() {
  return vse::tools::allocationCount();
}

template <typename Filter, bool kAdaptBoth>
long allocationsIn100kSteps() {
  using T = typename Filter::Scalar;
  static Filter filter{
      vse::test::defaultConfigAdapting(kAdaptBoth)};  // static storage, as on an ECU
  filter.reset();
  const long before = allocations();
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 100000; ++k) {
    // Exercise every path: full, partial and missing measurements, outliers, bad input.
    const double t = 0.01 * k;
    typename Filter::Input u(T(0.02 * std::sin(t)),
                             T(k % 997 == 0 ? NAN : 0.5 * std::cos(0.3 * t)));
    typename Filter::Measurement y;
    y.value << T(30.0 + std::sin(0.1 * t)), T(0.02 * std::sin(t)),
        T(k % 503 == 0 ? 80.0 : 0.5 * std::sin(t));
    y.present = static_cast<std::uint8_t>((k % 50 < 45) ? 0b111 : (k % 7));
    filter.step(u, y);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(filter.state().allFinite());
  return allocations() - before;
}

template <typename Filter>
class NoAllocation : public ::testing::Test {};
using AllTechniques =
    ::testing::Types<FixedEkf<double>, CmRaekf<double>, MlpRaekf<double>, FixedUkf<double>,
                     CmRaukf<double>, MlpRaukf<double>, FixedEkf<float>, CmRaekf<float>,
                     MlpRaekf<float>, FixedUkf<float>, CmRaukf<float>, MlpRaukf<float>>;
TYPED_TEST_SUITE(NoAllocation, AllTechniques);

TYPED_TEST(NoAllocation, HundredThousandSteps) {
  EXPECT_EQ((allocationsIn100kSteps<TypeParam, false>()), 0) << "adapting Q";
  EXPECT_EQ((allocationsIn100kSteps<TypeParam, true>()), 0) << "adapting Q and R";
  EXPECT_LT(sizeof(TypeParam), 4096u) << "filter objects stay under 4 KiB";
  std::printf("sizeof = %zu bytes\n", sizeof(TypeParam));
}

// Issue 4 point 6: the firmware loop on the in-memory bus, 100,000 iterations after start-up:
// decode and E2E-check the sensor frames, step, encode and send, with sensor gaps, bad frames
// and a bus that goes down, and not one heap allocation.
template <typename Filter>
long allocationsIn100kLoopIterations() {
  using Bus = vse::hal::MemoryBus<64>;
  static Bus bus;
  static vse::hal::ManualClock clock;
  static vse::app::FirmwareLoop<Bus, vse::hal::ManualClock, Filter> loop(
      bus, clock, vse::app::LoopConfig{}, defaultConfig(), {});
  static vse::test::SteadyTurn car;
  const long before = allocations();
  Eigen::internal::set_is_malloc_allowed(false);
  vse::hal::CanFrame sent;
  for (int k = 0; k < 100000; ++k) {
    const std::int64_t t = std::int64_t{k} * 10 * vse::test::kMs;
    car.yaw_rate = 0.2 * std::sin(0.01 * k);
    const bool imu_gap = k % 1000 >= 900;
    car.send(bus, t, true, !imu_gap, k % 3000 < 2900);
    if (k % 777 == 0) {
      vse::hal::CanFrame junk = car.encoder.imu(0.1, 1.0, 0.0);
      junk.data[3] ^= 0xFF;  // bad CRC
      bus.inject(junk, t);
    }
    bus.setState(k % 5000 < 4990 ? vse::hal::BusState::kUp : vse::hal::BusState::kDown);
    clock.sleepUntil(t + 5 * vse::test::kMs);
    loop.cycle();
    while (bus.takeSent(sent)) {
    }
  }
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_TRUE(loop.counters().balanced());
  EXPECT_EQ(loop.counters().steps, 100000u);
  EXPECT_GT(loop.counters().rejectedTotal(), 100u);
  EXPECT_TRUE(std::isfinite(loop.last().vx));
  return allocations() - before;
}

template <typename Filter>
class NoAllocationInLoop : public ::testing::Test {};
using LoopTechniques =
    ::testing::Types<MlpRaekf<double>, MlpRaekf<float>, MlpRaukf<double>, FixedEkf<float>>;
TYPED_TEST_SUITE(NoAllocationInLoop, LoopTechniques);

TYPED_TEST(NoAllocationInLoop, HundredThousandIterations) {
  EXPECT_EQ(allocationsIn100kLoopIterations<TypeParam>(), 0);
}

TEST(NoAllocationHook, CountsWhatItShould) {
  long before = allocations();
  int* volatile p = new int(3);  // volatile: the pair must not be elided
  delete p;
  EXPECT_GE(allocations() - before, 1);
  before = allocations();
  void* volatile m = std::malloc(16);
  std::free(m);
  EXPECT_EQ(allocations() - before, kCountsMalloc ? 1 : 0);
}

}  // namespace
