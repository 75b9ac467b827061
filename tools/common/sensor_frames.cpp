#include "sensor_frames.hpp"

#include <cmath>

#include "vse/hal/candump.hpp"

namespace vse::tools {

std::string toCandump(const std::vector<SimulatedSample>& samples, double steering_ratio,
                      std::int64_t start_ns, const std::string& interface) {
  SensorFrameEncoder enc;
  std::string out;
  char line[96];
  auto put = [&](std::int64_t t, const hal::CanFrame& f) {
    const std::size_t n = hal::formatCandumpLine(line, sizeof line, t, interface, f);
    out.append(line, n);
    out.push_back('\n');
  };
  for (const SimulatedSample& s : samples) {
    const std::int64_t t = start_ns + static_cast<std::int64_t>(std::llround(s.t * 1e9));
    put(t + kSteeringOffsetNs, enc.steering(s.delta * steering_ratio));
    put(t + kSpeedOffsetNs, enc.speed(s.vx));
    put(t + kImuOffsetNs, enc.imu(s.r, s.ay, s.ax));
  }
  return out;
}

}  // namespace vse::tools
