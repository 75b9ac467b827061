// The RAV4's real CAN log (tests/data/rav4) decoded with the car's own DBC through the
// firmware's codec agrees with comma's reference decoding frame for frame, within one LSB; the
// SPEED checksums pass, and a corrupted frame is rejected and counted.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "loaded_rav4_profile.hpp"
#include "vse/app/firmware_loop.hpp"
#include "vse/app/input_decoder.hpp"
#include "vse/can/checksum.hpp"
#include "vse/can/codec.hpp"
#include "vse/hal/candump.hpp"
#include "vse/hal/memory_bus.hpp"
#include "vse/profile/dbc_file.hpp"
#include "vse/profile/vehicle_profile.hpp"

namespace {

const std::string kRoot = VSE_SOURCE_DIR;
const std::string kData = kRoot + "/tests/data/rav4/";

struct Frame {
  std::int64_t t_us;
  vse::hal::CanFrame frame;
};

std::vector<Frame> readLog() {
  std::ifstream in(kData + "bus0.candump.log");
  std::vector<Frame> out;
  std::string line;
  while (std::getline(in, line)) {
    vse::hal::CandumpRecord r;
    if (vse::hal::parseCandumpLine(line, r) != vse::hal::CandumpParse::kOk) continue;
    out.push_back({(r.timestamp_ns + 500) / 1000, r.frame});
  }
  return out;
}

// Reference CSV rows by timestamp (microseconds): the columns after t.
std::map<std::int64_t, std::vector<double>> readReference(const std::string& name) {
  std::ifstream in(kData + name);
  std::map<std::int64_t, std::vector<double>> out;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string cell;
    std::getline(s, cell, ',');
    const double t = std::stod(cell);
    std::vector<double> values;
    while (std::getline(s, cell, ',')) values.push_back(std::stod(cell));
    out[std::llround(t * 1e6)] = values;
  }
  return out;
}

class Rav4Log : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    log_ = new std::vector<Frame>(readLog());
    dbc_ = new vse::profile::DbcFile;
    std::string error;
    ASSERT_TRUE(vse::profile::loadDbc(
        kRoot + "/firmware/profiles/toyota-rav4/toyota_new_mc_pt_generated.dbc", *dbc_, error))
        << error;
  }
  static void TearDownTestSuite() {
    delete log_;
    delete dbc_;
  }
  static double value(const vse::hal::CanFrame& f, const char* message, const char* signal) {
    const auto* s = dbc_->message(message)->signal(signal);
    const vse::can::Decoded d = vse::can::decode(f.data, s->def);
    EXPECT_EQ(d.status, vse::can::DecodeStatus::kOk) << message << "." << signal;
    return d.value;
  }
  static std::vector<Frame>* log_;
  static vse::profile::DbcFile* dbc_;
};
std::vector<Frame>* Rav4Log::log_ = nullptr;
vse::profile::DbcFile* Rav4Log::dbc_ = nullptr;

TEST_F(Rav4Log, HasTheDocumentedFrames) {
  EXPECT_EQ(log_->size(), 53800u);
}

TEST_F(Rav4Log, SteeringAngleMatchesTheReferenceFrameForFrame) {
  const auto ref = readReference("reference_steering_angle.csv");
  ASSERT_EQ(ref.size(), 4974u);
  std::size_t matched = 0, short_frames = 0;
  double worst = 0.0;
  for (const Frame& f : *log_) {
    if (f.frame.id != 0x25) continue;
    const auto it = ref.find(f.t_us);
    ASSERT_NE(it, ref.end()) << "no reference row at " << f.t_us;
    // Short frames lost a trailing 0x00 in the data set (tests/data/rav4/NOTICE.md): the codec
    // reads the missing byte as zero, as comma's decoder did.
    if (f.frame.len < 8) ++short_frames;
    const double deg = value(f.frame, "STEER_ANGLE_SENSOR", "STEER_ANGLE") +
                       value(f.frame, "STEER_ANGLE_SENSOR", "STEER_FRACTION");
    worst = std::max(worst, std::fabs(deg - it->second[0]));
    ++matched;
  }
  EXPECT_EQ(matched, ref.size());
  EXPECT_EQ(short_frames, 5u);
  EXPECT_LE(worst, 0.1 + 1e-9) << "one LSB is 0.1 deg";
  std::printf("steering: %zu frames, worst difference %.3g deg\n", matched, worst);
}

TEST_F(Rav4Log, WheelSpeedsAndTheirMeanMatchTheReferenceFrameForFrame) {
  const auto wheels = readReference("reference_wheel_speed.csv");
  const auto speed = readReference("reference_speed.csv");
  ASSERT_EQ(wheels.size(), 4974u);
  ASSERT_EQ(speed.size(), 4974u);
  const char* names[4] = {"WHEEL_SPEED_FL", "WHEEL_SPEED_FR", "WHEEL_SPEED_RL", "WHEEL_SPEED_RR"};
  const double lsb = 0.01 / 3.6;  // m/s
  std::size_t matched = 0;
  double worst_wheel = 0.0, worst_mean = 0.0;
  for (const Frame& f : *log_) {
    if (f.frame.id != 0xAA) continue;
    const auto w = wheels.find(f.t_us);
    const auto s = speed.find(f.t_us);
    ASSERT_NE(w, wheels.end());
    ASSERT_NE(s, speed.end());
    double sum = 0.0;
    for (int i = 0; i < 4; ++i) {
      const double v = value(f.frame, "WHEEL_SPEEDS", names[i]) / 3.6;
      worst_wheel = std::max(worst_wheel, std::fabs(v - w->second[i]));
      sum += v;
    }
    worst_mean = std::max(worst_mean, std::fabs(sum / 4.0 - s->second[0]));
    ++matched;
  }
  EXPECT_EQ(matched, wheels.size());
  EXPECT_LE(worst_wheel, lsb);
  // reference_speed.csv is the mean of the four wheel speeds at the WHEEL_SPEEDS frames.
  EXPECT_LE(worst_mean, lsb);
  std::printf("wheel speeds: %zu frames, worst %.3g m/s, mean worst %.3g m/s (LSB %.3g)\n", matched,
              worst_wheel, worst_mean, lsb);
}

TEST_F(Rav4Log, EverySpeedChecksumPasses) {
  std::size_t full = 0, padded = 0;
  for (const Frame& f : *log_) {
    if (f.frame.id != 0xB4) continue;
    if (f.frame.len == 8) {
      EXPECT_TRUE(vse::can::toyotaChecksumOk(0xB4, f.frame.data, 8));
      ++full;
    } else {
      // The dropped last byte was the checksum 0x00: with it restored the frame passes.
      ASSERT_EQ(f.frame.len, 7);
      EXPECT_TRUE(vse::can::toyotaChecksumOk(0xB4, f.frame.data, 8));
      ++padded;
    }
  }
  EXPECT_EQ(full, 2480u);
  EXPECT_EQ(padded, 7u);
}

TEST_F(Rav4Log, ACorruptedSpeedFrameIsRejectedAndCounted) {
  const vse::profile::VehicleProfile& profile = vse::test::loadedRav4();
  vse::app::InputDecoder decoder(profile.protocol);
  vse::app::FrameCounters counters;
  const Frame* speed = nullptr;
  const Frame* kinematics_short = nullptr;
  for (const Frame& f : *log_) {
    if (f.frame.id == 0xB4 && f.frame.len == 8 && speed == nullptr) speed = &f;
    if (f.frame.id == 0x24 && f.frame.len < 8 && kinematics_short == nullptr) kinematics_short = &f;
  }
  ASSERT_NE(speed, nullptr);
  ASSERT_NE(kinematics_short, nullptr);
  EXPECT_TRUE(decoder.process(speed->frame, 0, counters).accepted);
  const double kmh = value(speed->frame, "SPEED", "SPEED");
  EXPECT_NEAR(decoder.sample(vse::app::Quantity::kSpeed).value, kmh / 3.6, 1e-12);

  vse::hal::CanFrame corrupted = speed->frame;
  corrupted.data[5] ^= 0x10;  // one bit of the speed
  const vse::app::FrameVerdict v = decoder.process(corrupted, 1, counters);
  EXPECT_FALSE(v.accepted);
  EXPECT_EQ(v.reason, vse::app::RejectReason::kCrc);
  EXPECT_NEAR(decoder.sample(vse::app::Quantity::kSpeed).value, kmh / 3.6, 1e-12)
      << "a rejected frame latches nothing";
  EXPECT_EQ(decoder.process(kinematics_short->frame, 2, counters).reason,
            vse::app::RejectReason::kLength);
  vse::hal::CanFrame foreign = speed->frame;
  foreign.id = 0x3BC;
  EXPECT_EQ(decoder.process(foreign, 3, counters).reason, vse::app::RejectReason::kUnknownId);
  EXPECT_EQ(counters.received, 4u);
  EXPECT_EQ(counters.accepted, 1u);
  EXPECT_EQ(counters.rejectedFor(vse::app::RejectReason::kCrc), 1u);
  EXPECT_EQ(counters.rejectedFor(vse::app::RejectReason::kLength), 1u);
  EXPECT_TRUE(counters.balanced());
}

// A float build decodes and latches in float (can::decodeSingle): over the whole log, with the
// profile's rate limits, every frame gets the double decoder's verdict and every latched value is
// the double one to float's rounding (of raw x factor + offset: the yaw rate's offset is -125
// deg/s, ACCEL_Y's -18.4 m/s^2, so within 1e-5 SI; their steps are 4.3e-3 rad/s and 0.036 m/s^2).
TEST_F(Rav4Log, DecodingInFloatGivesTheDoubleVerdictsAndValues) {
  const vse::profile::VehicleProfile& profile = vse::test::loadedRav4();
  vse::app::InputDecoder in_double(profile.protocol, 3, profile.plausibility);
  vse::app::BasicInputDecoder<float> in_float(profile.protocol, 3, profile.plausibility);
  vse::app::FrameCounters double_counters, float_counters;
  std::uint32_t accepted = 0;
  for (const Frame& f : *log_) {
    const auto d = in_double.process(f.frame, f.t_us * 1000, double_counters);
    const auto s = in_float.process(f.frame, f.t_us * 1000, float_counters);
    ASSERT_EQ(s.accepted, d.accepted) << "at " << f.t_us << " us";
    ASSERT_EQ(s.reason, d.reason);
    if (!d.accepted) continue;
    ++accepted;
    for (int q = 0; q < vse::app::kQuantityCount; ++q) {
      const auto quantity = static_cast<vse::app::Quantity>(q);
      const double want = in_double.sample(quantity).value;
      ASSERT_NEAR(in_float.sample(quantity).value, want, 1e-6 * std::fabs(want) + 1e-5) << q;
      ASSERT_EQ(in_float.sample(quantity).sequence, in_double.sample(quantity).sequence);
    }
  }
  EXPECT_GT(accepted, 12'000u);
  EXPECT_EQ(float_counters.accepted, double_counters.accepted);
  EXPECT_TRUE(float_counters.balanced());
}

TEST(Rav4Profile, MeasurementNoiseFloorsAreTheSignalsQuantisation) {
  const vse::profile::VehicleProfile& profile = vse::test::loadedRav4();
  using Bus = vse::hal::MemoryBus<8>;
  Bus bus;
  vse::hal::ManualClock clock{0};
  auto config = vse::estimator::defaultConfig();
  config.vehicle = profile.vehicle;
  const vse::app::FirmwareLoop<Bus, vse::hal::ManualClock, vse::estimator::MlpRaekf<double>> loop(
      bus, clock, {}, config, {vse::estimator::FilterKind::kEkf, vse::estimator::AdaptKind::kMlp},
      profile.protocol);
  const auto& floors = loop.filter().limits().r_floor;
  const double yaw_lsb = 0.244 * vse::app::kDegToRad;  // rad/s
  EXPECT_DOUBLE_EQ(floors[1], yaw_lsb * yaw_lsb / 12.0);
  EXPECT_DOUBLE_EQ(floors[2], 0.03589 * 0.03589 / 12.0);
  // SPEED's 0.01 km/h is finer than the default floor, which stays.
  EXPECT_EQ(floors[0], config.bounds.r_floor[0]);
  // vse's own protocol is finer everywhere: the defaults stand.
  const vse::app::FirmwareLoop<Bus, vse::hal::ManualClock, vse::estimator::MlpRaekf<double>> own(
      bus, clock, {}, config, {vse::estimator::FilterKind::kEkf, vse::estimator::AdaptKind::kMlp});
  for (int i = 0; i < 3; ++i) EXPECT_EQ(own.filter().limits().r_floor[i], config.bounds.r_floor[i]);
}

}  // namespace
