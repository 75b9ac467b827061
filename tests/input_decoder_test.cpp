// The input decoder's rate plausibility (vse/app/input_decoder.hpp), on vse's own steering and
// IMU frames (10 ms cycle): a handwheel angle further from the last accepted one than 2500 deg/s
// allows is refused under kRate and latches nothing; a real steering rate passes; a value that
// stays jumped is followed after kRateReanchor refusals, garbage between real frames never is;
// after kRateReferenceAge anything in range is taken; a yaw rate that jumps is refused with the
// ax of its frame; a quantity without a limit (ax) is never refused for its rate. And the flood
// check, on the steering frame made unprotected: a second sender on its id gets the message
// refused until it stops; a sender's stall and catch-up does not.
#include <gtest/gtest.h>

#include <cstdint>
#include <type_traits>

#include "sensor_frames.hpp"
#include "vse/app/input_decoder.hpp"

namespace {

using vse::app::InputDecoder;
using vse::app::Quantity;
using vse::app::RejectReason;
constexpr double kDeg = vse::app::kDegToRad;
// The decoder refers to its protocol table, it does not hold a copy (docs/history.md: 584 B of an
// ECU's RAM), so a temporary table does not compile.
static_assert(sizeof(InputDecoder) < sizeof(vse::app::InputProtocol));
static_assert(!std::is_constructible_v<InputDecoder, vse::app::InputProtocol&&>);
static_assert(std::is_constructible_v<InputDecoder, const vse::app::InputProtocol&>);
// A float firmware latches float, in 16 bytes an input (the time first; 24 in double).
static_assert(sizeof(vse::app::LatchedSample<float>) == 16);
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

TEST_F(InputDecoderRate, GarbageBetweenRealFramesNeverTakesTheLatch) {
  // Garbage outnumbering the real frames, in runs longer than kRateReanchor: its values do not
  // lie within the rate of one another, so none of them re-anchors the check.
  const double garbage[] = {200.0, -150.0, 400.0, 90.0, -420.0, 310.0, -60.0, 150.0};
  int refused = 0;
  for (int cycle = 0; cycle < 20; ++cycle) {
    EXPECT_TRUE(steer(10.0 + 0.5 * cycle).accepted) << "real frame of cycle " << cycle;
    for (int i = 0; i <= vse::app::kRateReanchor; ++i, ++refused) {
      EXPECT_EQ(steer(garbage[(cycle + 3 * i) % 8], 2).reason, RejectReason::kRate)
          << "cycle " << cycle << ", garbage " << i;
    }
    EXPECT_NEAR(handwheelDeg(), 10.0 + 0.5 * cycle, 0.1);
  }
  EXPECT_EQ(counters.rejectedFor(RejectReason::kRate), static_cast<std::uint32_t>(refused));
}

TEST_F(InputDecoderRate, AYawRateJumpIsRefusedWithTheAxOfItsFrame) {
  auto imu = [&](double yaw_rate, double ax) {
    t += 10 * kMs;
    return decoder.process(car.imu(yaw_rate, 0.0, ax), t, counters);
  };
  ASSERT_TRUE(imu(0.3, 1.0).accepted);
  EXPECT_TRUE(imu(0.45, 1.0).accepted) << "15 rad/s^2, within the default 20";
  EXPECT_EQ(imu(0.8, -6.0).reason, RejectReason::kRate) << "35 rad/s^2";
  EXPECT_NEAR(decoder.sample(Quantity::kLongitudinalAccel).value, 1.0, 0.01)
      << "the refused frame's ax is not latched either";
  EXPECT_NEAR(decoder.sample(Quantity::kYawRate).value, 0.45, 0.01);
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

constexpr int kFlood = static_cast<int>(vse::app::kFloodCycles);

class InputDecoderFlood : public ::testing::Test {
 protected:
  static vse::app::InputProtocol unprotectedSteering(const vse::can::MessageDef& steering) {
    vse::app::InputProtocol p = vse::app::vseInputProtocol();
    p.messages[0].message = &steering;
    return p;
  }
  vse::can::MessageDef steering = [] {
    vse::can::MessageDef m = vse::protocol::kVseSteering;
    m.protection = vse::can::Protection::kNone;
    return m;
  }();
  vse::app::InputProtocol protocol = unprotectedSteering(steering);
  InputDecoder decoder{protocol};
  vse::app::FrameCounters counters;
  vse::tools::SensorFrameEncoder car;
  std::int64_t t = 1'000 * kMs;

  vse::app::FrameVerdict at(std::int64_t time_ns, double deg) {
    return decoder.process(car.steering(deg * kDeg), time_ns, counters);
  }
};

TEST_F(InputDecoderFlood, ASecondSenderGetsTheMessageRefusedUntilItStops) {
  for (int k = 0; k < 200; ++k, t += 10 * kMs) ASSERT_TRUE(at(t, 5.0).accepted) << k;
  // A second sender at the same 10 ms cycle, 5 ms out of phase, with plausible values: one
  // frame alone cannot give it away, their rate of arrival does.
  int first_refused = -1;
  for (int k = 0; k < 100; ++k, t += 10 * kMs) {
    const vse::app::FrameVerdict own = at(t, 5.0);
    const vse::app::FrameVerdict other = at(t + 5 * kMs, 6.0);
    if (first_refused >= 0) {
      EXPECT_FALSE(own.accepted || other.accepted) << "cycle " << k;
    } else if (!own.accepted || !other.accepted) {
      first_refused = k;
    }
  }
  EXPECT_GE(first_refused, 0);
  EXPECT_LE(first_refused, kFlood * 4 / 3 + 1) << "at twice the rate the bucket gains 0.75 "
                                                  "cycles a cycle";
  // The second sender stops: the car's own frames are taken again once the bucket has drained
  // to half (at 0.25 cycles a cycle).
  int back = -1;
  for (int k = 0; k < 4 * kFlood && back < 0; ++k, t += 10 * kMs) {
    if (at(t, 5.0).accepted) back = k;
  }
  EXPECT_GE(back, 2 * kFlood - 5);
  EXPECT_LE(back, 2 * kFlood + 5);
  EXPECT_EQ(counters.rejectedFor(RejectReason::kFlood), counters.rejectedTotal());
}

TEST_F(InputDecoderFlood, ASendersStallAndTheBurstThatCatchesUpAreNotAFlood) {
  for (int k = 0; k < 100; ++k, t += 10 * kMs) ASSERT_TRUE(at(t, 5.0).accepted) << k;
  // kFloodCycles - 1 cycles without a frame, then as many frames within a few ms, then the
  // cycle again.
  const int stall = kFlood - 1;
  t += stall * 10 * kMs;
  for (int k = 0; k < stall; ++k) EXPECT_TRUE(at(t + k * 100'000, 5.0).accepted) << k;
  for (int k = 0; k < 100; ++k) EXPECT_TRUE(at(t += 10 * kMs, 5.0).accepted) << k;
  EXPECT_EQ(counters.rejectedTotal(), 0u);
}

}  // namespace
