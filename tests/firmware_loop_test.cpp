// The firmware loop on the in-memory bus and a manual clock: estimates on the bus, staleness,
// partial and predict-only updates, input hold and invalidation, rejected frames by reason,
// deadline misses without catch-up bursts, bus faults, the per-IMU-frame mode's equivalence
// with an offline replay, and the IMU-or-timeout mode's steps, polling or waiting on the bus.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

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

// A bus that delivers each frame once the clock has reached its time, as a live bus does, and
// records when each output frame was sent. With kCanWait it also waits, as SocketCAN does: the
// clock runs to the next frame's arrival or to the deadline, whichever comes first, and the
// deadlines it was given are recorded.
template <bool kCanWait>
struct BasicScheduledBus {
  ManualClock& clock;
  std::vector<vse::hal::RxFrame> schedule;  // in time order
  std::size_t next = 0;
  std::vector<std::pair<std::int64_t, vse::hal::CanFrame>> sent = {};
  std::vector<std::int64_t> waits = {};

  bool waitForFrame(std::int64_t deadline) requires kCanWait {
    waits.push_back(deadline);
    const bool pending = next < schedule.size() && schedule[next].timestamp_ns <= deadline;
    clock.sleepUntil(pending ? schedule[next].timestamp_ns : deadline);
    return pending;
  }

  std::size_t receive(std::span<vse::hal::RxFrame> out) {
    std::size_t n = 0;
    while (n < out.size() && next < schedule.size() && schedule[next].timestamp_ns <= clock.now())
      out[n++] = schedule[next++];
    return n;
  }
  vse::hal::SendResult send(const vse::hal::CanFrame& f) {
    sent.emplace_back(clock.now(), f);
    return vse::hal::SendResult::kSent;
  }
  vse::hal::BusStatus status() const { return {}; }
  bool endOfInput() const { return next >= schedule.size(); }
  // The UpdateMode of every status frame, and the times of the steps (one status frame each).
  std::vector<UpdateMode> modes() const {
    std::vector<UpdateMode> m;
    for (const auto& [t, f] : sent) {
      if (f.id == p::kVseStatus.id) {
        const auto v = vse::can::decode(f.data, p::kVseStatus.signal(p::vse_status::kUpdateMode));
        m.push_back(static_cast<UpdateMode>(static_cast<int>(v.value)));
      }
    }
    return m;
  }
  std::vector<std::int64_t> stepTimes() const {
    std::vector<std::int64_t> times;
    for (const auto& [t, f] : sent) {
      if (f.id == p::kVseStatus.id) times.push_back(t);
    }
    return times;
  }
};
using ScheduledBus = BasicScheduledBus<false>;
using WaitingScheduledBus = BasicScheduledBus<true>;
static_assert(vse::hal::CanBus<ScheduledBus> && !vse::hal::WaitableBus<ScheduledBus>);
static_assert(vse::hal::WaitableBus<WaitingScheduledBus>);

// The steady turn's frames for `cycles` IMU cycles from 1 s, cycle k shifted by jitter(k) (ns):
// steering, then speed 0.3 ms later, then the IMU 0.6 ms later, unless imu(k) is false.
template <typename Jitter, typename Imu>
std::vector<vse::hal::RxFrame> turnSchedule(int cycles, Jitter jitter, Imu imu) {
  vse::test::SteadyTurn car;
  MemoryBus<4096> source;
  for (int k = 0; k < cycles; ++k)
    car.send(source, 1'000 * kMs + k * 10 * kMs + jitter(k), true, imu(k), true);
  std::vector<vse::hal::RxFrame> frames(4096);
  frames.resize(source.receive(frames));
  std::stable_sort(frames.begin(), frames.end(),
                   [](const auto& a, const auto& b) { return a.timestamp_ns < b.timestamp_ns; });
  return frames;
}

struct TimedRun {
  vse::app::FrameCounters counters;
  std::vector<UpdateMode> modes;
  std::vector<std::int64_t> step_times;
  std::vector<std::int64_t> waits;  // the deadlines a waiting bus was given
};
template <typename TestBus = ScheduledBus>
TimedRun runScheduled(StepTrigger trigger, std::vector<vse::hal::RxFrame> schedule,
                      std::int64_t start_ns = 995 * kMs) {
  ManualClock clock{start_ns};
  TestBus bus{clock, std::move(schedule)};
  LoopConfig config;
  config.trigger = trigger;
  FirmwareLoop<TestBus, ManualClock, vse::estimator::MlpRaekf<double>> loop(
      bus, clock, config, vse::estimator::defaultConfig(), kMlpRaekf);
  loop.run([] { return false; });
  return {loop.counters(), bus.modes(), bus.stepTimes(), bus.waits};
}

std::size_t countMode(const std::vector<UpdateMode>& modes, UpdateMode m) {
  return static_cast<std::size_t>(std::count(modes.begin(), modes.end(), m));
}

// With the frames jittering by up to 2 ms around their cycle, the IMU-or-timeout mode steps once
// for each IMU frame, within a poll period (1 ms) of its arrival, with every measurement new: a
// full update every time, whatever the loop's phase. The periodic loop, at some phases, sees no
// new IMU frame in some cycles and two in others.
TEST(FirmwareLoopImuOrTimeout, StepsOnEachImuFrameAsItArrives) {
  const auto jitter = [](int k) { return ((k * 37) % 9 - 4) * kMs / 2; };
  const auto schedule = turnSchedule(300, jitter, [](int) { return true; });
  std::size_t periodic_not_full = 0;
  for (std::int64_t phase = 0; phase < 10 * kMs; phase += kMs) {
    const TimedRun run = runScheduled(StepTrigger::kImuFrameOrTimeout, schedule, 990 * kMs + phase);
    EXPECT_EQ(run.counters.steps, 300u) << phase;
    EXPECT_EQ(run.counters.late_triggers, 0u) << phase;
    EXPECT_EQ(run.counters.timeout_steps, 0u) << phase;
    EXPECT_EQ(run.counters.missed_deadlines, 0u) << phase;
    EXPECT_EQ(countMode(run.modes, UpdateMode::kFull), 300u) << phase;
    ASSERT_EQ(run.step_times.size(), 300u) << phase;
    std::size_t imu = 0;
    for (const vse::hal::RxFrame& r : schedule) {
      if (r.frame.id != p::kVseImu.id) continue;
      const std::int64_t delay = run.step_times[imu++] - r.timestamp_ns;
      EXPECT_GE(delay, 0);
      EXPECT_LT(delay, 1 * kMs);
    }
    const TimedRun periodic = runScheduled(StepTrigger::kPeriodic, schedule, 990 * kMs + phase);
    periodic_not_full += periodic.modes.size() - countMode(periodic.modes, UpdateMode::kFull);
  }
  EXPECT_GT(periodic_not_full, 100u);
}

// On a bus that can wait, the loop wakes as each frame arrives: every step is sent at its IMU
// frame's receive time, and the loop waits once per arrival, not once per poll.
TEST(FirmwareLoopImuOrTimeout, OnABusThatCanWaitEachStepIsSentAsItsImuFrameArrives) {
  const auto jitter = [](int k) { return ((k * 37) % 9 - 4) * kMs / 2; };
  const auto schedule = turnSchedule(300, jitter, [](int) { return true; });
  for (StepTrigger trigger : {StepTrigger::kImuFrameOrTimeout, StepTrigger::kImuFrame}) {
    const TimedRun run = runScheduled<WaitingScheduledBus>(trigger, schedule);
    EXPECT_EQ(run.counters.steps, 300u);
    EXPECT_EQ(countMode(run.modes, UpdateMode::kFull), 300u);
    ASSERT_EQ(run.step_times.size(), 300u);
    std::size_t imu = 0;
    for (const vse::hal::RxFrame& r : schedule) {
      if (r.frame.id != p::kVseImu.id) continue;
      EXPECT_EQ(run.step_times[imu++], r.timestamp_ns);
    }
    // One wait before each of the 900 frames; polling, the loop would look 3,000 times in 3 s.
    EXPECT_EQ(run.waits.size(), schedule.size());
  }
}

// With nothing on the bus and no IMU deadline yet, a wait lasts LoopConfig::max_wait_ns, so that
// the loop sees a stop request within it.
TEST(FirmwareLoopImuOrTimeout, AWaitWithoutADeadlineEndsAfterMaxWait) {
  const auto schedule = turnSchedule(
      10, [](int) { return 0; }, [](int) { return true; });
  const TimedRun run =
      runScheduled<WaitingScheduledBus>(StepTrigger::kImuFrameOrTimeout, schedule, 500 * kMs);
  ASSERT_GE(run.waits.size(), 6u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(run.waits[i], (600 + 100 * i) * kMs) << i;
  EXPECT_EQ(run.counters.steps, 10u);
}

// With the IMU silent for 50 cycles, the loop steps on without it: 1.5 cycles after the last IMU
// frame, then once a cycle, each a partial update from the speed; the IMU, back on its old phase
// (half a cycle after those steps), triggers the steps again. One step per IMU cycle in all.
template <typename TestBus>
void expectStepsOnTheClockWhileTheImuIsSilent() {
  const auto schedule = turnSchedule(
      300, [](int) { return 0; }, [](int k) { return k < 100 || k >= 150; });
  const TimedRun run = runScheduled<TestBus>(StepTrigger::kImuFrameOrTimeout, schedule);
  EXPECT_EQ(run.counters.steps, 300u);
  EXPECT_EQ(run.counters.timeout_steps, 50u);
  EXPECT_EQ(run.counters.late_triggers, 0u);
  ASSERT_EQ(run.modes.size(), 300u);
  const std::int64_t last_imu = 1'000 * kMs + 99 * 10 * kMs + 600'000;
  for (std::size_t i = 100; i < 150; ++i) {
    EXPECT_EQ(run.modes[i], UpdateMode::kPartial) << i;
    EXPECT_EQ(run.step_times[i],
              last_imu + 15 * kMs + static_cast<std::int64_t>(i - 100) * 10 * kMs)
        << i;
  }
  for (std::size_t i = 150; i < 300; ++i) EXPECT_EQ(run.modes[i], UpdateMode::kFull) << i;
  EXPECT_EQ(run.step_times[150], last_imu + 510 * kMs);
  EXPECT_EQ(run.counters.stale_events, 1u);  // the IMU, once
}
TEST(FirmwareLoopImuOrTimeout, StepsOnTheClockWhileTheImuIsSilent) {
  expectStepsOnTheClockWhileTheImuIsSilent<ScheduledBus>();
}
// A bus that can wait is waited on up to the deadline, not past it.
TEST(FirmwareLoopImuOrTimeout, StepsOnTheClockWhileTheImuIsSilentOnABusThatCanWait) {
  expectStepsOnTheClockWhileTheImuIsSilent<WaitingScheduledBus>();
}

// One cycle's frames 6 ms late: the deadline steps the cycle at 5 ms (predict-only: its speed
// frame is late too), and the IMU frame, 1 ms after that, is latched, not stepped, and counted;
// the next cycle's IMU frame steps on time, a full update. 8 ms late, the IMU frame comes 3 ms
// after the deadline's step, past the quarter cycle, and steps: the filter then takes one step
// too many (the rule cannot tell it from an IMU that has moved its phase).
TEST(FirmwareLoopImuOrTimeout, ALateImuFrameIsLatchedNotStepped) {
  const auto late_by = [](std::int64_t late) {
    return turnSchedule(
        200, [late](int k) { return k == 100 ? late : 0; }, [](int) { return true; });
  };
  const TimedRun six = runScheduled(StepTrigger::kImuFrameOrTimeout, late_by(6 * kMs));
  EXPECT_EQ(six.counters.late_triggers, 1u);
  EXPECT_EQ(six.counters.timeout_steps, 1u);
  EXPECT_EQ(six.counters.steps, 200u);
  ASSERT_EQ(six.modes.size(), 200u);
  EXPECT_EQ(six.modes[100], UpdateMode::kPredictOnly);
  EXPECT_EQ(six.modes[101], UpdateMode::kFull);

  const TimedRun eight = runScheduled(StepTrigger::kImuFrameOrTimeout, late_by(8 * kMs));
  EXPECT_EQ(eight.counters.late_triggers, 0u);
  EXPECT_EQ(eight.counters.timeout_steps, 1u);
  EXPECT_EQ(eight.counters.steps, 201u);
}

// A loop that wakes late, after the IMU's deadline and after the next IMU frame has come (a
// preempted process): the step the deadline owed is taken first, at the deadline, as it would
// have been on time, and then the frame's. Until session 32 the frame's step came first and
// moved the deadline on: the cycle without its IMU frame went without a step, and nothing
// counted it.
TEST(FirmwareLoopImuOrTimeout, AWakeUpAfterTheDeadlineStillTakesItsStep) {
  // Cycle 10's IMU frame is missing; the loop, which has pumped right after each IMU frame, next
  // looks `late` after cycle 11's IMU frame (cycle k's frames at 1 s + 10k ms + 0, 0.3, 0.6 ms).
  const auto run = [](std::int64_t late) {
    ManualClock clock{995 * kMs};
    ScheduledBus bus{clock, turnSchedule(
                                20, [](int) { return 0; }, [](int k) { return k != 10; })};
    LoopConfig config;
    config.trigger = StepTrigger::kImuFrameOrTimeout;
    FirmwareLoop<ScheduledBus, ManualClock, vse::estimator::MlpRaekf<double>> loop(
        bus, clock, config, vse::estimator::defaultConfig(), kMlpRaekf);
    for (int k = 0; k < 20; ++k) {
      if (k == 10) continue;
      const std::int64_t imu_at = 1'000 * kMs + k * 10 * kMs + 600'000;
      clock.sleepUntil(k == 11 ? imu_at + late : imu_at);
      loop.pumpWithTimeout();
    }
    return std::make_pair(loop.counters(), bus.modes());
  };
  for (const std::int64_t late : {1 * kMs, 31 * kMs}) {  // woke in cycle 11, or in cycle 14
    const auto [counters, modes] = run(late);
    EXPECT_EQ(counters.steps, 20u) << "late by " << late;
    EXPECT_EQ(counters.timeout_steps, 1u) << "late by " << late;
    EXPECT_EQ(counters.late_triggers, 0u) << "late by " << late;
    EXPECT_EQ(counters.missed_deadlines, 0u) << "no deadline passed with nothing to step";
    ASSERT_EQ(modes.size(), 20u);
    EXPECT_EQ(modes[10], UpdateMode::kPartial) << "the deadline's: cycle 10's speed, no IMU";
    EXPECT_EQ(countMode(modes, UpdateMode::kFull), 19u);
  }
}

}  // namespace
