// The firmware loop on the in-memory bus and a manual clock: estimates on the bus, staleness,
// partial and predict-only updates, input hold and invalidation, rejected frames by reason,
// deadline misses without catch-up bursts, bus faults, and the per-IMU-frame mode's
// equivalence with an offline replay.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <type_traits>

#include "firmware_test_support.hpp"
#include "vse/hal/candump.hpp"
#include "vse/hal/replay_bus.hpp"

namespace {

using vse::app::FirmwareLoop;
using vse::app::LoopConfig;
using vse::app::RejectReason;
using vse::app::StepTrigger;
using vse::app::UpdateMode;
using vse::hal::ManualClock;
using vse::hal::MemoryBus;
using vse::test::kMs;
namespace p = vse::protocol;

using Bus = MemoryBus<64>;
using Loop = FirmwareLoop<Bus, ManualClock, vse::estimator::MlpRaekf<double>>;
// The loop's decoder refers to the protocol table (it costs an ECU no RAM): a temporary one, which
// would not outlive the loop, does not compile.
static_assert(!std::is_constructible_v<Loop, Bus&, ManualClock&, const LoopConfig&,
                                       const vse::estimator::FilterConfig&,
                                       vse::estimator::Technique, vse::app::InputProtocol&&>);
static_assert(std::is_constructible_v<Loop, Bus&, ManualClock&, const LoopConfig&,
                                      const vse::estimator::FilterConfig&,
                                      vse::estimator::Technique, const vse::app::InputProtocol&>);
using vse::test::kMlpRaekf;

class FirmwareLoopTest : public ::testing::Test {
 protected:
  Bus bus;
  ManualClock clock{1'000 * kMs};
  vse::test::SteadyTurn car;
  vse::test::SentFrames sent;
  std::int64_t t = 1'000 * kMs;

  // One period: the car's frames at t, then the loop's cycle at t + 5 ms.
  template <typename L>
  void period(L& loop, bool steering = true, bool imu = true, bool speed = true) {
    car.send(bus, t, steering, imu, speed);
    clock.sleepUntil(t + 5 * kMs);
    loop.cycle();
    sent.collect(bus);
    t += 10 * kMs;
  }
  std::uint8_t validity(const Loop& loop) const { return loop.last().validity; }
};

TEST_F(FirmwareLoopTest, SteadyTurnGivesEstimatesOnTheBus) {
  Loop loop(bus, clock, LoopConfig{}, vse::estimator::defaultConfig(), kMlpRaekf);
  for (int k = 0; k < 300; ++k) period(loop);
  const auto vx = sent.series(p::kVseVelocity, p::vse_velocity::kVx);
  const auto r = sent.series(p::kVseYawForce, p::vse_yaw_force::kYawRate);
  const auto valid = sent.series(p::kVseStatus, p::vse_status::kValidity);
  const auto technique = sent.series(p::kVseStatus, p::vse_status::kTechnique);
  ASSERT_EQ(vx.size(), 300u);
  ASSERT_EQ(sent.frames.size(), 300u * vse::app::kOutputFrames);
  EXPECT_NEAR(vx.back(), 20.0, 0.02);
  EXPECT_NEAR(r.back(), 0.1, 2e-3);
  EXPECT_EQ(static_cast<int>(valid.back()) & 0x2F, 0x2F);  // valid, all fresh, bus ok
  EXPECT_EQ(technique.back(), 2.0);
  EXPECT_EQ(loop.last().mode, UpdateMode::kFull);
  const auto& c = loop.counters();
  EXPECT_EQ(c.received, 900u);
  EXPECT_EQ(c.accepted, 900u);
  EXPECT_TRUE(c.balanced());
  EXPECT_EQ(c.steps, 300u);
  EXPECT_EQ(c.sent, 300u * vse::app::kOutputFrames);
  // Every output frame carries a valid E2E CRC and consecutive counters.
  vse::can::E2eReceiver rx;
  int checked = 0;
  for (const auto& f : sent.frames) {
    if (f.id != p::kVseVelocity.id) continue;
    EXPECT_EQ(rx.check(p::kVseVelocity.data_id, f.data, f.len, 8).status, vse::can::E2eStatus::kOk);
    ++checked;
  }
  EXPECT_EQ(checked, 300);
}

TEST_F(FirmwareLoopTest, ImuSilenceIsStaleWithinThreeCyclesPartialThenInvalidThenRecovers) {
  Loop loop(bus, clock, LoopConfig{}, vse::estimator::defaultConfig(), kMlpRaekf);
  constexpr int kImu = 1;  // index of VSE_IMU in the input protocol
  using vse::can::E2eStatus;
  EXPECT_EQ(loop.e2eStatus(kImu, clock.now()), E2eStatus::kNotAvailable);
  for (int k = 0; k < 100; ++k) period(loop);
  ASSERT_TRUE(validity(loop) & vse::app::kValidImuFresh);
  EXPECT_EQ(loop.e2eStatus(kImu, clock.now()), E2eStatus::kOk);
  int stale_at = -1, invalid_at = -1;
  for (int k = 1; k <= 100; ++k) {  // 1 s without the IMU
    period(loop, true, false, true);
    if (stale_at < 0 && !(validity(loop) & vse::app::kValidImuFresh)) stale_at = k;
    if (invalid_at < 0 && !(validity(loop) & vse::app::kValidEstimate)) invalid_at = k;
    if (stale_at > 0) {
      EXPECT_EQ(loop.e2eStatus(kImu, clock.now()), E2eStatus::kNoNewData);
    }
    if (stale_at > 0 && k > stale_at) {
      EXPECT_EQ(loop.last().mode, UpdateMode::kPartial) << k;  // the speed is still fused
      EXPECT_TRUE(validity(loop) & vse::app::kValidInputHeld);
    }
  }
  EXPECT_GE(stale_at, 1);
  EXPECT_LE(stale_at, 3) << "stale within 3 cycles of the first missing frame";
  // ax is held for input_hold (200 ms), then the output is marked invalid.
  EXPECT_GE(invalid_at, 19);
  EXPECT_LE(invalid_at, 22);
  EXPECT_EQ(loop.counters().stale_events, 1u);
  for (int k = 0; k < 5; ++k) period(loop);
  EXPECT_EQ(loop.e2eStatus(kImu, clock.now()), E2eStatus::kOk);
  EXPECT_EQ(loop.last().mode, UpdateMode::kFull);
  EXPECT_TRUE(validity(loop) & vse::app::kValidEstimate);
  EXPECT_NEAR(loop.last().vx, 20.0, 0.05);
  EXPECT_NEAR(loop.last().yaw_rate, 0.1, 0.01);
}

TEST_F(FirmwareLoopTest, AllSensorsSilentPredictsOnlyAndInvalidates) {
  Loop loop(bus, clock, LoopConfig{}, vse::estimator::defaultConfig(), kMlpRaekf);
  for (int k = 0; k < 50; ++k) period(loop);
  for (int k = 0; k < 30; ++k) period(loop, false, false, false);
  EXPECT_EQ(loop.last().mode, UpdateMode::kPredictOnly);
  EXPECT_FALSE(validity(loop) & vse::app::kValidEstimate);
  EXPECT_EQ(validity(loop) & 0x0E, 0) << "all three messages stale";
  EXPECT_TRUE(std::isfinite(loop.last().vx));
}

TEST_F(FirmwareLoopTest, DoesNotStepBeforeItHasInputs) {
  Loop loop(bus, clock, LoopConfig{}, vse::estimator::defaultConfig(), kMlpRaekf);
  for (int k = 0; k < 10; ++k) period(loop, false, false, true);  // speed only
  EXPECT_EQ(loop.counters().steps, 0u);
  EXPECT_EQ(loop.last().mode, UpdateMode::kNotStepped);
  EXPECT_FALSE(validity(loop) & vse::app::kValidEstimate);
  EXPECT_EQ(sent.frames.size(), 10u * vse::app::kOutputFrames) << "status still goes out";
  for (int k = 0; k < 10; ++k) period(loop);
  EXPECT_EQ(loop.counters().steps, 10u);
  EXPECT_NEAR(loop.last().vx, 20.0, 0.05) << "starts from the measured speed";
}

TEST_F(FirmwareLoopTest, BadFramesAreRejectedUnderTheirReasonAndTheEstimateGoesOn) {
  Loop loop(bus, clock, LoopConfig{}, vse::estimator::defaultConfig(), kMlpRaekf);
  for (int k = 0; k < 20; ++k) period(loop);
  using vse::hal::CanFrame;
  // Frame-level faults, from a second sender so the car's own counters stay in sequence.
  vse::tools::SensorFrameEncoder other;
  auto imu = [&] { return other.imu(0.1, 2.0, 0.0); };
  CanFrame bad_crc = imu();
  bad_crc.data[4] ^= 0x10;
  CanFrame short_frame = imu();
  short_frame.len = 6;
  CanFrame unknown;
  unknown.id = 0x123;
  unknown.len = 8;
  CanFrame extended = imu();
  extended.flags = vse::hal::kFrameExtended;
  CanFrame remote;
  remote.id = p::kVseImu.id;
  remote.flags = vse::hal::kFrameRemote;
  CanFrame error;
  error.id = vse::hal::kErrorBusOff;
  error.flags = vse::hal::kFrameError;
  error.len = 8;
  for (const CanFrame& f : {bad_crc, short_frame, unknown, extended, remote, error}) {
    bus.inject(f, t);
  }
  // A counter jump of 6 on the speed frame (five frames never sent); the receiver resyncs.
  for (int i = 0; i < 5; ++i) car.encoder.speed(20.0);
  bus.inject(car.encoder.speed(20.0), t);
  clock.sleepUntil(t + 5 * kMs);
  loop.cycle();
  sent.collect(bus);
  t += 10 * kMs;
  // Signals: the not-available value and an out-of-range value, in otherwise valid frames.
  CanFrame sna = car.encoder.imu(std::nan(""), 2.0, 0.0);
  CanFrame range = car.encoder.imu(0.1, 2.0, 0.0);
  vse::can::insertRaw(range.data, p::kVseImu.signal(p::vse_imu::kLateralAccel), 31000);  // 31 m/s^2
  vse::can::e2eProtect(p::kVseImu.data_id, range.data[1] & 0x0F, range.data, 8);
  // A handwheel angle 300 deg from the last one 10 ms later: no driver steers at 30,000 deg/s.
  const CanFrame jump = car.encoder.steering(300.0 * vse::app::kDegToRad);
  bus.inject(sna, t);
  bus.inject(range, t);
  bus.inject(jump, t);
  clock.sleepUntil(t + 5 * kMs);
  loop.cycle();
  sent.collect(bus);
  t += 10 * kMs;
  for (int k = 0; k < 20; ++k) period(loop);

  const auto& c = loop.counters();
  EXPECT_EQ(c.rejectedFor(RejectReason::kCrc), 1u);
  EXPECT_EQ(c.rejectedFor(RejectReason::kLength), 1u);
  EXPECT_EQ(c.rejectedFor(RejectReason::kUnknownId), 1u);
  EXPECT_EQ(c.rejectedFor(RejectReason::kExtended), 1u);
  EXPECT_EQ(c.rejectedFor(RejectReason::kRemote), 1u);
  EXPECT_EQ(c.rejectedFor(RejectReason::kErrorFrame), 1u);
  EXPECT_EQ(c.rejectedFor(RejectReason::kSequence), 1u);
  EXPECT_EQ(c.rejectedFor(RejectReason::kInvalid), 1u);
  EXPECT_EQ(c.rejectedFor(RejectReason::kRange), 1u);
  EXPECT_EQ(c.rejectedFor(RejectReason::kRate), 1u);
  EXPECT_TRUE(c.balanced());
  EXPECT_EQ(c.received, c.accepted + 10u);
  EXPECT_NEAR(loop.last().vx, 20.0, 0.05);
  EXPECT_TRUE(validity(loop) & vse::app::kValidEstimate);
}

TEST_F(FirmwareLoopTest, RepeatedCounterIsRejected) {
  Loop loop(bus, clock, LoopConfig{}, vse::estimator::defaultConfig(), kMlpRaekf);
  period(loop);
  const vse::hal::CanFrame again = car.encoder.imu(0.1, 2.0, 0.0);
  bus.inject(again, t);
  bus.inject(again, t + kMs);
  clock.sleepUntil(t + 5 * kMs);
  loop.cycle();
  EXPECT_EQ(loop.counters().rejectedFor(RejectReason::kRepeated), 1u);
  EXPECT_TRUE(loop.counters().balanced());
}

TEST_F(FirmwareLoopTest, LostFramesAreCountedAndTheDataUsed) {
  Loop loop(bus, clock, LoopConfig{}, vse::estimator::defaultConfig(), kMlpRaekf);
  period(loop);
  car.encoder.imu(0.1, 2.0, 0.0);  // two IMU frames never reach the bus
  car.encoder.imu(0.1, 2.0, 0.0);
  period(loop);
  EXPECT_EQ(loop.counters().lost, 2u);
  EXPECT_EQ(loop.counters().rejectedTotal(), 0u);
}

TEST_F(FirmwareLoopTest, BusDownDropsAndCountsSendsThenRecovers) {
  Loop loop(bus, clock, LoopConfig{}, vse::estimator::defaultConfig(), kMlpRaekf);
  for (int k = 0; k < 10; ++k) period(loop);
  bus.setState(vse::hal::BusState::kDown);
  for (int k = 0; k < 10; ++k) period(loop);
  EXPECT_EQ(loop.counters().send_dropped, 10u * vse::app::kOutputFrames);
  EXPECT_EQ(bus.status().tx_dropped, 10u * vse::app::kOutputFrames);
  bus.setState(vse::hal::BusState::kUp);
  period(loop);
  const auto bus_ok = sent.series(p::kVseStatus, p::vse_status::kValidity);
  EXPECT_EQ(bus_ok.size(), 11u);
  EXPECT_TRUE(static_cast<int>(bus_ok.back()) & vse::app::kValidBusOk);
}

// A clock that wakes up late once (as a preempted process would).
struct LateClock {
  std::int64_t t = 0;
  int wakeups = 0;
  int late_at = 0;
  std::int64_t late_by = 0;
  std::vector<std::int64_t> wake_times;
  std::int64_t now() const { return t; }
  void sleepUntil(std::int64_t d) {
    if (d > t) t = d;
    if (++wakeups == late_at) t += late_by;
    wake_times.push_back(t);
  }
};

TEST(FirmwareLoopTiming, AMissedDeadlineResynchronisesWithoutACatchUpBurst) {
  MemoryBus<64> bus;
  LateClock clock;
  clock.late_at = 50;
  clock.late_by = 35 * kMs;
  FirmwareLoop<MemoryBus<64>, LateClock, vse::estimator::FixedEkf<double>> loop(
      bus, clock, LoopConfig{}, vse::estimator::defaultConfig(), {});
  loop.run([&] { return clock.wakeups >= 100; });
  const auto& c = loop.counters();
  EXPECT_EQ(c.missed_deadlines, 1u);
  EXPECT_EQ(c.skipped_cycles, 3u) << "woke at +35 ms: the deadlines at +10, +20, +30 are gone";
  // After the late wake-up the loop is back on the 10 ms grid, one cycle per period.
  ASSERT_GT(clock.wake_times.size(), 60u);
  for (std::size_t i = 51; i < clock.wake_times.size(); ++i) {
    EXPECT_EQ(clock.wake_times[i] % (10 * kMs), 0) << i;
    EXPECT_EQ(clock.wake_times[i] - clock.wake_times[i - 1], 10 * kMs) << i;
  }
}

// The per-IMU-frame mode: the same frames give the same output frames whether they come from
// the in-memory bus in arbitrary batches or from a candump log through the replay backend.
TEST(FirmwareLoopImuMode, InMemoryAndReplayGiveIdenticalOutputs) {
  LoopConfig config;
  config.trigger = StepTrigger::kImuFrame;
  vse::test::SteadyTurn car;
  std::vector<vse::hal::RxFrame> frames;
  MemoryBus<4096> source;
  for (int k = 0; k < 400; ++k) {
    car.yaw_rate = 0.1 * std::sin(0.02 * k);
    car.send(source, 1'000 * kMs + k * 10 * kMs, true, k % 37 != 0, k % 11 != 0);
  }
  std::vector<vse::hal::RxFrame> log(4096);
  log.resize(source.receive(log));

  // In memory, fed in uneven batches.
  MemoryBus<64> bus;
  ManualClock clock;
  FirmwareLoop<MemoryBus<64>, ManualClock, vse::estimator::MlpRaekf<double>> live(
      bus, clock, config, vse::estimator::defaultConfig(), kMlpRaekf);
  vse::test::SentFrames live_out;
  for (std::size_t i = 0; i < log.size();) {
    const std::size_t batch = 1 + (i * 7) % 13;
    for (std::size_t j = 0; j < batch && i < log.size(); ++j, ++i) {
      bus.inject(log[i].frame, log[i].timestamp_ns + 123'456);  // receive times differ
    }
    live.pump();
    live_out.collect(bus);
  }

  // Offline, from a candump file.
  const std::string path = ::testing::TempDir() + "imu_mode.log";
  std::FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  char line[96];
  for (const auto& r : log) {
    const std::size_t n =
        vse::hal::formatCandumpLine(line, sizeof line, r.timestamp_ns, "vcan0", r.frame);
    std::fprintf(f, "%.*s\n", static_cast<int>(n), line);
  }
  std::fclose(f);
  vse::hal::ReplayClock replay_clock;
  vse::hal::ReplayBus replay(replay_clock);
  vse::hal::ReplayLoadReport report;
  std::string error;
  ASSERT_TRUE(replay.open(path, "", report, error)) << error;
  EXPECT_EQ(report.frames, log.size());
  const std::string out_path = ::testing::TempDir() + "imu_mode.out.log";
  std::FILE* out = std::fopen(out_path.c_str(), "w");
  replay.setOutput(out, "vcan0");
  FirmwareLoop<vse::hal::ReplayBus, vse::hal::ReplayClock, vse::estimator::MlpRaekf<double>>
      offline(replay, replay_clock, config, vse::estimator::defaultConfig(), kMlpRaekf);
  offline.run([] { return false; });
  std::fclose(out);

  std::vector<vse::hal::CanFrame> offline_frames;
  std::FILE* in = std::fopen(out_path.c_str(), "r");
  while (std::fgets(line, sizeof line, in) != nullptr) {
    vse::hal::CandumpRecord rec;
    ASSERT_EQ(vse::hal::parseCandumpLine(line, rec), vse::hal::CandumpParse::kOk);
    offline_frames.push_back(rec.frame);
  }
  std::fclose(in);
  const std::size_t imu_frames = 400 - (400 + 36) / 37;
  EXPECT_EQ(live.counters().steps, imu_frames);
  EXPECT_EQ(offline.counters().steps, imu_frames);
  ASSERT_EQ(live_out.frames.size(), offline_frames.size());
  for (std::size_t i = 0; i < offline_frames.size(); ++i) {
    ASSERT_EQ(live_out.frames[i].id, offline_frames[i].id) << i;
    for (int b = 0; b < 8; ++b)
      ASSERT_EQ(live_out.frames[i].data[b], offline_frames[i].data[b]) << i;
  }
}

}  // namespace
