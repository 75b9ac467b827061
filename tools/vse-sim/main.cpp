// vse-sim: simulates a manoeuvre with a truth model and writes what the sensors would have seen
// (the CSV vse-estimate reads, with truth columns). See --help.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "maneuver.hpp"
#include "sensor_frames.hpp"
#include "sensor_log.hpp"
#include "simulator.hpp"
#include "vehicle_loader.hpp"

namespace {

constexpr const char* kUsage = R"(usage: vse-sim [options]

Simulates a manoeuvre and writes the sensor log (t,delta,ax,vx,r,ay) with truth columns
(vx_true,vy_true,r_true,fxf_true,fxr_true,beta_true,ay_true). SI units, left turn positive.

Options (defaults in brackets):
  --maneuver NAME|FILE  sine, dlc, jturn, fishhook, slalom, or a CSV profile t,delta,ax [sine]
  --mu X                road friction, > 0 [0.8]
  --truth MODE          magic-formula (Pacejka tires, saturation) or matched (the estimator's
                        own discrete linear model, eq 26 at the sample period) [magic-formula]
  --seed N              noise seed; same seed, same output bit for bit [1]
  --period S            sensor sample period, s [0.01]
  --duration S          simulated time, s [20]
  --speed V             initial speed, m/s [30]
  --vehicle FILE        vehicle description (key = value) [the paper's car]
  --noise-vx, --noise-r, --noise-ay, --noise-ax, --noise-delta SIGMA
                        sensor noise one-sigma [0.03 m/s, 2.5e-3 rad/s, 0.1 m/s^2, 0.1 m/s^2,
                        1e-4 rad]; 0 for a noiseless log
  --bias-r, --bias-ay, --bias-ax B   constant sensor offsets [0]
  --scale-vx E          relative speed-sensor scale error, e.g. 0.01 [0]
  --output FILE         where to write [standard output]
  --candump FILE        also write the sensor frames (VSE_STEERING, VSE_IMU, VSE_SPEED of
                        firmware/protocol/vse.dbc) as a candump log [none]
  --candump-start S     log time of the first frame, s since the epoch [1700000000]
  --interface NAME      interface name in the candump log [vcan0]
  --help                this text

Manoeuvre definitions: tools/common/maneuver.hpp and docs/results.md.
)";

int fail(const std::string& message) {
  std::fprintf(stderr, "vse-sim: %s\n", message.c_str());
  return 2;
}

bool number(const std::string& text, double& out) {
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return end != text.c_str() && *end == '\0' && std::isfinite(out);
}

}  // namespace

int main(int argc, char** argv) {
  std::string maneuver_name = "sine", truth = "magic-formula", output = "-", vehicle;
  std::string candump, interface = "vcan0";
  double mu = 0.8, seed = 1.0, candump_start = 1700000000.0;
  vse::tools::SimulationConfig config;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if (i + 1 >= argc) return fail("unknown option or missing value: '" + a + "' (see --help)");
    const std::string v = argv[++i];
    double x = 0.0;
    const bool is_number = number(v, x);
    auto need = [&](bool ok, const char* what) { return ok ? 0 : fail(a + " " + what); };
    int rc = 0;
    if (a == "--maneuver") {
      maneuver_name = v;
    } else if (a == "--truth") {
      truth = v;
    } else if (a == "--output") {
      output = v;
    } else if (a == "--candump") {
      candump = v;
    } else if (a == "--interface") {
      interface = v;
    } else if (a == "--candump-start") {
      rc = need(is_number && x >= 0.0 && x < 9e9, "must be seconds since the epoch, >= 0");
      candump_start = x;
    } else if (a == "--vehicle") {
      vehicle = v;
    } else if (a == "--mu") {
      rc = need(is_number && x > 0.0, "must be a friction coefficient > 0");
      mu = x;
    } else if (a == "--seed") {
      rc = need(is_number && x >= 0.0 && x == std::floor(x), "must be a non-negative integer");
      seed = x;
    } else if (a == "--period") {
      rc = need(is_number && x > 0.0, "must be a positive number of seconds");
      config.period = x;
    } else if (a == "--duration") {
      rc = need(is_number && x > 0.0, "must be a positive number of seconds");
      config.duration = x;
    } else if (a == "--speed") {
      rc = need(is_number && x > 0.0, "must be a positive speed in m/s");
      config.initial_speed = x;
    } else if (a == "--noise-vx" || a == "--noise-r" || a == "--noise-ay" || a == "--noise-ax" ||
               a == "--noise-delta") {
      rc = need(is_number && x >= 0.0, "must be a standard deviation >= 0");
      double* target[] = {&config.noise.vx, &config.noise.r, &config.noise.ay, &config.noise.ax,
                          &config.noise.delta};
      const char* names[] = {"--noise-vx", "--noise-r", "--noise-ay", "--noise-ax",
                             "--noise-delta"};
      for (int k = 0; k < 5; ++k) {
        if (a == names[k]) *target[k] = x;
      }
    } else if (a == "--bias-r" || a == "--bias-ay" || a == "--bias-ax" || a == "--scale-vx") {
      rc = need(is_number, "must be a number");
      if (a == "--bias-r") config.errors.bias_r = x;
      if (a == "--bias-ay") config.errors.bias_ay = x;
      if (a == "--bias-ax") config.errors.bias_ax = x;
      if (a == "--scale-vx") config.errors.vx_scale = x;
    } else {
      return fail("unknown option '" + a + "' (see --help)");
    }
    if (rc != 0) return rc;
  }
  if (truth == "magic-formula") {
    config.truth = vse::tools::TruthMode::kMagicFormula;
  } else if (truth == "matched") {
    config.truth = vse::tools::TruthMode::kMatched;
  } else {
    return fail("--truth must be magic-formula or matched, not '" + truth + "'");
  }
  if (!vehicle.empty()) {
    std::string error;
    if (!vse::tools::loadVehicleFile(vehicle, config.car, error)) return fail(error);
  }
  config.car.mu = mu;
  config.seed = static_cast<std::uint64_t>(seed);

  vse::tools::Maneuver maneuver;
  if (!vse::tools::Maneuver::builtIn(maneuver_name, config.car, config.initial_speed, maneuver)) {
    const bool looks_like_file = maneuver_name.find('.') != std::string::npos ||
                                 maneuver_name.find('/') != std::string::npos;
    if (!looks_like_file) {
      return fail("unknown manoeuvre '" + maneuver_name +
                  "' (sine, dlc, jturn, fishhook, slalom, or a CSV file)");
    }
    std::string text, error;
    if (!vse::tools::readText(maneuver_name, text, error)) return fail(error);
    if (!vse::tools::Maneuver::fromCsv(text, maneuver, error)) {
      return fail(maneuver_name + ": " + error);
    }
  }

  const auto samples = vse::tools::simulate(maneuver, config);
  if (!candump.empty()) {
    const std::string log = vse::tools::toCandump(
        samples, config.car.steering_ratio,
        static_cast<std::int64_t>(std::llround(candump_start * 1e6)) * 1000, interface);
    std::FILE* f = std::fopen(candump.c_str(), "w");
    if (f == nullptr) return fail("cannot write '" + candump + "'");
    const bool ok = std::fwrite(log.data(), 1, log.size(), f) == log.size();
    if (std::fclose(f) != 0 || !ok) return fail("error writing '" + candump + "'");
  }
  const std::string csv = vse::tools::toCsv(samples);
  std::FILE* out = output == "-" ? stdout : std::fopen(output.c_str(), "w");
  if (out == nullptr) return fail("cannot write '" + output + "'");
  const bool ok = std::fwrite(csv.data(), 1, csv.size(), out) == csv.size();
  if (out != stdout && std::fclose(out) != 0) return fail("error writing '" + output + "'");
  return ok ? 0 : fail("error writing the output");
}
