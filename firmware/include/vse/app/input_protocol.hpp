// Which frames and signals feed the estimator, and how each becomes an SI quantity. The default
// is vse's own DBC (firmware/protocol/vse.dbc); another car's DBC is another table like it.
#pragma once

#include <cstdint>
#include <numbers>

#include "vse/can/signal.hpp"
#include "vse/protocol/vse_protocol.hpp"

namespace vse::app {

enum class Quantity : std::uint8_t {
  kSteeringWheelAngle,  // rad, handwheel, left positive
  kYawRate,             // rad/s, left positive
  kLateralAccel,        // m/s^2, left positive
  kLongitudinalAccel,   // m/s^2, forward positive (the ax input)
  kSpeed,               // m/s, negative when reversing
  kCount
};
inline constexpr int kQuantityCount = static_cast<int>(Quantity::kCount);

struct SignalBinding {
  Quantity quantity;
  std::uint8_t signal;  // index into the message's SignalDef table
  double to_si;         // SI value = DBC physical value * to_si
};

struct MessageBinding {
  const can::MessageDef* message;
  SignalBinding signals[4];
  std::uint8_t signal_count;
  bool triggers_step;  // in the per-IMU-frame mode, an accepted frame of this message steps
};

inline constexpr int kMaxInputMessages = 4;

struct InputProtocol {
  MessageBinding messages[kMaxInputMessages];
  std::uint8_t message_count;
};

inline constexpr double kDegToRad = std::numbers::pi / 180.0;
inline constexpr double kKmhToMs = 1.0 / 3.6;

inline constexpr InputProtocol vseInputProtocol() {
  namespace p = vse::protocol;
  return {{{&p::kVseSteering,
            {{Quantity::kSteeringWheelAngle, p::vse_steering::kSteeringWheelAngle, kDegToRad}},
            1,
            false},
           {&p::kVseImu,
            {{Quantity::kYawRate, p::vse_imu::kYawRate, kDegToRad},
             {Quantity::kLateralAccel, p::vse_imu::kLateralAccel, 1.0},
             {Quantity::kLongitudinalAccel, p::vse_imu::kLongitudinalAccel, 1.0}},
            3,
            true},
           {&p::kVseSpeed, {{Quantity::kSpeed, p::vse_speed::kVehicleSpeed, kKmhToMs}}, 1, false}},
          3};
}

}  // namespace vse::app
