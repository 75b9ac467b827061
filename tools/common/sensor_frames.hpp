// The car's side of the bus: encodes sensor values (SI) into the VSE_STEERING, VSE_IMU and
// VSE_SPEED frames of firmware/protocol/vse.dbc, E2E-protected, as a production car sends them.
// vse-sim writes candump logs with it; tests and benchmarks feed the firmware loop with it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "simulator.hpp"
#include "vse/app/input_protocol.hpp"
#include "vse/can/codec.hpp"
#include "vse/can/e2e.hpp"
#include "vse/hal/can_frame.hpp"
#include "vse/protocol/vse_protocol.hpp"

namespace vse::tools {

class SensorFrameEncoder {
 public:
  hal::CanFrame steering(double handwheel_rad) {
    namespace p = vse::protocol;
    hal::CanFrame f = start(p::kVseSteering);
    can::encode(f.data, p::kVseSteering.signal(p::vse_steering::kSteeringWheelAngle),
                handwheel_rad / app::kDegToRad);
    steering_.protect(p::kVseSteering.data_id, f.data, f.len);
    return f;
  }
  hal::CanFrame imu(double yaw_rate, double ay, double ax) {
    namespace p = vse::protocol;
    hal::CanFrame f = start(p::kVseImu);
    can::encode(f.data, p::kVseImu.signal(p::vse_imu::kYawRate), yaw_rate / app::kDegToRad);
    can::encode(f.data, p::kVseImu.signal(p::vse_imu::kLateralAccel), ay);
    can::encode(f.data, p::kVseImu.signal(p::vse_imu::kLongitudinalAccel), ax);
    imu_.protect(p::kVseImu.data_id, f.data, f.len);
    return f;
  }
  hal::CanFrame speed(double vx) {
    namespace p = vse::protocol;
    hal::CanFrame f = start(p::kVseSpeed);
    can::encode(f.data, p::kVseSpeed.signal(p::vse_speed::kVehicleSpeed), vx / app::kKmhToMs);
    speed_.protect(p::kVseSpeed.data_id, f.data, f.len);
    return f;
  }

 private:
  static hal::CanFrame start(const can::MessageDef& m) {
    hal::CanFrame f;
    f.id = m.id;
    f.len = m.dlc;
    return f;
  }
  can::E2eSender steering_, imu_, speed_;
};

// Offsets of the three frames within one sample period, as on a real bus where senders are not
// in phase. The IMU frame comes last, so a per-IMU-frame step sees the same period's steering
// and speed.
inline constexpr std::int64_t kSteeringOffsetNs = 0;
inline constexpr std::int64_t kSpeedOffsetNs = 300'000;
inline constexpr std::int64_t kImuOffsetNs = 600'000;

// A candump log of the sensor frames of a simulation, starting at start_ns (log clock).
std::string toCandump(const std::vector<SimulatedSample>& samples, double steering_ratio,
                      std::int64_t start_ns, const std::string& interface);

}  // namespace vse::tools
