// vse-firmware for Linux: the estimator's cyclic loop on a SocketCAN interface, or offline on a
// candump log. See --help.
#include <sched.h>
#include <sys/mman.h>

#include <array>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include "vse/app/firmware_loop.hpp"
#include "vse/app/profile_settings.hpp"
#include "vse/estimator/config.hpp"
#include "vse/estimator/techniques.hpp"
#include "vse/estimator/tunable_options.hpp"
#include "vse/hal/posix_clock.hpp"
#include "vse/hal/replay_bus.hpp"
#include "vse/hal/socketcan_bus.hpp"
#include "vse/model/vehicle_file.hpp"
#include "vse/profile/vehicle_profile.hpp"

namespace {

constexpr const char* kUsage = R"(usage: vse-firmware [options]

Runs the estimator on a CAN bus: reads the steering angle, yaw rate, accelerations and speed
(by default VSE_STEERING, VSE_IMU and VSE_SPEED of firmware/protocol/vse.dbc; with --profile, a
car's own frames), sends VSE_VELOCITY, VSE_YAW_FORCE, VSE_SIGMA, VSE_STATUS, VSE_DIAG and
VSE_OFFSETS (README has the frame table). Ends cleanly on SIGINT/SIGTERM (or at the end of a
replayed log) and prints its counters, fusion statistics and configuration to standard error.

Options:
  --interface IF       SocketCAN interface (default: vcan0)
  --replay FILE        offline: read frames from a candump log instead, as fast as possible
  --replay-interface IF  with --replay: only frames of this interface (default: all)
  --output FILE        with --replay: where the output frames go, candump format
                       (default: standard output)
  --period MS          loop period in milliseconds (default: 10)
  --step-on period|imu|imu-or-timeout  step once per period (default); or once per
                       accepted IMU frame, on a clock counted in IMU frames (a replay is then
                       exactly reproducible, but the loop stops stepping if the IMU stops); or
                       once per accepted IMU frame as it arrives, and once per IMU cycle while
                       the IMU is more than half a cycle late (for a car: aligned to the IMU)
  --technique NAME     EKF, CM-RAEKF, MLP-RAEKF, UKF, CM-RAUKF or MLP-RAUKF (default: MLP-RAEKF)
  --adapt-noise both|q|r  what the CM and MLP techniques adapt (default: q, Q with R held at
                       its data-sheet R0; both: Q and R, the paper's form; r: R with Q held)
  --input-noise SD_DELTA,SD_AX  one-sigma noise of the steering angle (rad, road wheel) and
                       ax (m/s^2) sensors, counted as process noise (default: 0.0001,0.1;
                       0,0 takes the inputs as exact)
  --q-form full|diagonal  how CM-RAEKF, CM-RAUKF and MLP-RAUKF adapt Q: full, a full matrix
                       (the paper's form, the default), or diagonal, as MLP-RAEKF always does
  --q0 VX,VY,R,FXF,FXR  the diagonal of Q0, variances per 10 ms (m^2/s^2, m^2/s^2, rad^2/s^2,
                       N^2, N^2; a step adds Q0 dt / 10 ms): the fixed techniques hold it, the
                       adaptive ones start from it (default: 0.0001,1e-05,1e-05,25000,25000)
  --r0 VX,R,AY         the speed, yaw-rate and ay sensors' variances (m^2/s^2, rad^2/s^2,
                       m^2/s^4), the diagonal of R0 (default: 0.0025,1e-05,0.01, ESC-class;
                       never below a signal's quantisation noise, LSB^2/12)
  --stiffness-uncertainty S  relative one-sigma of the cornering stiffnesses, counted in the
                       prediction and the ay update (default: 0, left out; 0.05 makes the
                       MLP-RAEKF's sigma honest with real tires, docs/estimator.md)
  --lowest-friction MU  the lowest road friction allowed for: the linear tire's error at the
                       grip each axle uses against MU g joins the stiffness uncertainty
                       (default: 0, left out; docs/estimator.md)
  --profile FILE       vehicle profile: the car's DBC, which signals feed the estimator, the
                       vehicle's parameters and its tunables ([filter], which the options
                       above override); docs/vehicle-profile.md (default: vse's own protocol
                       on the paper's car, firmware/profiles/vse.profile)
  --vehicle FILE       vehicle description (key = value), over the profile's
  --all-ids            receive every frame, not only the protocol's ids, so that foreign
                       frames are counted (by default the kernel filters them out)
  --rt [PRIORITY]      SCHED_FIFO at PRIORITY (default 80), mlockall, prefaulted stack
  --quiet              no counters at the end
  --help               this text
)";

volatile std::sig_atomic_t g_stop = 0;
void onSignal(int) {
  g_stop = 1;
}

struct Options {
  std::string interface = "vcan0";
  std::string replay;
  std::string replay_interface;
  std::string output = "-";
  double period_ms = 10.0;
  vse::app::StepTrigger trigger = vse::app::StepTrigger::kPeriodic;
  vse::estimator::Technique technique{};
  vse::estimator::TunableOptions tunables;  // over the default tunables
  std::string vehicle;
  std::string profile;
  bool all_ids = false;
  int rt_priority = 0;
  bool quiet = false;
};

int fail(const std::string& message) {
  std::fprintf(stderr, "vse-firmware: %s\n", message.c_str());
  return 2;
}

bool parseTechnique(const std::string& name, vse::estimator::Technique& t) {
  for (const auto& candidate : vse::estimator::kAllTechniques) {
    if (candidate.name() == name) {
      t = candidate;
      return true;
    }
  }
  return false;
}

int parseArgs(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    auto next = [&]() { return std::string(argv[++i]); };
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--quiet") {
      o.quiet = true;
    } else if (a == "--all-ids") {
      o.all_ids = true;
    } else if (a == "--rt") {
      o.rt_priority = 80;
      if (has_value && argv[i + 1][0] != '-') {
        char* end = nullptr;
        const long p = std::strtol(argv[++i], &end, 10);
        if (*end != '\0' || p < 1 || p > 99) return fail("--rt priority must be 1..99");
        o.rt_priority = static_cast<int>(p);
      }
    } else if (a == "--interface" || a == "--replay" || a == "--replay-interface" ||
               a == "--output" || a == "--period" || a == "--step-on" || a == "--technique" ||
               a == "--vehicle" || a == "--profile" ||
               vse::estimator::TunableOptions::isOption(a)) {
      if (!has_value) return fail(a + " needs a value (see --help)");
      const std::string v = next();
      if (vse::estimator::TunableOptions::isOption(a)) {
        if (const char* form = o.tunables.parse(a, v)) {
          return fail(a + " must be " + form + ", not '" + v + "'");
        }
      } else if (a == "--interface") {
        o.interface = v;
      } else if (a == "--replay") {
        o.replay = v;
      } else if (a == "--replay-interface") {
        o.replay_interface = v;
      } else if (a == "--output") {
        o.output = v;
      } else if (a == "--vehicle") {
        o.vehicle = v;
      } else if (a == "--profile") {
        o.profile = v;
      } else if (a == "--period") {
        char* end = nullptr;
        o.period_ms = std::strtod(v.c_str(), &end);
        if (end == v.c_str() || *end != '\0' || !(o.period_ms >= 0.1 && o.period_ms <= 1000.0)) {
          return fail("--period must be 0.1..1000 milliseconds");
        }
      } else if (a == "--step-on") {
        if (v == "period") {
          o.trigger = vse::app::StepTrigger::kPeriodic;
        } else if (v == "imu") {
          o.trigger = vse::app::StepTrigger::kImuFrame;
        } else if (v == "imu-or-timeout") {
          o.trigger = vse::app::StepTrigger::kImuFrameOrTimeout;
        } else {
          return fail("--step-on must be period, imu or imu-or-timeout, not '" + v + "'");
        }
      } else if (a == "--technique") {
        if (!parseTechnique(v, o.technique)) {
          return fail("unknown technique '" + v +
                      "' (EKF, CM-RAEKF, MLP-RAEKF, UKF, CM-RAUKF, MLP-RAUKF)");
        }
      }
    } else {
      return fail("unknown argument '" + a + "' (see --help)");
    }
  }
  return -1;
}

bool loadVehicle(const std::string& path, vse::model::VehicleParams& params) {
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "vse-firmware: %s: cannot read\n", path.c_str());
    return false;
  }
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  const vse::model::VehicleFileResult r = vse::model::parseVehicleFile(s, params);
  if (r.ok()) return true;
  std::fprintf(stderr, "vse-firmware: %s:%d: %s '%.*s'\n", path.c_str(), r.line,
               vse::model::describe(r.error), static_cast<int>(r.key.size()), r.key.data());
  return false;
}

// SCHED_FIFO, locked memory and a prefaulted stack, so the loop takes no page faults.
bool enterRealTime(int priority) {
  sched_param sp{};
  sp.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
    std::fprintf(stderr, "vse-firmware: --rt: sched_setscheduler: %s\n", std::strerror(errno));
    return false;
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    std::fprintf(stderr, "vse-firmware: --rt: mlockall: %s\n", std::strerror(errno));
    return false;
  }
  volatile unsigned char stack[256 * 1024];
  for (std::size_t i = 0; i < sizeof stack; i += 4096) stack[i] = 0;
  return true;
}

template <typename Loop>
void printCounters(const Loop& loop, const vse::hal::BusStatus& bus) {
  const vse::app::FrameCounters& c = loop.counters();
  std::fprintf(stderr, "received=%u accepted=%u rejected=%u", c.received, c.accepted,
               c.rejectedTotal());
  for (int r = 0; r < static_cast<int>(vse::app::RejectReason::kCount); ++r) {
    std::fprintf(stderr, " rejected_%s=%u", vse::app::kRejectReasonNames[r], c.rejected[r]);
  }
  std::fprintf(stderr,
               " lost=%u stale_events=%u steps=%u missed_deadlines=%u skipped_cycles=%u "
               "timeout_steps=%u late_triggers=%u sent=%u send_dropped=%u rx_overflow=%u "
               "bus_errors=%u bus_reopens=%u balanced=%s\n",
               c.lost, c.stale_events, c.steps, c.missed_deadlines, c.skipped_cycles,
               c.timeout_steps, c.late_triggers, c.sent, c.send_dropped, bus.rx_overflow,
               bus.bus_errors, bus.reopens, c.balanced() ? "yes" : "no");
  const vse::app::FusionStatistics& f = loop.statistics();
  const auto& e = loop.last();
  std::fprintf(stderr,
               "nis_mean=%.4g nis_dof_mean=%.4g gated_fraction=%.4g steps_with_measurements=%u "
               "yaw_rate_offset_deg_s=%.4f lateral_accel_offset_m_s2=%.4f offset_state=%d "
               "offset_samples=%u resets=%u\n",
               f.meanNis(), f.meanNisDof(), f.gatedFraction(), f.steps_with_measurements,
               e.yaw_rate_offset / vse::app::kDegToRad, e.lateral_accel_offset,
               static_cast<int>(e.offset_state), e.offset_samples, e.reset_count);
}

template <typename Bus, typename Clock>
void runLoop(Bus& bus, Clock& clock, const Options& o, const vse::app::LoopConfig& loop_config,
             const vse::estimator::FilterConfig& filter_config,
             const vse::app::InputProtocol& protocol) {
  vse::estimator::withTechnique<double>(o.technique, [&]<typename Filter>() {
    // Static: the loop and its filter are a few kB, sized at compile time, and live for the
    // whole run; nothing is allocated once it starts.
    static vse::app::FirmwareLoop<Bus, Clock, Filter> loop(bus, clock, loop_config, filter_config,
                                                           o.technique, protocol);
    loop.run([] { return g_stop != 0; });
    if (o.quiet) return;
    printCounters(loop, bus.status());
    const std::string_view technique = o.technique.name();
    std::fprintf(stderr,
                 "technique=%.*s adapt_noise=%s q_form=%s input_noise=%s "
                 "stiffness_uncertainty=%g lowest_friction=%g q0=%s r0=%s\n",
                 static_cast<int>(technique.size()), technique.data(),
                 o.technique.adapt == vse::estimator::AdaptKind::kNone
                     ? "none"
                     : vse::estimator::adaptedNoise(filter_config),
                 vse::estimator::adaptedQForm(o.technique, filter_config),
                 vse::estimator::formatNumberList(filter_config.input_noise).c_str(),
                 filter_config.stiffness_uncertainty, filter_config.lowest_friction,
                 vse::estimator::formatNumberList(filter_config.q0).c_str(),
                 vse::estimator::formatNumberList(loop.filter().initialMeasurementNoise()).c_str());
  });
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const int code = parseArgs(argc, argv, o); code >= 0) return code;

  vse::estimator::FilterConfig filter_config = vse::estimator::defaultConfig();
  vse::app::LoopConfig loop_config;
  vse::app::InputProtocol protocol = vse::app::vseInputProtocol();
  // Lives for the whole run: the protocol points into it.
  static vse::profile::VehicleProfile profile;
  if (!o.profile.empty()) {
    std::string error;
    if (!vse::profile::loadProfile(o.profile, profile, error)) {
      std::fprintf(stderr, "vse-firmware: %s\n", error.c_str());
      return 1;
    }
    protocol = profile.protocol;
    vse::app::applyProfile(profile.settings(), loop_config);
    vse::app::applyProfile(profile.settings(), filter_config);
  }
  o.tunables.applyTo(filter_config);  // over the profile's [filter]
  if (!o.vehicle.empty() && !loadVehicle(o.vehicle, filter_config.vehicle)) return 1;
  loop_config.period_ns = static_cast<std::int64_t>(o.period_ms * 1e6);
  loop_config.trigger = o.trigger;
  // The filter's step is the loop period, or the IMU's cycle time when it steps per IMU frame.
  filter_config.dt = o.trigger != vse::app::StepTrigger::kPeriodic
                         ? protocol.triggerCycleMs() * 1e-3
                         : o.period_ms * 1e-3;

  struct sigaction sa {};
  sa.sa_handler = onSignal;  // no SA_RESTART: a signal ends the loop's sleep at once
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  if (!o.replay.empty()) {
    vse::hal::ReplayClock clock;
    vse::hal::ReplayBus bus(clock);
    vse::hal::ReplayLoadReport report;
    std::string error;
    if (!bus.open(o.replay, o.replay_interface, report, error)) return fail(error);
    if (report.malformed_lines > 0) {
      std::fprintf(stderr, "vse-firmware: %s: %zu lines skipped (not classic candump), first %zu\n",
                   o.replay.c_str(), report.malformed_lines, report.first_bad_line);
    }
    if (report.out_of_sequence > 0) {
      std::fprintf(stderr,
                   "vse-firmware: %s: %zu frames skipped (time out of sequence), first line %zu\n",
                   o.replay.c_str(), report.out_of_sequence, report.first_out_of_sequence_line);
    }
    std::FILE* out = o.output == "-" ? stdout : std::fopen(o.output.c_str(), "w");
    if (out == nullptr) return fail(o.output + ": " + std::strerror(errno));
    bus.setOutput(out, o.interface);
    runLoop(bus, clock, o, loop_config, filter_config, protocol);
    if (out != stdout) std::fclose(out);
    return 0;
  }

  vse::hal::SocketCanBus bus;
  std::uint32_t ids[vse::app::kMaxInputMessages];
  for (int i = 0; i < protocol.message_count; ++i) ids[i] = protocol.messages[i].message->id;
  std::string error;
  if (!bus.open(o.interface,
                std::span<const std::uint32_t>(ids, o.all_ids ? 0u : protocol.message_count),
                error)) {
    std::fprintf(stderr, "vse-firmware: %s\n", error.c_str());
    return 1;
  }
  std::fprintf(stderr, "vse-firmware: %s: receive queue %d B\n", o.interface.c_str(),
               bus.receiveQueueBytes());
  if (o.rt_priority > 0 && !enterRealTime(o.rt_priority)) return 1;
  vse::hal::PosixClock clock;
  clock.setInterruptFlag(&g_stop);
  runLoop(bus, clock, o, loop_config, filter_config, protocol);
  return 0;
}
