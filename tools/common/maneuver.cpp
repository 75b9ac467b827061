#include "maneuver.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>

#include "vse/model/tire.hpp"

namespace vse::tools {

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr double kStart = 2.0;  // s, steering starts here in every built-in
}  // namespace

double Maneuver::steadyStateSteer(const model::VehicleParams& car, double speed, double ay) {
  const double cf = model::AxleCorneringStiffness<double>(car, true)(car.staticFrontLoad());
  const double cr = model::AxleCorneringStiffness<double>(car, false)(car.staticRearLoad());
  const double L = car.wheelbase();
  const double understeer = car.mass / L * (car.lr / cf - car.lf / cr);  // rad per m/s^2
  return (L / (speed * speed) + understeer) * ay;
}

double Maneuver::standardAx(double t) {
  if (t < 1.0) return 0.0;
  if (t < 2.0) return 1.0;
  if (t < 10.0) return 0.0;
  if (t < 12.0) return -2.0;
  if (t < 15.0) return -0.5;
  return 0.0;
}

bool Maneuver::builtIn(const std::string& name, const model::VehicleParams& car, double speed,
                       Maneuver& out) {
  out = Maneuver{};
  out.name_ = name;
  out.speed_ = speed;
  out.ratio_ = car.steering_ratio;
  out.steer_per_ay_ = steadyStateSteer(car, speed, 1.0);
  out.amplitude_ = 0.3 * model::kGravity * out.steer_per_ay_;
  if (name == "sine") {
    out.kind_ = Kind::kSine;
  } else if (name == "dlc") {
    out.kind_ = Kind::kDoubleLaneChange;
  } else if (name == "jturn") {
    out.kind_ = Kind::kJTurn;
  } else if (name == "fishhook") {
    out.kind_ = Kind::kFishhook;
  } else if (name == "slalom") {
    out.kind_ = Kind::kSlalom;
    out.slalom_frequency_ = speed / (2.0 * 18.0);
  } else {
    return false;
  }
  return true;
}

bool Maneuver::fromCsv(const std::string& text, Maneuver& out, std::string& error) {
  out = Maneuver{};
  out.kind_ = Kind::kProfile;
  out.name_ = "profile";
  std::size_t pos = 0, line = 0;
  bool header = false;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    std::string row = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line;
    if (!row.empty() && row.back() == '\r') row.pop_back();
    if (row.empty() || row[0] == '#') continue;
    if (!header) {
      header = true;
      if (row != "t,delta,ax") {
        error = "line " + std::to_string(line) + ": header must be 't,delta,ax'";
        return false;
      }
      continue;
    }
    double v[3];
    const char* p = row.data();
    const char* end = row.data() + row.size();
    for (int k = 0; k < 3; ++k) {
      const auto r = std::from_chars(p, end, v[k]);
      if (r.ec != std::errc() || !std::isfinite(v[k]) ||
          (k < 2 && (r.ptr == end || *r.ptr != ',')) || (k == 2 && r.ptr != end)) {
        error = "line " + std::to_string(line) + ": expected three numbers 't,delta,ax'";
        return false;
      }
      p = r.ptr + 1;
    }
    if (!out.t_.empty() && !(v[0] > out.t_.back())) {
      error = "line " + std::to_string(line) + ": time does not increase";
      return false;
    }
    out.t_.push_back(v[0]);
    out.delta_.push_back(v[1]);
    out.ax_.push_back(v[2]);
  }
  if (out.t_.empty()) {
    error = "profile has no rows";
    return false;
  }
  return true;
}

// Handwheel angle ramped from 0 at t0 with `rate` (rad/s handwheel) to `target` (rad handwheel),
// returned as a road-wheel angle.
double Maneuver::handwheelRamp(double t, double t0, double rate, double target) const {
  if (t <= t0) return 0.0;
  const double hw = std::min(std::abs(target), rate * (t - t0));
  return std::copysign(hw, target) / ratio_;
}

DriverInput Maneuver::at(double t) const {
  DriverInput in;
  in.ax = standardAx(t);
  const double A = amplitude_;
  switch (kind_) {
    case Kind::kSine:
      in.delta = t < kStart ? 0.0 : A * std::sin(2.0 * kPi * 0.5 * (t - kStart));
      break;
    case Kind::kDoubleLaneChange: {
      // delta follows the lateral acceleration of each lane change through the steady-state gain.
      const double T = 2.5, Y = 3.5, hold = 25.0 / speed_;
      const double gain = steer_per_ay_;
      const double ay_peak = 2.0 * kPi * Y / (T * T);
      double ay = 0.0;
      const double t1 = t - kStart, t2 = t - kStart - T - hold;
      if (t1 > 0.0 && t1 < T) ay = ay_peak * std::sin(2.0 * kPi * t1 / T);
      if (t2 > 0.0 && t2 < T) ay = -ay_peak * std::sin(2.0 * kPi * t2 / T);
      in.delta = gain * ay;
      break;
    }
    case Kind::kJTurn:
      in.delta = handwheelRamp(t, kStart, 1000.0 * kDeg, 8.0 * A * ratio_);
      break;
    case Kind::kFishhook: {
      const double rate = 720.0 * kDeg, peak = 6.5 * A * ratio_;  // handwheel
      const double t_up = peak / rate, dwell = 0.25, t_cross = 2.0 * peak / rate, hold = 3.0;
      const double t1 = kStart + t_up;  // at +peak
      const double t2 = t1 + dwell;     // countersteer starts
      const double t3 = t2 + t_cross;   // at -peak
      const double t4 = t3 + hold;      // return starts
      double hw = 0.0;
      if (t <= kStart) {
        hw = 0.0;
      } else if (t < t1) {
        hw = rate * (t - kStart);
      } else if (t < t2) {
        hw = peak;
      } else if (t < t3) {
        hw = peak - rate * (t - t2);
      } else if (t < t4) {
        hw = -peak;
      } else {
        hw = std::min(0.0, -peak + rate * (t - t4));
      }
      in.delta = hw / ratio_;
      break;
    }
    case Kind::kSlalom: {
      const double t1 = t - kStart;
      in.delta = (t1 > 0.0 && t1 < 5.0 / slalom_frequency_)
                     ? 2.0 * A * std::sin(2.0 * kPi * slalom_frequency_ * t1)
                     : 0.0;
      break;
    }
    case Kind::kProfile: {
      if (t <= t_.front()) return {delta_.front(), ax_.front()};
      if (t >= t_.back()) return {delta_.back(), ax_.back()};
      const auto it = std::upper_bound(t_.begin(), t_.end(), t);
      const std::size_t i = static_cast<std::size_t>(it - t_.begin());
      const double w = (t - t_[i - 1]) / (t_[i] - t_[i - 1]);
      return {delta_[i - 1] + w * (delta_[i] - delta_[i - 1]),
              ax_[i - 1] + w * (ax_[i] - ax_[i - 1])};
    }
  }
  return in;
}

}  // namespace vse::tools
