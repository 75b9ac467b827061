// The input decoder's rate plausibility (vse/app/input_decoder.hpp), on vse's own steering frame
// (10 ms cycle): a handwheel angle further from the last accepted one than 2500 deg/s allows is
// refused under kRate and latches nothing; a real steering rate passes; a value that stays
// jumped is followed after kRateReanchor refusals; after kRateReferenceAge anything in range is
// taken; a quantity without a limit (ax) is never refused for its rate.
#include <gtest/gtest.h>

#include <cstdint>

#include "sensor_frames.hpp"
#include "vse/app/input_decoder.hpp"

namespace {

using vse::app::InputDecoder;
using vse::app::Quantity;
using vse::app::RejectReason;
constexpr double kDeg = vse::app::kDegToRad;
constexpr std::int64_t kMs = 1'000'000;

class InputDecoderRate : public ::testing::Test {
 protected:
  InputDecoder decoder{vse::app::vseInputProtocol()};
  vse::app::FrameCounters counters;
  vse::tools::SensorFrameEncoder car;
  std::int64_t t = 1'000 * kMs;

  // The handwheel at `deg` degrees `after_ms` after the previous frame.
  vse::app::FrameVerdict steer(double deg, std::int64_t after_ms = 10) {
    t += after_ms * kMs;
    return decoder.process(car.steering(deg * kDeg), t, counters);
  }
  double handwheelDeg() const { return decoder.sample(Quantity::kSteeringWheelAngle).value / kDeg; }
};

TEST_F(InputDecoderRate, AJumpNoHandwheelCanMakeIsRefusedAndLatchesNothing) {
  ASSERT_TRUE(steer(10.0).accepted);
  EXPECT_TRUE(steer(30.0).accepted) << "20 deg in 10 ms: 2000 deg/s, within the limit";
  const vse::app::FrameVerdict v = steer(90.0);  // 60 deg in 10 ms: 6000 deg/s
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.reason, RejectReason::kRate);
  EXPECT_NEAR(handwheelDeg(), 30.0, 0.1) << "the refused value is not latched";
  EXPECT_TRUE(steer(35.0).accepted) << "a spike costs its own frame only";
  // 60 deg over 30 ms (three lost frames) is 2000 deg/s: the time since the last accepted value
  // counts, not the frame's cycle.
  EXPECT_TRUE(steer(95.0, 30).accepted);
  EXPECT_EQ(counters.rejectedFor(RejectReason::kRate), 1u);
  EXPECT_TRUE(counters.balanced());
}

TEST_F(InputDecoderRate, ABurstIsJudgedOverOneCycleAndAStuckJumpIsFollowed) {
  ASSERT_TRUE(steer(0.0).accepted);
  EXPECT_TRUE(steer(20.0, 1).accepted) << "1 ms after: judged over the 10 ms cycle (2000 deg/s)";
  for (int i = 0; i < vse::app::kRateReanchor; ++i) {
    EXPECT_EQ(steer(200.0).reason, RejectReason::kRate) << i;
  }
  EXPECT_TRUE(steer(200.0).accepted) << "the value stayed: it is followed, not locked out";
  EXPECT_NEAR(handwheelDeg(), 200.0, 0.1);
  EXPECT_TRUE(steer(-300.0, vse::app::kRateReferenceAge / kMs + 1).accepted)
      << "nothing recent to compare with";
  EXPECT_EQ(counters.rejectedFor(RejectReason::kRate),
            static_cast<std::uint32_t>(vse::app::kRateReanchor));
}

TEST_F(InputDecoderRate, AnInputWithoutALimitIsNeverRefusedForItsRate) {
  auto imu = [&](double ax) {
    t += 10 * kMs;
    return decoder.process(car.imu(0.0, 0.0, ax), t, counters);
  };
  ASSERT_TRUE(imu(-8.0).accepted);
  EXPECT_TRUE(imu(8.0).accepted) << "ax has no limit by default";
  vse::app::InputPlausibility limited;
  limited.max_rate[static_cast<int>(Quantity::kLongitudinalAccel)] = 100.0;  // m/s^3
  InputDecoder strict(vse::app::vseInputProtocol(), 3, limited);
  vse::tools::SensorFrameEncoder other;
  ASSERT_TRUE(strict.process(other.imu(0.0, 0.0, 0.0), t, counters).accepted);
  EXPECT_TRUE(strict.process(other.imu(0.0, 0.0, 0.9), t + 10 * kMs, counters).accepted);
  EXPECT_EQ(strict.process(other.imu(0.0, 0.0, 3.0), t + 20 * kMs, counters).reason,
            RejectReason::kRate);
}

}  // namespace
