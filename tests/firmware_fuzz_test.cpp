// The firmware loop under a storm of bad input, on the in-memory bus: a car sends its three good
// frames every 10 ms while a deterministic generator adds up to 12 bad ones a cycle (random ids,
// lengths, flags, bytes and timestamps; frames at the input ids whose E2E CRC is right but whose
// counter and signals are random, some "not available"; a bus that goes off now and then). Every
// cycle must leave the counters balanced (each received frame accepted or rejected under one
// reason), every frame injected received, and every estimate and sigma finite; once the storm ends,
// the estimate must come back to the car's steady turn; so too stepping on the IMU with its
// timeout, where the storm's frames also carry times out of order. Under the sanitize preset this
// runs with ASan and UBSan.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "firmware_test_support.hpp"
#include "loaded_rav4_profile.hpp"
#include "metrics.hpp"
#include "vse/app/profile_settings.hpp"
#include "vse/hal/candump.hpp"
#include "vse/profile/vehicle_profile.hpp"

namespace {

using vse::app::FirmwareLoop;
using vse::app::LoopConfig;
using vse::app::RejectReason;
using vse::app::StepTrigger;
using vse::hal::CanFrame;
using vse::hal::ManualClock;
using vse::test::kMs;
namespace p = vse::protocol;

using Bus = vse::hal::MemoryBus<64>;
using Loop = FirmwareLoop<Bus, ManualClock, vse::estimator::MlpRaekf<double>>;
using vse::test::kMlpRaekf;
constexpr const vse::can::MessageDef* kInputs[] = {&p::kVseSteering, &p::kVseImu, &p::kVseSpeed};

// mt19937_64's sequence is fixed by the standard, so the storm is the same on every platform
// (the standard's distributions are not, so none is used).
class Storm {
 public:
  explicit Storm(std::uint64_t seed) : rng_(seed) {}
  std::uint64_t below(std::uint64_t n) { return rng_() % n; }

  CanFrame frame() {
    CanFrame f;
    const std::uint64_t kind = below(4);
    if (kind == 0) {  // anything at all
      f.id = static_cast<std::uint32_t>(below(0x800));
      f.len = static_cast<std::uint8_t>(below(9));
      const std::uint64_t flags = below(8);
      f.flags = static_cast<std::uint8_t>(flags < 5 ? 0 : 1u << (flags - 5));
    } else {  // at an input id
      const vse::can::MessageDef& m = *kInputs[below(3)];
      f.id = m.id;
      f.len = static_cast<std::uint8_t>(below(4) == 0 ? below(9) : m.dlc);
    }
    for (auto& b : f.data) b = static_cast<std::uint8_t>(below(256));
    if (kind == 3 && f.len == 8) {  // right CRC, random counter and signals: passes the CRC check
      const vse::can::MessageDef& m = *kInputs[f.id == p::kVseSteering.id ? 0
                                               : f.id == p::kVseImu.id    ? 1
                                                                          : 2];
      // Now and then one signal carries its "not available" value, as a sensor's fault would.
      const vse::can::SignalDef& sig = m.signal(static_cast<std::uint8_t>(below(m.signal_count)));
      if (sig.has_invalid && below(4) == 0) {
        vse::can::insertRaw(f.data, sig, static_cast<std::uint64_t>(sig.invalid_raw));
      }
      vse::can::e2eProtect(m.data_id, static_cast<std::uint8_t>(below(15)), f.data, 8);
    }
    return f;
  }

 private:
  std::mt19937_64 rng_;
};

template <typename T>
bool allFinite(const vse::app::BasicEstimateSnapshot<T>& e) {
  for (T v : {e.vx, e.vy, e.yaw_rate, e.fxf, e.fxr, e.sideslip, e.sd_vx, e.sd_vy, e.sd_yaw_rate,
              e.sd_fxf, e.sd_fxr, e.sd_sideslip, e.nis}) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// The storm, with the loop stepping on its period (a cycle 5 ms after the car's frames), or on
// each IMU frame and the IMU's timeout (pumped at the same times).
void weatherTheStorm(StepTrigger trigger) {
  Bus bus;
  std::int64_t t = 1'000 * kMs;
  ManualClock clock{t};
  vse::test::SteadyTurn car;
  LoopConfig loop_config;
  loop_config.trigger = trigger;
  Loop loop(bus, clock, loop_config, vse::estimator::defaultConfig(), kMlpRaekf);
  const bool on_imu = trigger == StepTrigger::kImuFrameOrTimeout;
  std::uint32_t cycles = 0;
  Storm storm(20261215);
  std::uint32_t injected = 0, storm_frames = 0;
  auto cycle = [&](bool storming) {
    car.send(bus, t);
    injected += 3;
    if (storming) {
      const auto n = storm.below(13);
      for (std::uint64_t i = 0; i < n; ++i) {
        // Timestamps up to 20 ms in the past or 10 ms in the future.
        const std::int64_t at = t - 20 * kMs + static_cast<std::int64_t>(storm.below(30)) * kMs;
        ASSERT_TRUE(bus.inject(storm.frame(), at));
        ++injected;
        ++storm_frames;
      }
      bus.setState(storm.below(50) == 0 ? vse::hal::BusState::kBusOff : vse::hal::BusState::kUp);
    } else {
      bus.setState(vse::hal::BusState::kUp);
    }
    clock.sleepUntil(t + 5 * kMs);
    if (on_imu) {
      loop.pumpWithTimeout();
    } else {
      loop.cycle();
    }
    bus.clearSent();
    t += 10 * kMs;
    ++cycles;
    const auto& c = loop.counters();
    ASSERT_TRUE(c.balanced()) << "at " << t / kMs << " ms";
    ASSERT_EQ(c.received, injected) << "every injected frame is received";
    ASSERT_TRUE(allFinite(loop.last())) << "at " << t / kMs << " ms";
    if (on_imu) {
      // Every step is an accepted frame's or the timeout's, and the timeout has not stepped more
      // often than the cycles, whatever times the storm's frames carry.
      ASSERT_LE(c.steps, c.accepted + c.timeout_steps) << "at " << t / kMs << " ms";
      ASSERT_LE(c.timeout_steps, cycles) << "at " << t / kMs << " ms";
    }
  };
  for (int k = 0; k < 100; ++k) cycle(false);
  constexpr int kStormCycles = 10'000;  // 100 s
  for (int k = 0; k < kStormCycles; ++k) {
    cycle(true);
    if (::testing::Test::HasFatalFailure()) return;
  }
  const auto& c = loop.counters();
  std::printf(
      "storm: %u bad frames among %u; accepted %u, rejected crc %u, length %u, repeated %u, "
      "sequence %u, invalid %u, range %u, rate %u, unknown id %u, extended %u, remote %u, "
      "error %u; "
      "resets %u\n",
      storm_frames, injected, c.accepted, c.rejectedFor(RejectReason::kCrc),
      c.rejectedFor(RejectReason::kLength), c.rejectedFor(RejectReason::kRepeated),
      c.rejectedFor(RejectReason::kSequence), c.rejectedFor(RejectReason::kInvalid),
      c.rejectedFor(RejectReason::kRange), c.rejectedFor(RejectReason::kRate),
      c.rejectedFor(RejectReason::kUnknownId), c.rejectedFor(RejectReason::kExtended),
      c.rejectedFor(RejectReason::kRemote), c.rejectedFor(RejectReason::kErrorFrame),
      loop.last().reset_count);
  // The storm reached every reason a frame can be refused for but the flood check, which only
  // unprotected messages get (the RAV4 tests below), and some of its frames, with a right CRC
  // and plausible signals, got through as a faulty sensor's would.
  for (int r = 0; r < static_cast<int>(RejectReason::kCount); ++r) {
    if (r == static_cast<int>(RejectReason::kFlood)) {
      EXPECT_EQ(c.rejected[r], 0u) << "every message here is protected";
    } else {
      EXPECT_GT(c.rejected[r], 0u) << vse::app::kRejectReasonNames[r];
    }
  }
  EXPECT_GT(c.accepted, 3u * (100u + kStormCycles) / 2u)
      << "the receivers resynchronise after the storm's frames that get through";
  for (int k = 0; k < 500; ++k) {
    cycle(false);
    if (::testing::Test::HasFatalFailure()) return;
  }
  EXPECT_NEAR(loop.last().vx, car.speed, 0.1);
  EXPECT_NEAR(loop.last().yaw_rate, car.yaw_rate, 5e-3);
  EXPECT_TRUE(loop.last().validity & vse::app::kValidEstimate);
  if (on_imu) {
    std::printf("on the IMU: %u steps, %u of them the timeout's, %u IMU frames counted late\n",
                c.steps, c.timeout_steps, c.late_triggers);
  }
}

TEST(FirmwareLoopFuzz, AStormOfBadFramesIsCountedAndNeverBreaksTheEstimate) {
  weatherTheStorm(StepTrigger::kPeriodic);
}

TEST(FirmwareLoopFuzz, AStormOfBadFramesIsCountedAndNeverBreaksTheEstimateSteppingOnTheImu) {
  weatherTheStorm(StepTrigger::kImuFrameOrTimeout);
}

// One frame of a real log, damaged: a bit flipped, the length changed, another input's id, or
// random bytes.
void damage(vse::hal::CanFrame& f, Storm& storm, const vse::app::InputProtocol& inputs) {
  switch (storm.below(4)) {
    case 0: {
      const auto bit = storm.below(64);
      f.data[bit / 8] = static_cast<std::uint8_t>(f.data[bit / 8] ^ (1u << (bit % 8)));
      break;
    }
    case 1:
      f.len = static_cast<std::uint8_t>(storm.below(9));
      break;
    case 2:
      f.id = inputs.messages[storm.below(inputs.message_count)].message->id;
      break;
    default:
      for (auto& b : f.data) b = static_cast<std::uint8_t>(storm.below(256));
  }
}

// How replayRav4 damages the frames it picks.
enum class Damage {
  kMixed,         // damage(): a bit, the length, another input's id or the bytes
  kAsKinematics,  // any frame, its bytes and length kept, sent at KINEMATICS' id
};

struct Rav4Run {
  std::vector<double> vx, yaw_rate;  // one per cycle
  std::vector<std::uint8_t> validity;
  vse::app::FrameCounters counters;
  std::uint32_t resets = 0;
};

// The RAV4 log through the profile's loop, cycle by cycle (each 10 ms cycle after its frames),
// with every fifth frame or so damaged when `storm` is given, from `from_s` to `to_s` of the log.
Rav4Run replayRav4(Storm* storm, Damage how = Damage::kMixed, double from_s = 0.0,
                   double to_s = 1e9) {
  const std::string root = VSE_SOURCE_DIR;
  const vse::profile::VehicleProfile& profile = vse::test::loadedRav4();
  std::vector<vse::hal::CandumpRecord> log;
  std::ifstream in(root + "/tests/data/rav4/bus0.candump.log");
  std::string line;
  while (std::getline(in, line)) {
    vse::hal::CandumpRecord r;
    if (vse::hal::parseCandumpLine(line, r) == vse::hal::CandumpParse::kOk) log.push_back(r);
  }
  EXPECT_GT(log.size(), 50'000u);
  using Rav4Bus = vse::hal::MemoryBus<256>;
  using Rav4Loop = FirmwareLoop<Rav4Bus, ManualClock, vse::estimator::MlpRaekf<double>>;
  Rav4Bus bus;
  const std::int64_t start = log.front().timestamp_ns;
  ManualClock clock{start};
  LoopConfig loop_config;
  vse::app::applyProfile(profile.settings(), loop_config);
  auto config = vse::estimator::defaultConfig();
  vse::app::applyProfile(profile.settings(), config);
  Rav4Loop loop(bus, clock, loop_config, config, kMlpRaekf, profile.protocol);
  const std::uint32_t kinematics_id =
      profile.protocol.messages[profile.protocol.messageOf(vse::app::Quantity::kYawRate)]
          .message->id;
  Rav4Run run;
  std::uint32_t injected = 0;
  std::size_t next = 0;
  for (std::int64_t t = start + 10 * kMs; next < log.size(); t += 10 * kMs) {
    for (; next < log.size() && log[next].timestamp_ns < t; ++next) {
      vse::hal::CanFrame f = log[next].frame;
      const double at_s = static_cast<double>(log[next].timestamp_ns - start) * 1e-9;
      if (storm != nullptr && at_s >= from_s && at_s < to_s && storm->below(5) == 0) {
        if (how == Damage::kMixed) {
          damage(f, *storm, profile.protocol);
        } else {
          f.id = kinematics_id;
        }
      }
      EXPECT_TRUE(bus.inject(f, log[next].timestamp_ns));
      ++injected;
    }
    clock.sleepUntil(t);
    loop.cycle();
    bus.clearSent();
    const auto& c = loop.counters();
    if (!c.balanced() || c.received != injected || !allFinite(loop.last())) {
      ADD_FAILURE() << "at " << (t - start) / kMs << " ms: balanced " << c.balanced()
                    << ", received " << c.received << " of " << injected;
      break;
    }
    run.vx.push_back(loop.last().vx);
    run.yaw_rate.push_back(loop.last().yaw_rate);
    run.validity.push_back(loop.last().validity);
  }
  run.counters = loop.counters();
  run.resets = loop.last().reset_count;
  return run;
}

TEST(FirmwareLoopFuzz, TheRav4LogWithAFifthOfItsFramesDamagedStaysCloseToTheCleanRun) {
  const Rav4Run clean = replayRav4(nullptr);
  Storm storm(42);
  const Rav4Run damaged = replayRav4(&storm);
  ASSERT_EQ(clean.vx.size(), damaged.vx.size());
  const auto& c = damaged.counters;
  const double vx_diff = vse::tools::rmse(damaged.vx, clean.vx);
  const double r_diff = vse::tools::rmse(damaged.yaw_rate, clean.yaw_rate);
  std::printf(
      "RAV4, a fifth damaged: received %u, accepted %u (clean %u), rejected crc %u, length %u, "
      "unknown id %u, range %u, rate %u (clean %u), invalid %u, sequence %u; resets %u; against "
      "the clean run Vx %.3g m/s RMS, r %.3g rad/s RMS\n",
      c.received, c.accepted, clean.counters.accepted, c.rejectedFor(RejectReason::kCrc),
      c.rejectedFor(RejectReason::kLength), c.rejectedFor(RejectReason::kUnknownId),
      c.rejectedFor(RejectReason::kRange), c.rejectedFor(RejectReason::kRate),
      clean.counters.rejectedFor(RejectReason::kRate), c.rejectedFor(RejectReason::kInvalid),
      c.rejectedFor(RejectReason::kSequence), damaged.resets, vx_diff, r_diff);
  EXPECT_EQ(c.received, clean.counters.received);
  EXPECT_LT(c.accepted, clean.counters.accepted);
  EXPECT_GT(c.rejectedFor(RejectReason::kCrc), 0u) << "the SPEED checksum catches damage";
  EXPECT_GT(c.rejectedFor(RejectReason::kLength), 0u);
  // The steering frames are unprotected on this car: the rate check is what catches their
  // damage, and a real drive never trips it.
  EXPECT_GT(c.rejectedFor(RejectReason::kRate), 0u);
  EXPECT_EQ(clean.counters.rejectedFor(RejectReason::kRate), 0u);
  EXPECT_EQ(damaged.resets, 0u);
  EXPECT_LT(vx_diff, 0.1);  // m/s
  EXPECT_LT(r_diff, 5e-3);  // rad/s (0.3 deg/s)
}

// From 20 to 40 s of the log, a fifth of all frames (any id, bytes and length kept) are sent at
// KINEMATICS' id, more than twice its own frames: another sender on an unprotected id. Its
// frames cannot be told from the car's, so the flood check refuses them all; the estimate must
// say so (IMU stale, not valid) instead of fusing foreign bytes, and be back once it ends.
TEST(FirmwareLoopFuzz, AFloodAtAnUnprotectedIdIsRefusedAndFlaggedAndLeftBehind) {
  const Rav4Run clean = replayRav4(nullptr);
  Storm storm(42);
  const Rav4Run flooded = replayRav4(&storm, Damage::kAsKinematics, 20.0, 40.0);
  ASSERT_EQ(clean.vx.size(), flooded.vx.size());
  const auto& c = flooded.counters;
  const auto cycleAt = [](double s) { return static_cast<std::size_t>(s * 100.0); };
  const auto tail = [&](const std::vector<double>& v) {
    return std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(cycleAt(45.0)), v.end());
  };
  const double vx_after = vse::tools::rmse(tail(flooded.vx), tail(clean.vx));
  const double r_after = vse::tools::rmse(tail(flooded.yaw_rate), tail(clean.yaw_rate));
  std::size_t flagged = 0;
  for (std::size_t k = cycleAt(20.5); k < cycleAt(40.0); ++k) {
    const std::uint8_t v = flooded.validity[k];
    if ((v & vse::app::kValidImuFresh) == 0 && (v & vse::app::kValidEstimate) == 0) ++flagged;
  }
  std::printf(
      "RAV4, 20-40 s flooded at KINEMATICS: received %u, accepted %u (clean %u), rejected flood "
      "%u, length %u, rate %u; cycles flagged %zu of %zu; from 45 s against the clean run Vx %.3g "
      "m/s RMS, r %.3g rad/s RMS\n",
      c.received, c.accepted, clean.counters.accepted, c.rejectedFor(RejectReason::kFlood),
      c.rejectedFor(RejectReason::kLength), c.rejectedFor(RejectReason::kRate), flagged,
      cycleAt(40.0) - cycleAt(20.5), vx_after, r_after);
  EXPECT_EQ(c.received, clean.counters.received);
  EXPECT_EQ(clean.counters.rejectedFor(RejectReason::kFlood), 0u) << "a real drive never floods";
  EXPECT_GT(c.rejectedFor(RejectReason::kFlood), 0u);
  for (std::size_t k = 0; k < cycleAt(20.0); ++k) {
    ASSERT_EQ(flooded.vx[k], clean.vx[k]) << "before the flood, cycle " << k;
  }
  EXPECT_EQ(flagged, cycleAt(40.0) - cycleAt(20.5))
      << "every cycle of the flood, from half a second in, says the IMU is stale and the "
         "estimate not valid";
  EXPECT_EQ(flooded.resets, 0u);
  EXPECT_LT(vx_after, 0.1);  // m/s
  EXPECT_LT(r_after, 5e-3);  // rad/s (0.3 deg/s)
}

}  // namespace
