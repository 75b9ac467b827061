// Driver inputs for simulation: the built-in manoeuvres (NOTES section 4) and a user's own
// profile. Each gives the road-wheel steering angle delta(t) (rad) and the demanded longitudinal
// acceleration ax(t) (m/s^2) at any time.
//
// Amplitudes are defined from the reference amplitude A: the road-wheel angle that gives 0.3 g
// in steady state at the initial speed on the linear single-track model of the car (understeer
// gradient from the estimator's stiffness). For the paper's car at 30 m/s A = 0.534 deg road
// wheel, 8.54 deg at the handwheel (ratio 16). Handwheel rates are converted with the steering
// ratio.
//
//   sine      continuous 0.5 Hz sine of amplitude A from t = 2 s (ISO 7401 style)
//   dlc       ISO 3888-1 double lane change, open loop: two full-sine lateral-acceleration lane
//             changes of Y = 3.5 m in T = 2.5 s each (ay peak 2 pi Y / T^2 = 3.5 m/s^2), the
//             second opposite, separated by the 25 m side-lane section (0.83 s at 30 m/s),
//             from t = 2 s. (The standard's 30 m lane-change section would take 1 s at 30 m/s and
//             need 22 m/s^2, beyond any tire: the open-loop form of NOTES section 4 is used.)
//   jturn     NHTSA J-turn: handwheel at 1000 deg/s to 8 A from t = 2 s, held
//   fishhook  NHTSA fishhook: 720 deg/s to 6.5 A from t = 2 s, 0.25 s dwell, 720 deg/s to
//             -6.5 A, held 3 s, back to zero at 720 deg/s
//   slalom    sine at f = V / (2 s) with cones s = 18 m apart (0.83 Hz at 30 m/s), amplitude 2 A,
//             from t = 2 s for five periods (the ideal cone path would need far more than mu g at
//             30 m/s; NOTES section 4)
//
// The ax profile is the same for all built-ins, with constant, acceleration and deceleration
// phases as in the paper: 0 until 1 s, +1.0 m/s^2 to 2 s, 0 to 10 s, -2.0 m/s^2 (braking) to
// 12 s, -0.5 m/s^2 (coasting) to 15 s, 0 after. The transient manoeuvres (dlc, fishhook, slalom)
// are over by 10 s, so they run at constant speed as their standards prescribe; the sine and the
// J-turn, whose steering lasts, get braking and coasting in the turn.
#pragma once

#include <string>
#include <vector>

#include "vse/model/vehicle_params.hpp"

namespace vse::tools {

struct DriverInput {
  double delta = 0.0;  // road-wheel angle, rad
  double ax = 0.0;     // demanded longitudinal acceleration, m/s^2
};

class Maneuver {
 public:
  enum class Kind { kSine, kDoubleLaneChange, kJTurn, kFishhook, kSlalom, kProfile };

  // A built-in manoeuvre by name (sine, dlc, jturn, fishhook, slalom); false if unknown.
  static bool builtIn(const std::string& name, const model::VehicleParams& car, double speed,
                      Maneuver& out);
  // A user's profile: CSV `t,delta,ax` (s, rad, m/s^2), linearly interpolated, held after its
  // end. False with a message naming the line on error.
  static bool fromCsv(const std::string& text, Maneuver& out, std::string& error);

  DriverInput at(double t) const;
  double steer(double t) const { return at(t).delta; }
  Kind kind() const { return kind_; }
  const std::string& name() const { return name_; }
  double referenceAmplitude() const { return amplitude_; }  // A, rad road wheel
  double steeringRatio() const { return ratio_; }

  // Road-wheel angle for a steady-state lateral acceleration ay at speed v on the linear model.
  static double steadyStateSteer(const model::VehicleParams& car, double speed, double ay);

  static double standardAx(double t);

 private:
  double handwheelRamp(double t, double t0, double rate, double target) const;

  Kind kind_ = Kind::kSine;
  std::string name_;
  double amplitude_ = 0.0;     // A, rad road wheel
  double steer_per_ay_ = 0.0;  // steady-state road-wheel angle per m/s^2 of ay
  double ratio_ = 16.0;
  double speed_ = 30.0;
  double slalom_frequency_ = 0.0;
  std::vector<double> t_, delta_, ax_;  // profile samples
};

}  // namespace vse::tools
