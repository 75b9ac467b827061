// Which frames and signals feed the estimator, and how each becomes an SI quantity. The default
// is vse's own DBC (firmware/protocol/vse.dbc); a car's own DBC comes in through a vehicle
// profile (vse/profile/vehicle_profile.hpp), which builds the same table at start-up.
#pragma once

#include <cstdint>
#include <numbers>

#include "vse/can/signal.hpp"
#include "vse/protocol/vse_protocol.hpp"

namespace vse::app {

// ISO 8855 conventions: x forward, y left, z up.
enum class Quantity : std::uint8_t {
  kSteeringWheelAngle,  // rad, handwheel, left positive
  kYawRate,             // rad/s, left positive
  kLateralAccel,        // m/s^2, left positive
  kLongitudinalAccel,   // m/s^2, forward positive (the ax input)
  kSpeed,               // m/s, negative when reversing
  kCount
};
inline constexpr int kQuantityCount = static_cast<int>(Quantity::kCount);

// One term of a quantity: quantity += to_si * (the signal's DBC physical value). A quantity
// may have several terms in one message (a handwheel angle in a coarse and a fine signal, a
// speed as the mean of four wheel speeds); to_si carries the unit conversion, the sign and the
// term's weight.
struct SignalBinding {
  Quantity quantity;
  std::uint8_t signal;  // index into the message's SignalDef table
  double to_si;
};

inline constexpr int kMaxBindingsPerMessage = 8;
inline constexpr int kMaxInputMessages = 4;

struct MessageBinding {
  const can::MessageDef* message;
  SignalBinding signals[kMaxBindingsPerMessage];
  std::uint8_t signal_count;
  bool triggers_step;  // in the per-IMU-frame mode, an accepted frame of this message steps
};

struct InputProtocol {
  MessageBinding messages[kMaxInputMessages];
  std::uint8_t message_count;

  // Index of the message that carries quantity q, -1 if none does.
  constexpr int messageOf(Quantity q) const {
    for (int i = 0; i < message_count; ++i) {
      for (int s = 0; s < messages[i].signal_count; ++s) {
        if (messages[i].signals[s].quantity == q) return i;
      }
    }
    return -1;
  }
  // The cycle time of the message that steps the filter in the per-IMU-frame mode, ms.
  constexpr int triggerCycleMs() const {
    for (int i = 0; i < message_count; ++i) {
      if (messages[i].triggers_step) return messages[i].message->cycle_ms;
    }
    return 0;
  }
};

// A message's cycle time, ns: its DBC GenMsgCycleTime, or 10 ms where the DBC gives none.
constexpr std::int64_t cycleNs(const can::MessageDef& m) {
  return std::int64_t{m.cycle_ms > 0 ? m.cycle_ms : 10} * 1'000'000;
}

inline constexpr double kDegToRad = std::numbers::pi / 180.0;
inline constexpr double kKmhToMs = 1.0 / 3.6;

// vse's own protocol (firmware/protocol/vse.dbc), a constant: on an ECU it stays in flash, and a
// decoder refers to it rather than holding a copy.
inline constexpr InputProtocol kVseInputProtocol = [] {
  namespace p = vse::protocol;
  return InputProtocol{
      {{&p::kVseSteering,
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
}();
constexpr const InputProtocol& vseInputProtocol() {
  return kVseInputProtocol;
}

}  // namespace vse::app
