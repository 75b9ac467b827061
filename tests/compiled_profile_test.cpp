// The RAV4's compiled profile (firmware/profiles/toyota-rav4/rav4_profile.hpp, made by
// vse-profile2cpp for boards that cannot read files) against the profile it was compiled from:
// the same tables field by field, and the same output frames, bit for bit, over the real log.
// That the header is current is the ctest rav4_profile_header_is_current.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "firmware_test_support.hpp"
#include "loaded_rav4_profile.hpp"
#include "signal_def_expect.hpp"
#include "toyota-rav4/rav4_profile.hpp"
#include "vse/app/profile_settings.hpp"
#include "vse/hal/candump.hpp"
#include "vse/profile/vehicle_profile.hpp"

namespace {

namespace rav4 = vse::profiles::toyota_rav4;
using vse::app::FirmwareLoop;
using vse::app::LoopConfig;
using vse::hal::ManualClock;
using vse::test::kMs;
using vse::test::loadedRav4;

TEST(CompiledProfile, TheRav4HeaderHoldsTheLoadedProfilesTables) {
  const vse::profile::VehicleProfile& p = loadedRav4();
  const vse::app::InputProtocol& c = rav4::kInputProtocol;
  EXPECT_EQ(rav4::kName, p.name);
  ASSERT_EQ(c.message_count, p.protocol.message_count);
  ASSERT_EQ(c.message_count, 3);
  for (int i = 0; i < c.message_count; ++i) {
    const vse::app::MessageBinding& cb = c.messages[i];
    const vse::app::MessageBinding& pb = p.protocol.messages[i];
    const vse::can::MessageDef& cm = *cb.message;
    const vse::can::MessageDef& pm = *pb.message;
    EXPECT_EQ(cm.name, pm.name);
    EXPECT_EQ(cm.id, pm.id) << cm.name;
    EXPECT_EQ(cm.extended, pm.extended) << cm.name;
    EXPECT_EQ(cm.dlc, pm.dlc) << cm.name;
    EXPECT_EQ(cm.cycle_ms, pm.cycle_ms) << cm.name;
    EXPECT_EQ(cm.protection, pm.protection) << cm.name;
    EXPECT_EQ(cm.data_id, pm.data_id) << cm.name;
    ASSERT_EQ(cm.signal_count, pm.signal_count) << cm.name;
    for (std::uint8_t s = 0; s < cm.signal_count; ++s)
      vse::test::expectSameSignal(cm.signal(s), pm.signal(s));
    EXPECT_EQ(cb.triggers_step, pb.triggers_step) << cm.name;
    ASSERT_EQ(cb.signal_count, pb.signal_count) << cm.name;
    for (int s = 0; s < cb.signal_count; ++s) {
      EXPECT_EQ(cb.signals[s].quantity, pb.signals[s].quantity) << cm.name;
      EXPECT_EQ(cb.signals[s].signal, pb.signals[s].signal) << cm.name;
      EXPECT_EQ(cb.signals[s].to_si, pb.signals[s].to_si) << cm.name;
    }
  }
  for (int q = 0; q < vse::app::kQuantityCount; ++q)
    EXPECT_EQ(rav4::kPlausibility.max_rate[q], p.plausibility.max_rate[q]) << q;

  const vse::model::VehicleParams& v = rav4::kVehicle;
  EXPECT_EQ(v.mass, p.vehicle.mass);
  EXPECT_EQ(v.yaw_inertia, p.vehicle.yaw_inertia);
  EXPECT_EQ(v.lf, p.vehicle.lf);
  EXPECT_EQ(v.lr, p.vehicle.lr);
  EXPECT_EQ(v.cg_height, p.vehicle.cg_height);
  EXPECT_EQ(v.mu, p.vehicle.mu);
  EXPECT_EQ(v.steering_ratio, p.vehicle.steering_ratio);
  EXPECT_EQ(v.tires_per_axle, p.vehicle.tires_per_axle);
  EXPECT_EQ(v.tire_lateral.a2, p.vehicle.tire_lateral.a2);
  EXPECT_EQ(v.tire_lateral.a7, p.vehicle.tire_lateral.a7);
  EXPECT_EQ(v.tire_longitudinal.b8, p.vehicle.tire_longitudinal.b8);
  EXPECT_EQ(v.stiffness_source, p.vehicle.stiffness_source);
  EXPECT_EQ(v.front_stiffness_per_load, p.vehicle.front_stiffness_per_load);
  EXPECT_EQ(v.rear_stiffness_per_load, p.vehicle.rear_stiffness_per_load);

  const vse::app::OffsetConfig& o = rav4::kOffsets;
  EXPECT_EQ(o.enabled, p.offsets.enabled);
  EXPECT_EQ(o.min_straight_speed, p.offsets.min_straight_speed);
  EXPECT_EQ(o.max_kinematic_yaw_rate, p.offsets.max_kinematic_yaw_rate);
  EXPECT_EQ(o.max_stationary_speed, p.offsets.max_stationary_speed);
  EXPECT_EQ(o.settle_time, p.offsets.settle_time);
  EXPECT_EQ(o.time_constant, p.offsets.time_constant);
  EXPECT_EQ(o.learned_after, p.offsets.learned_after);
  EXPECT_EQ(o.max_yaw_rate_offset, p.offsets.max_yaw_rate_offset);
  EXPECT_EQ(o.max_lateral_accel_offset, p.offsets.max_lateral_accel_offset);
  EXPECT_EQ(o.initial_yaw_rate, p.offsets.initial_yaw_rate);
  EXPECT_EQ(o.initial_lateral_accel, p.offsets.initial_lateral_accel);

  const vse::estimator::TunableOptions& t = rav4::kTunables;
  EXPECT_EQ(t.adapted_noise, p.tunables.adapted_noise);
  EXPECT_EQ(t.input_noise, p.tunables.input_noise);
  EXPECT_EQ(t.q_form, p.tunables.q_form);
  EXPECT_EQ(t.q0, p.tunables.q0);
  EXPECT_EQ(t.r0, p.tunables.r0);
  EXPECT_EQ(t.stiffness_uncertainty, p.tunables.stiffness_uncertainty);
  EXPECT_EQ(t.lowest_friction, p.tunables.lowest_friction);
}

// Every frame the loop sends over the RAV4 log, run as vse-firmware --step-on imu runs it.
std::vector<vse::hal::CanFrame> sentOverTheLog(const vse::app::InputProtocol& protocol,
                                               const vse::app::ProfileSettings& settings) {
  using Bus = vse::hal::MemoryBus<256>;
  using Loop = FirmwareLoop<Bus, ManualClock, vse::estimator::MlpRaekf<double>>;
  LoopConfig loop_config;
  loop_config.trigger = vse::app::StepTrigger::kImuFrame;
  vse::app::applyProfile(settings, loop_config);
  auto config = vse::estimator::defaultConfig();
  vse::app::applyProfile(settings, config);
  config.dt = protocol.triggerCycleMs() * 1e-3;
  Bus bus;
  ManualClock clock{0};
  Loop loop(bus, clock, loop_config, config, vse::test::kMlpRaekf, protocol);

  std::ifstream in(std::string(VSE_SOURCE_DIR) + "/tests/data/rav4/bus0.candump.log");
  vse::test::SentFrames sent;
  std::string line;
  while (std::getline(in, line)) {
    vse::hal::CandumpRecord r;
    if (vse::hal::parseCandumpLine(line, r) != vse::hal::CandumpParse::kOk) continue;
    EXPECT_TRUE(bus.inject(r.frame, r.timestamp_ns));
    loop.pump();
    sent.collect(bus);
  }
  EXPECT_TRUE(loop.counters().balanced());
  EXPECT_GT(loop.counters().steps, 4'900u);
  return sent.frames;
}

TEST(CompiledProfile, TheRav4LogGivesTheLoadedProfilesFramesBitForBit) {
  const vse::profile::VehicleProfile& p = loadedRav4();
  const auto loaded = sentOverTheLog(p.protocol, p.settings());
  const auto compiled = sentOverTheLog(rav4::kInputProtocol, rav4::kSettings);
  ASSERT_GT(loaded.size(), 20'000u);
  ASSERT_EQ(compiled.size(), loaded.size());
  for (std::size_t i = 0; i < loaded.size(); ++i) {
    ASSERT_EQ(compiled[i].id, loaded[i].id) << "frame " << i;
    ASSERT_EQ(compiled[i].len, loaded[i].len) << "frame " << i;
    for (int b = 0; b < compiled[i].len; ++b)
      ASSERT_EQ(compiled[i].data[b], loaded[i].data[b]) << "frame " << i << " byte " << b;
  }
}

}  // namespace
