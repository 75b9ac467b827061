// Simulates a manoeuvre with a truth model and samples what the car's sensors would report.
//
// Truth modes:
//   kMagicFormula  model::TruthModel: Pacejka lateral tires, friction circle, load transfer (the
//                  default; the honest test of a linear-tire estimator)
//   kMatched       the estimator's own discrete model: the linear single-track model
//                  (model::SingleTrackModel) stepped by its explicit Euler transition (eq 26) at
//                  the sensor period, with each sample's input held over the period, and the
//                  axle forces prescribed as in the Magic Formula mode. The setting in which the
//                  paper's figures arise (NOTES section 3): the estimator's model is exact.
// The Magic Formula truth integrates with RK4 at `fine_step` (1 ms), inputs held over each fine
// step; the matched truth ignores `fine_step`.
//
// Sensors, sampled every `period`: steering angle, longitudinal and lateral acceleration at the
// CG, yaw rate, and longitudinal speed (wheel-speed based), each with white Gaussian noise of the
// documented default sigma (NOTES section 5, ESC-class sensors):
//   delta 1e-4 rad road wheel (0.1 deg at the handwheel), ax 0.1 m/s^2, vx 0.03 m/s,
//   r 2.5e-3 rad/s (0.14 deg/s), ay 0.1 m/s^2,
// optional constant biases (r, ay, ax) and a speed scale error (vx_measured = (1 + e) vx).
// The noise comes from a seeded xoshiro256** (gaussian_noise.hpp): same seed, same bits.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "maneuver.hpp"
#include "sensor_log.hpp"
#include "vse/model/truth_model.hpp"

namespace vse::tools {

enum class TruthMode { kMagicFormula, kMatched };

struct SensorNoise {
  double delta = 1e-4;  // rad
  double ax = 0.1;      // m/s^2
  double vx = 0.03;     // m/s
  double r = 2.5e-3;    // rad/s
  double ay = 0.1;      // m/s^2
};

struct SensorErrors {
  double bias_r = 0.0;    // rad/s
  double bias_ay = 0.0;   // m/s^2
  double bias_ax = 0.0;   // m/s^2
  double vx_scale = 0.0;  // relative, e.g. 0.01 for +1 %
};

struct SimulationConfig {
  model::VehicleParams car = model::paperVehicle();
  TruthMode truth = TruthMode::kMagicFormula;
  model::TruthOptions truth_options{};
  double initial_speed = 30.0;  // m/s
  double period = 0.01;         // s, sensor sample period
  double duration = 20.0;       // s
  double fine_step = 0.001;     // s, truth integration step
  std::uint64_t seed = 1;
  SensorNoise noise{};
  SensorErrors errors{};
};

struct SimulatedSample {
  double t;
  double delta, ax, vx, r, ay;  // what the sensors report
  double vx_true, vy_true, r_true, fxf_true, fxr_true, beta_true, ay_true, delta_true, ax_true;
};

std::vector<SimulatedSample> simulate(const Maneuver& maneuver, const SimulationConfig& config);

// The sensor CSV vse-estimate reads, with the truth columns appended.
std::string toCsv(const std::vector<SimulatedSample>& samples);

// The same as a parsed log (no text round trip), truth columns as extras.
SensorLog toSensorLog(const std::vector<SimulatedSample>& samples);

}  // namespace vse::tools
