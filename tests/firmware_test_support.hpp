// Drives the firmware loop on the in-memory bus: a car that sends the three sensor frames of a
// steady turn, and helpers that decode what the firmware sent.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "sensor_frames.hpp"
#include "vse/app/firmware_loop.hpp"
#include "vse/can/codec.hpp"
#include "vse/hal/memory_bus.hpp"
#include "vse/protocol/vse_protocol.hpp"

namespace vse::test {

inline constexpr std::int64_t kMs = 1'000'000;
inline constexpr estimator::Technique kMlpRaekf{estimator::FilterKind::kEkf,
                                                estimator::AdaptKind::kMlp};

// A steady left turn at `speed` and `yaw_rate`, with the paper's steering ratio.
struct SteadyTurn {
  double speed = 20.0;    // m/s
  double yaw_rate = 0.1;  // rad/s
  double steering_ratio = 16.0;
  double wheelbase = 2.57;  // m
  tools::SensorFrameEncoder encoder;

  template <typename Bus>
  void send(Bus& bus, std::int64_t t, bool steering = true, bool imu = true,
            bool speed_frame = true) {
    if (steering) {
      const double delta = std::atan(yaw_rate * wheelbase / speed);
      bus.inject(encoder.steering(delta * steering_ratio), t);
    }
    if (speed_frame) bus.inject(encoder.speed(speed), t + 300'000);
    if (imu) bus.inject(encoder.imu(yaw_rate, speed * yaw_rate, 0.0), t + 600'000);
  }
};

struct SentFrames {
  std::vector<hal::CanFrame> frames;

  template <typename Bus>
  void collect(Bus& bus) {
    hal::CanFrame f;
    while (bus.takeSent(f)) frames.push_back(f);
  }
  // Physical values of one signal over every frame of a message.
  std::vector<double> series(const can::MessageDef& m, std::uint8_t signal) const {
    std::vector<double> out;
    for (const hal::CanFrame& f : frames) {
      if (f.id == m.id) out.push_back(can::decode(f.data, m.signal(signal)).value);
    }
    return out;
  }
};

}  // namespace vse::test
