// Realistic estimator inputs for the benchmarks: a simulated 20 s ISO double lane change at
// 30 m/s (Magic Formula truth, ESC-class sensor noise), as inputs, measurements and the sensor
// frames a car would send. The benchmarks cycle through it.
#pragma once

#include <cstdint>
#include <vector>

#include "maneuver.hpp"
#include "simulator.hpp"

namespace vse::bench {

struct Sample {
  double delta, ax;  // inputs: road-wheel angle rad, m/s^2
  double vx, r, ay;  // measurements
  double handwheel;  // rad, for the sensor frames
};

inline const std::vector<Sample>& samples() {
  static const std::vector<Sample> data = [] {
    tools::SimulationConfig config;
    tools::Maneuver maneuver;
    tools::Maneuver::builtIn("dlc", config.car, config.initial_speed, maneuver);
    std::vector<Sample> out;
    for (const tools::SimulatedSample& s : tools::simulate(maneuver, config)) {
      out.push_back({s.delta, s.ax, s.vx, s.r, s.ay, s.delta * config.car.steering_ratio});
    }
    return out;
  }();
  return data;
}

}  // namespace vse::bench
