#include "simulator.hpp"

#include <cmath>
#include <cstdio>

#include "gaussian_noise.hpp"
#include "vse/model/single_track_model.hpp"

namespace vse::tools {

namespace {

// The truth's state and what the sensors see of it at one instant.
struct TruthSnapshot {
  double vx, vy, r, fxf, fxr, ax, ay;
};

class MagicFormulaTruth {
 public:
  static constexpr bool kDiscrete = false;  // RK4 at the fine step
  MagicFormulaTruth(const SimulationConfig& c) : model_(c.car, c.truth_options) {
    s_.vx = c.initial_speed;
  }
  TruthSnapshot snapshot(const DriverInput& in) const {
    const model::TruthForces f = model_.forces(s_, in.delta, in.ax);
    return {s_.vx, s_.vy, s_.r, f.fxf, f.fxr, f.ax, f.ay};
  }
  void step(const DriverInput& in, double h) { s_ = model_.step(s_, in.delta, in.ax, h); }

 private:
  model::TruthModel model_;
  model::TruthState s_;
};

// The estimator's own model as the truth: its explicit Euler transition (eq 26) at the sensor
// period, the sample's input held, so that the estimator's model is exact. Axle forces as in the
// Magic Formula truth (the same split of m * ax), without a friction limit.
//
// The estimator computes its load transfer (eq 9) from the accelerometer's ax, which is the
// body-frame acceleration dVx - Vy r = (Fxf cos(delta) - Fyf sin(delta) + Fxr) / m, not the
// driver's demand. So the matched truth does too: it solves that small algebraic loop (the
// demand is the first guess) instead of using the demand. With the demand, a J-turn's
// -Fyf sin(delta) / m of about 1.5 m/s^2 shifted the axle loads by some 600 N, the stiffness by
// 7 %, and the "matched" estimator's beta by 5e-3 rad.
class MatchedTruth {
 public:
  static constexpr bool kDiscrete = true;  // the estimator's eq 26 at the sensor period
  using Model = model::SingleTrackModel<double>;
  MatchedTruth(const SimulationConfig& c)
      : model_(c.car, model::ModelOptions{}), options_(c.truth_options), mass_(c.car.mass) {
    x_ << c.initial_speed, 0.0, 0.0, 0.0, 0.0;
  }
  TruthSnapshot snapshot(const DriverInput& in) const {
    const Model::State x = withForces(x_, in);
    const Model::Context ctx = context(in, x);
    return {
        x(0), x(1), x(2), x(3), x(4), bodyAcceleration(ctx, x), model_.lateralAcceleration(ctx, x)};
  }
  void step(const DriverInput& in, double h) {
    const Model::State x = withForces(x_, in);
    x_ = model_.transition(context(in, x), x, h);
  }

 private:
  // What an accelerometer at the CG reads along the body x axis: dVx - Vy r.
  double bodyAcceleration(const Model::Context& ctx, const Model::State& x) const {
    return model_.derivative(ctx, x)(0) - x(1) * x(2);
  }
  // The context whose load transfer uses the body acceleration it produces. Each iteration
  // shrinks the error by about sin(delta) (h / L) (dC/dFz) alpha: about 0.03 at the J-turn's peak
  // (alpha 0.1 rad), far less elsewhere. So 8 iterations take the demand's 1.5 m/s^2 error there
  // to about 1e-12 m/s^2, and usually stop earlier on an exact repeat.
  Model::Context context(const DriverInput& in, const Model::State& x) const {
    double a = in.ax;
    Model::Context ctx =
        model_.context(Model::Input(in.delta, a), x(0), model::LateralMode::kDynamic);
    for (int i = 0; i < 8; ++i) {
      const double next = bodyAcceleration(ctx, x);
      if (next == a) break;
      a = next;
      ctx = model_.context(Model::Input(in.delta, a), x(0), model::LateralMode::kDynamic);
    }
    return ctx;
  }
  Model::State withForces(Model::State x, const DriverInput& in) const {
    const double total = mass_ * in.ax;
    const double front = in.ax >= 0.0 ? options_.drive_front_share : options_.brake_front_share;
    x(3) = total * front;
    x(4) = total * (1.0 - front);
    return x;
  }
  Model model_;
  model::TruthOptions options_;
  double mass_;
  Model::State x_;
};

template <typename Truth>
std::vector<SimulatedSample> run(Truth truth, const Maneuver& m, const SimulationConfig& c) {
  GaussianNoise noise(c.seed);
  const long samples = std::lround(c.duration / c.period);
  const long sub = Truth::kDiscrete ? 1L : std::max(1L, std::lround(c.period / c.fine_step));
  const double h = c.period / static_cast<double>(sub);
  std::vector<SimulatedSample> out;
  out.reserve(static_cast<std::size_t>(samples + 1));
  for (long k = 0; k <= samples; ++k) {
    const double t = static_cast<double>(k) * c.period;
    const DriverInput in = m.at(t);
    const TruthSnapshot s = truth.snapshot(in);
    SimulatedSample o{};
    o.t = t;
    o.delta_true = in.delta;
    o.ax_true = s.ax;
    o.vx_true = s.vx;
    o.vy_true = s.vy;
    o.r_true = s.r;
    o.fxf_true = s.fxf;
    o.fxr_true = s.fxr;
    o.ay_true = s.ay;
    o.beta_true = std::atan2(s.vy, s.vx);
    o.delta = in.delta + c.noise.delta * noise.normal();
    o.ax = s.ax + c.errors.bias_ax + c.noise.ax * noise.normal();
    o.vx = (1.0 + c.errors.vx_scale) * s.vx + c.noise.vx * noise.normal();
    o.r = s.r + c.errors.bias_r + c.noise.r * noise.normal();
    o.ay = s.ay + c.errors.bias_ay + c.noise.ay * noise.normal();
    out.push_back(o);
    for (long j = 0; j < sub; ++j) truth.step(m.at(t + static_cast<double>(j) * h), h);
  }
  return out;
}

}  // namespace

std::vector<SimulatedSample> simulate(const Maneuver& maneuver, const SimulationConfig& config) {
  if (config.truth == TruthMode::kMatched) return run(MatchedTruth(config), maneuver, config);
  return run(MagicFormulaTruth(config), maneuver, config);
}

std::string toCsv(const std::vector<SimulatedSample>& samples) {
  std::string out =
      "t,delta,ax,vx,r,ay,vx_true,vy_true,r_true,fxf_true,fxr_true,beta_true,ay_true\n";
  char line[512];
  for (const SimulatedSample& s : samples) {
    std::snprintf(line, sizeof line,
                  "%.3f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", s.t,
                  s.delta, s.ax, s.vx, s.r, s.ay, s.vx_true, s.vy_true, s.r_true, s.fxf_true,
                  s.fxr_true, s.beta_true, s.ay_true);
    out += line;
  }
  return out;
}

SensorLog toSensorLog(const std::vector<SimulatedSample>& samples) {
  SensorLog log;
  log.extra_columns = {"vx_true",  "vy_true",   "r_true", "fxf_true",
                       "fxr_true", "beta_true", "ay_true"};
  log.rows.reserve(samples.size());
  for (const SimulatedSample& s : samples) {
    SensorRow row;
    row.t = s.t;
    row.delta = s.delta;
    row.ax = s.ax;
    row.meas[0] = s.vx;
    row.meas[1] = s.r;
    row.meas[2] = s.ay;
    row.present = 0b111;
    row.extra = {s.vx_true, s.vy_true, s.r_true, s.fxf_true, s.fxr_true, s.beta_true, s.ay_true};
    log.rows.push_back(std::move(row));
  }
  return log;
}

}  // namespace vse::tools
