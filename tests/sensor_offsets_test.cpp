// Sensor offsets: the learning rules of vse/app/sensor_offsets.hpp, and, through the firmware
// loop on simulated data with a synthetic yaw-rate and lateral-acceleration offset added, that
// the offset is found and removed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <random>
#include <sstream>

#include "firmware_test_support.hpp"
#include "maneuver.hpp"
#include "simulator.hpp"
#include "vse/app/sensor_offsets.hpp"

namespace {

using vse::app::OffsetConfig;
using vse::app::OffsetState;
using vse::app::SensorOffsetEstimator;
using vse::test::kMs;

constexpr double kPeriod = 0.01;  // s
constexpr double kWheelbase = 2.57;

// Runs `seconds` of samples at 100 Hz with the given conditions; returns the next time.
std::int64_t feed(SensorOffsetEstimator<>& e, std::int64_t t, double seconds, double speed,
                  double delta, double yaw, double ay, std::mt19937& rng, double noise = 2.5e-3) {
  std::normal_distribution<double> n(0.0, 1.0);
  const int steps = static_cast<int>(std::lround(seconds / kPeriod));
  for (int i = 0; i < steps; ++i, t += 10 * kMs) {
    e.update(t, true, speed, delta, true, yaw + noise * n(rng), true, ay + 0.1 * n(rng));
  }
  return t;
}

TEST(SensorOffsets, LearnsWhileStationaryThenApplies) {
  SensorOffsetEstimator e(OffsetConfig{}, kWheelbase, kPeriod);
  std::mt19937 rng(1);
  EXPECT_EQ(e.state(), OffsetState::kInitial);
  std::int64_t t = feed(e, 0, 0.99, 0.0, 0.0, 0.006, -0.2, rng);
  EXPECT_EQ(e.state(), OffsetState::kInitial) << "nothing averaged within the settle time";
  t = feed(e, t, 3.0, 0.0, 0.0, 0.006, -0.2, rng);
  EXPECT_EQ(e.state(), OffsetState::kLearning);
  EXPECT_EQ(e.yawRate(), 0.0) << "the initial value stays applied while learning";
  feed(e, t, 3.0, 0.0, 0.0, 0.006, -0.2, rng);
  EXPECT_EQ(e.state(), OffsetState::kLearned);
  EXPECT_NEAR(e.yawRate(), 0.006, 3e-4);  // 500 samples of 2.5e-3 noise: sigma 1.1e-4
  EXPECT_NEAR(e.lateralAccel(), -0.2, 0.015);
}

// A float loop's estimator (SensorOffsetEstimator<float>) qualifies the same samples as the
// double one and averages them to float's rounding: the same states and counts through a
// stationary start, straight driving past the 30 s window and a turn.
TEST(SensorOffsets, FloatQualifiesTheSameSamplesAndAveragesThemToFloatRounding) {
  SensorOffsetEstimator<double> d(OffsetConfig{}, kWheelbase, kPeriod);
  SensorOffsetEstimator<float> f(OffsetConfig{}, kWheelbase, kPeriod);
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  double yaw_difference = 0.0, ay_difference = 0.0;
  std::int64_t t = 0;
  for (int i = 0; i < 6000; ++i, t += 10 * kMs) {
    const double speed = i < 2000 ? 0.0 : 25.0;   // m/s: stationary, then straight
    const double delta = i < 5000 ? 1e-4 : 0.01;  // rad: then a turn, which does not qualify
    const double yaw = 0.006 + 2.5e-3 * n(rng);   // rad/s
    const double ay = -0.2 + 0.1 * n(rng);        // m/s^2
    d.update(t, true, speed, delta, true, yaw, true, ay);
    f.update(t, true, static_cast<float>(speed), static_cast<float>(delta), true,
             static_cast<float>(yaw), true, static_cast<float>(ay));
    ASSERT_EQ(f.state(), d.state()) << "sample " << i;
    ASSERT_EQ(f.samples(), d.samples()) << "sample " << i;
    yaw_difference =
        std::max(yaw_difference, std::fabs(static_cast<double>(f.yawRate()) - d.yawRate()));
    ay_difference = std::max(ay_difference,
                             std::fabs(static_cast<double>(f.lateralAccel()) - d.lateralAccel()));
  }
  EXPECT_EQ(d.state(), OffsetState::kLearned);
  EXPECT_EQ(d.samples(), 4900u);
  // Each float update rounds the mean (2^-24 of 0.006 rad/s, of 0.2 m/s^2) and the sample, and
  // the 30 s fading mean keeps some 3,000 of those errors: about sqrt(3,000) of them in all, 2e-8
  // and 7e-7, bounded here with a factor of about 2.5 (measured: 4.9e-9 and 2.1e-7).
  EXPECT_LT(yaw_difference, 5e-8);  // rad/s, against a 2.5e-3 rad/s sample noise
  EXPECT_LT(ay_difference, 2e-6);   // m/s^2
  std::printf("float against double: yaw-rate offset %.2e rad/s, lateral %.2e m/s^2\n",
              yaw_difference, ay_difference);
}

TEST(SensorOffsets, LearnsWhileDrivingStraightButNotInATurn) {
  std::mt19937 rng(2);
  SensorOffsetEstimator straight(OffsetConfig{}, kWheelbase, kPeriod);
  feed(straight, 0, 10.0, 25.0, 1e-4, -0.0065, 0.1, rng);  // kinematic yaw 1e-3 rad/s
  EXPECT_EQ(straight.state(), OffsetState::kLearned);
  EXPECT_NEAR(straight.yawRate(), -0.0065, 3e-4);

  SensorOffsetEstimator turning(OffsetConfig{}, kWheelbase, kPeriod);
  feed(turning, 0, 10.0, 25.0, 0.01, 0.1, 2.5, rng);  // kinematic yaw 0.097 rad/s
  EXPECT_EQ(turning.state(), OffsetState::kInitial);
  EXPECT_EQ(turning.samples(), 0u);

  SensorOffsetEstimator slow(OffsetConfig{}, kWheelbase, kPeriod);
  feed(slow, 0, 10.0, 2.0, 0.0, 0.0, 0.0, rng);  // neither stationary nor at speed
  EXPECT_EQ(slow.samples(), 0u);
}

TEST(SensorOffsets, ShortStraightsBetweenTurnsDoNotCount) {
  std::mt19937 rng(3);
  SensorOffsetEstimator e(OffsetConfig{}, kWheelbase, kPeriod);
  std::int64_t t = 0;
  for (int i = 0; i < 20; ++i) {  // 0.8 s straight, 0.5 s turning: never settles
    t = feed(e, t, 0.8, 25.0, 0.0, 0.0, 0.0, rng);
    t = feed(e, t, 0.5, 25.0, 0.02, 0.2, 5.0, rng);
  }
  EXPECT_EQ(e.samples(), 0u);
}

TEST(SensorOffsets, AnImplausibleOffsetIsClampedAndFlagged) {
  std::mt19937 rng(4);
  SensorOffsetEstimator e(OffsetConfig{}, kWheelbase, kPeriod);
  feed(e, 0, 10.0, 0.0, 0.0, 0.1, 0.0, rng);  // 5.7 deg/s: beyond the 2 deg/s limit
  EXPECT_EQ(e.state(), OffsetState::kLimited);
  EXPECT_EQ(e.yawRate(), OffsetConfig{}.max_yaw_rate_offset);
}

TEST(SensorOffsets, FollowsADriftWithItsTimeConstant) {
  std::mt19937 rng(5);
  OffsetConfig c;
  c.time_constant = 10.0;
  SensorOffsetEstimator e(c, kWheelbase, kPeriod);
  std::int64_t t = feed(e, 0, 21.0, 0.0, 0.0, 0.004, 0.0, rng, 0.0);
  EXPECT_NEAR(e.yawRate(), 0.004, 1e-12);
  feed(e, t, 10.0, 0.0, 0.0, 0.008, 0.0, rng, 0.0);  // one time constant after a step
  EXPECT_NEAR(e.yawRate(), 0.008 - 0.004 * std::exp(-1.0), 5e-5);
}

TEST(SensorOffsets, DisabledKeepsTheInitialValues) {
  std::mt19937 rng(6);
  OffsetConfig c;
  c.enabled = false;
  c.initial_yaw_rate = 0.001;
  SensorOffsetEstimator e(c, kWheelbase, kPeriod);
  feed(e, 0, 10.0, 0.0, 0.0, 0.006, 0.3, rng);
  EXPECT_EQ(e.state(), OffsetState::kInitial);
  EXPECT_EQ(e.yawRate(), 0.001);
  EXPECT_EQ(e.lateralAccel(), 0.0);
}

// 10 s of straight driving at 30 m/s, then the standard sine steer (0.5 Hz, amplitude A) for
// 10 s, as a profile: the offset is learned on the straight and removed in the manoeuvre.
struct OffsetRun {
  double r_rmse, beta_rmse, learned_yaw, learned_ay;
  OffsetState state;
};

OffsetRun runWithOffsets(double bias_r, double bias_ay, bool compensate) {
  vse::tools::SimulationConfig sim;
  vse::tools::Maneuver sine;
  EXPECT_TRUE(vse::tools::Maneuver::builtIn("sine", sim.car, 30.0, sine));
  std::ostringstream csv;
  csv << "t,delta,ax\n";
  for (int i = 0; i <= 2000; ++i) {
    const double t = i * 0.01;
    const double delta =
        t < 10.0 ? 0.0
                 : sine.referenceAmplitude() * std::sin(2.0 * std::numbers::pi * 0.5 * (t - 10.0));
    csv << t << "," << delta << ",0\n";
  }
  vse::tools::Maneuver m;
  std::string error;
  EXPECT_TRUE(vse::tools::Maneuver::fromCsv(csv.str(), m, error)) << error;
  sim.errors.bias_r = bias_r;
  sim.errors.bias_ay = bias_ay;
  const auto samples = vse::tools::simulate(m, sim);

  // The default technique and tunables (MLP-RAEKF adapting Q).
  using Bus = vse::hal::MemoryBus<64>;
  using Loop = vse::app::FirmwareLoop<Bus, vse::hal::ManualClock, vse::estimator::MlpRaekf<double>>;
  Bus bus;
  vse::hal::ManualClock clock{0};
  vse::app::LoopConfig config;
  config.offsets.enabled = compensate;
  auto filter_config = vse::estimator::defaultConfig();
  const auto loop = std::make_unique<Loop>(
      bus, clock, config, filter_config,
      vse::estimator::Technique{vse::estimator::FilterKind::kEkf, vse::estimator::AdaptKind::kMlp});
  vse::tools::SensorFrameEncoder car;
  std::vector<double> r_err, beta_err;
  std::int64_t t = 0;
  for (const auto& s : samples) {
    bus.inject(car.steering(s.delta * sim.car.steering_ratio), t);
    bus.inject(car.speed(s.vx), t + 300'000);
    bus.inject(car.imu(s.r, s.ay, s.ax), t + 600'000);
    clock.sleepUntil(t + 5 * kMs);
    loop->cycle();
    vse::hal::CanFrame drop;
    while (bus.takeSent(drop)) {
    }
    if (s.t >= 10.0) {
      r_err.push_back(loop->last().yaw_rate - s.r_true);
      beta_err.push_back(loop->last().sideslip - s.beta_true);
    }
    t += 10 * kMs;
  }
  auto rms = [](const std::vector<double>& e) {
    double sum = 0;
    for (double x : e) sum += x * x;
    return std::sqrt(sum / static_cast<double>(e.size()));
  };
  return {rms(r_err), rms(beta_err), loop->offsets().yawRate(), loop->offsets().lateralAccel(),
          loop->offsets().state()};
}

TEST(SensorOffsets, ASyntheticOffsetIsFoundAndRemovedInTheLoop) {
  const double bias_r = 0.5 * vse::app::kDegToRad;  // rad/s
  const double bias_ay = 0.2;                       // m/s^2
  const OffsetRun clean = runWithOffsets(0.0, 0.0, true);
  const OffsetRun compensated = runWithOffsets(bias_r, bias_ay, true);
  const OffsetRun raw = runWithOffsets(bias_r, bias_ay, false);
  std::printf(
      "sine after 10 s straight, r RMSE / beta RMSE: no offset %.3g / %.3g, offset compensated "
      "%.3g / %.3g, offset not compensated %.3g / %.3g; learned %.4f deg/s, %.4f m/s^2\n",
      clean.r_rmse, clean.beta_rmse, compensated.r_rmse, compensated.beta_rmse, raw.r_rmse,
      raw.beta_rmse, compensated.learned_yaw / vse::app::kDegToRad, compensated.learned_ay);
  EXPECT_EQ(compensated.state, OffsetState::kLearned);
  EXPECT_NEAR(compensated.learned_yaw, bias_r, 0.02 * vse::app::kDegToRad);
  EXPECT_NEAR(compensated.learned_ay, bias_ay, 0.02);
  EXPECT_NEAR(clean.learned_yaw, 0.0, 0.02 * vse::app::kDegToRad);
  // Removed: the compensated run is as good as the one without an offset, the raw one is not.
  EXPECT_LT(compensated.r_rmse, 1.1 * clean.r_rmse);
  EXPECT_LT(compensated.beta_rmse, 1.2 * clean.beta_rmse);
  EXPECT_GT(raw.r_rmse, 2.0 * clean.r_rmse);
}

}  // namespace
