// Filter tunables (SI, double; each filter converts them to its scalar once, at configure time)
// and the two presets: "default" (sane for this car and ESC-class sensors) and "paper"
// (Prakash & Dheer's values, eq 68 and section 5).
#pragma once

#include <array>
#include <string_view>

#include "vse/model/single_track_model.hpp"
#include "vse/model/vehicle_params.hpp"

namespace vse::estimator {

// Floors and ceilings applied to every adapted Q and R diagonal, and ceilings for P. Why these:
// - R floors sit below the quantisation of ordinary CAN signals (0.01 km/h, 0.01 deg/s,
//   0.01 m/s^2 give sigma of a few 1e-3 or less), so a sensor can never be trusted beyond its
//   resolution; R ceilings (2 m/s, 1 rad/s, 4 m/s^2 sigma) keep adaptation from switching a
//   sensor off altogether; the paper's R0 = 0.64 lies inside them.
// - Q floors keep every state's random walk alive (a zero Q lets P collapse and the filter stop
//   listening). The force floor (31.6 N per 10 ms, 316 N per sqrt(s)) is what a brake or throttle
//   application needs: at 0.1 N^2 the MLP-RAEKF drove the force Q there during a steady hold and
//   then took some 2 s to follow a 2.8 kN brake step (matched J-turn, docs/results-commentary.md).
//   Q ceilings are a change in 10 ms no car reaches (1 m/s, 1 rad/s, 10 kN). Both are given per
//   FilterConfig::q_period and scaled to the step, as Q0 is.
// - P ceilings: beyond them a state carries no information; they bound growth during long
//   sensor outages without changing any realistic run.
struct NoiseBounds {
  std::array<double, 5> q_floor = {1e-8, 1e-9, 1e-9, 1e3, 1e3};  // per q_period, SI^2
  std::array<double, 5> q_ceiling = {1.0, 1.0, 1.0, 1e8, 1e8};
  std::array<double, 3> r_floor = {1e-6, 1e-8, 1e-6};
  std::array<double, 3> r_ceiling = {4.0, 1.0, 16.0};
  std::array<double, 5> p_ceiling = {1e4, 1e4, 1e2, 1e12, 1e12};
};

// Chi-square gate on the NIS. Quantiles at probability 0.999 for 1, 2, 3 degrees of freedom: a
// consistent filter rejects one good step in a thousand. After `max_consecutive_rejections`
// rejected steps in a row the filter assumes it is the estimate, not the sensors, that is wrong
// and fuses ungated once (kGateOverride).
struct GateConfig {
  bool enabled = true;
  std::array<double, 3> chi2 = {10.828, 13.816, 16.266};
  int max_consecutive_rejections = 50;
};

// Scaled unscented transform (eq 33-36): lambda = alpha^2 (n + kappa) - n.
struct UnscentedConfig {
  double alpha = 1.0;
  double beta = 2.0;
  double kappa = 0.0;
};

struct FilterConfig {
  double dt = 0.01;  // s, step period
  // s: Q0 and the Q floors and ceilings are variances per this much driving, and each step adds
  // Q0 dt / q_period. A random walk's variance grows with time, not with steps: a filter that
  // steps at 20 ms (a 50 Hz bus) or on a 12 ms IMU cycle keeps the same noise per second. At
  // dt = q_period the factor is exactly 1.
  double q_period = 0.01;
  std::array<double, 5> x0 = {30.0, 0.0, 0.0, 0.0, 0.0};
  std::array<double, 5> p0 = {1.0, 0.25, 0.01, 2.5e7, 2.5e7};  // diagonal of P0, SI^2
  // Diagonal of Q0, variances per q_period (SI^2): the fixed techniques hold it (scaled to the
  // step), the adaptive ones start from it (and hold it adapting R only).
  std::array<double, 5> q0 = {1e-4, 1e-5, 1e-5, 2.5e4, 2.5e4};
  // Diagonal of R0, the measurement variances (m^2/s^2, rad^2/s^2, m^2/s^4): the sensors' data
  // sheets; held there by default (adapt_measurement_noise). Raised to bounds.r_floor if below.
  std::array<double, 3> r0 = {2.5e-3, 1e-5, 1e-2};
  // One-sigma noise of the input sensors: road-wheel angle (rad) and ax (m/s^2), the simulator's
  // documented levels (0.1 deg at the handwheel; an ESC-class accelerometer, NOTES section 5).
  // The inputs are readings, not truths: each predict adds their noise carried through the
  // model, G diag(sd^2) G' with G = df/du (FilterCore::addInputNoise), on top of Q. Through eq
  // 9's load transfer the accelerometer's noise becomes lateral-force noise that grows with the
  // slip angle, which a constant Q cannot follow (matched J-turn, docs/results-commentary.md).
  // Zero switches a term off; the paper treats the inputs as exact (paperConfig).
  std::array<double, 2> input_noise = {1e-4, 0.1};
  // Relative one-sigma of the axle cornering stiffnesses (0.05: known to 5 %), counted as process
  // noise in the same way: each predict adds Gc diag(s^2, s^2) Gc' q_period / dt, Gc =
  // df/d(dC/C) (FilterCore::addStiffnessNoise). Gc grows with dt, and unlike a sensor's noise the
  // model's error does not average out over more samples, so the factor q_period / dt keeps its
  // variance per second independent of the step, as Q's is. The same error moves the ay
  // prediction, so each update adds Ga diag(s^2, s^2) Ga' to the ay innovation's variance, Ga =
  // d(ay)/d(dC/C). A real tire is not the model's linear one; the innovations do not show that
  // error (it hides in a biased Vy), so no adaptation can find it, and the MLP-RAEKF's sideslip
  // sigma came out 3.4 times too small with Magic Formula tires (docs/results-commentary.md).
  // Zero (the default) leaves the term out.
  double stiffness_uncertainty = 0.0;
  // The lowest road friction the filters allow for. They take the grip each axle uses as if the
  // road had this friction, and the linear tire's error e at that grip (Model::
  // saturationStiffnessError: 2 % of the stiffness at a fifth of the grip, 20 % at 0.6, 100 % at
  // the limit) joins the stiffness uncertainty above per axle, sqrt(s^2 + e^2), in both terms.
  // On a road with more grip the sigma errs on the safe side; on one with less it is too small
  // near the limit. Zero leaves the term out (the paper's model).
  double lowest_friction = 0.0;
  double cm_forgetting = 0.997;  // b of eq 53
  // CM (eq 55) and the MLP-UKF's EM form (eq 67) adapt Q as a full matrix (the paper's form), or
  // on its diagonal only, as the MLP-EKF always does. Full is the default: for CM, with the
  // Magic Formula truth at mu 0.4, it is the more robust of the two (docs/results-commentary.md).
  // The diagonal form is the one that recovers a constant diagonal Q
  // (tests/noise_adaptation_test.cpp); the full one settles on a correlated Q that gives the
  // same innovation covariance.
  bool diagonal_q = false;
  // Q/R adaptation starts after this many steps since (re)start: the first innovations carry
  // the P0 transient (H P0 H' dwarfs R), and CM's d_0 = 1 would otherwise write it into R.
  int adaptation_start_steps = 100;
  // Which covariances the CM/MLP techniques adapt (noise_adaptation.hpp: identifiability). By
  // default Q only, with R0 from the sensors' data sheets: adapting both (the paper's form,
  // paperConfig) cannot tell Q from R, and on the RAV4 drive (session 8) it let the MLP-RAEKF's
  // speed error reach 2.9 m/s, 0.40 m/s RMS against 0.040 adapting Q (docs/real-data.md).
  bool adapt_process_noise = true;
  bool adapt_measurement_noise = false;
  NoiseBounds bounds{};
  GateConfig gate{};
  UnscentedConfig unscented{};
  model::VehicleParams vehicle = model::paperVehicle();
  model::ModelOptions model{};
};

// The R0 a filter starts from (and, by default, holds): FilterConfig::r0, each variance raised to
// its floor, which says what the sensor can resolve.
inline std::array<double, 3> effectiveR0(const FilterConfig& c) {
  std::array<double, 3> r{};
  for (std::size_t i = 0; i < r.size(); ++i)
    r[i] = c.r0[i] > c.bounds.r_floor[i] ? c.r0[i] : c.bounds.r_floor[i];
  return r;
}

// What a step's share of a variance given per q_period is: dt / q_period (1 at dt = q_period).
inline double qPerStep(const FilterConfig& c) {
  return c.dt / c.q_period;
}

// Default: x0 from the paper but no force guess; Q from the size of the linear-tire model's
// error per 10 ms (Vy, r) and of a 15 kN/s force change; R from ESC-class sensors
// (NOTES section 5: Vx 0.05 m/s, r 3.2e-3 rad/s, ay 0.1 m/s^2 sigma); UKF weights all positive
// (alpha 1, kappa 0: W0m = 0, Wi = 0.1, W0c = 2). The adaptive techniques adapt Q only, and
// every technique counts the input sensors' noise (FilterConfig::input_noise).
inline FilterConfig defaultConfig() {
  return FilterConfig{};
}

// What the CM and MLP techniques adapt, by the command-line word: "both" (Q and R, the paper's
// form), "q" (Q, with R held at R0) or "r" (R, with Q held at Q0). Lag-0 innovation statistics
// cannot tell Q from R (noise_adaptation.hpp, identifiability), so adapting one of them is the
// better-posed problem. False, and `config` unchanged, for any other word.
inline constexpr const char* kAdaptedNoiseForm = "both, q or r";
inline bool setAdaptedNoise(std::string_view which, FilterConfig& config) {
  if (which != "both" && which != "q" && which != "r") return false;
  config.adapt_process_noise = which != "r";
  config.adapt_measurement_noise = which != "q";
  return true;
}

// The word setAdaptedNoise takes for what `config` adapts.
inline const char* adaptedNoise(const FilterConfig& config) {
  if (config.adapt_process_noise && config.adapt_measurement_noise) return "both";
  return config.adapt_process_noise ? "q" : "r";
}

// How CM and the MLP-UKF adapt Q, by the command-line word: "full" (the paper's form, the
// default) or "diagonal" (FilterConfig::diagonal_q). False, and `config` unchanged, for any other
// word.
inline constexpr const char* kQFormForm = "full or diagonal";
inline bool setQForm(std::string_view form, FilterConfig& config) {
  if (form != "full" && form != "diagonal") return false;
  config.diagonal_q = form == "diagonal";
  return true;
}

// The paper: x0 = [30, 0.01, 0.001, 50000, 50000], Q0 = R0 = 0.64 I (eq 68), UKF alpha 0.005,
// kappa 0.01, beta 2, Q and R both adapted, inputs taken as exact. The paper gives no P0; this
// preset uses the default one with the force variances widened to the 50 kN guess. The paper has no
// gate, so it is off here. Its UKF weights are extreme (W0m about -4e4): tests/ukf_test.cpp
// measures what that costs.
inline FilterConfig paperConfig() {
  FilterConfig c{};
  c.x0 = {30.0, 0.01, 0.001, 50000.0, 50000.0};
  c.p0 = {1.0, 0.25, 0.01, 2.5e9, 2.5e9};
  c.q0 = {0.64, 0.64, 0.64, 0.64, 0.64};
  c.r0 = {0.64, 0.64, 0.64};
  c.gate.enabled = false;
  c.unscented = {0.005, 2.0, 0.01};
  c.adapt_measurement_noise = true;
  c.input_noise = {0.0, 0.0};
  return c;
}

}  // namespace vse::estimator
