// vse-estimate: runs one of the six estimator techniques over a sensor log (CSV) and writes the
// estimates (CSV). See --help.
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "metrics.hpp"
#include "run_estimator.hpp"
#include "sensor_log.hpp"
#include "vehicle_loader.hpp"
#include "vse/estimator/config.hpp"
#include "vse/estimator/tunable_options.hpp"

namespace {

constexpr const char* kUsage = R"(usage: vse-estimate [options] [INPUT]

Runs a vehicle state estimator over a sensor log and writes the estimates.

Input CSV (header required, extra columns ignored, an empty cell = no sample):
  t,delta,ax,vx,r,ay      s, road-wheel angle rad, m/s^2, m/s, rad/s, m/s^2 (left turn +)
Output CSV:
  t,vx,vy,r,fxf,fxr,beta,sd_vx,sd_vy,sd_r,sd_fxf,sd_fxr,sd_beta,nis,status
  (SI units; sd_* one-sigma, sd_beta to first order and inf at standstill; nis of the fused
  rows; status = fault bits, docs/estimator.md)
  with --noise-columns also q_vx,q_vy,q_r,q_fxf,q_fxr,r_vx,r_r,r_ay: the diagonals of the Q
  (per step) and R in use after the step, SI^2, Q0 and R0 unless the technique adapts them

Options:
  --input FILE       sensor log (default: standard input; a single positional argument too)
  --output FILE      estimates (default: standard output)
  --filter ekf|ukf   filter (default: ekf)
  --adapt none|cm|mlp  noise adaptation (default: mlp, the paper's technique II with ekf)
  --scalar float|double  arithmetic (default: double)
  --adapt-noise both|q|r  what cm and mlp adapt: q, Q with R held at R0 (the default preset's:
                     R from the sensors' data sheets), both (the paper's form, and the paper
                     preset's), r, R with Q held at Q0
  --input-noise SD_DELTA,SD_AX  one-sigma noise of the input sensors, road-wheel angle rad and
                     ax m/s^2, counted as process noise (default: the preset's, 0.0001,0.1;
                     the paper preset's is 0,0, the inputs taken as exact)
  --q-form full|diagonal  how cm, and mlp with ukf, adapt Q: full, a full matrix (the paper's
                     form, the default), or diagonal, Q held diagonal, as mlp with ekf always
                     holds it (docs/estimator.md)
  --q0 VX,VY,R,FXF,FXR  the diagonal of Q0, variances per 10 ms (m^2/s^2, m^2/s^2, rad^2/s^2,
                     N^2, N^2; a step adds Q0 dt / 10 ms), which the fixed techniques hold and
                     the adaptive ones start from (default: the preset's,
                     0.0001,1e-05,1e-05,25000,25000; paper 0.64)
  --r0 VX,R,AY       the speed, yaw-rate and ay sensors' variances (m^2/s^2, rad^2/s^2,
                     m^2/s^4), the diagonal of R0 (default: the preset's, 0.0025,1e-05,0.01,
                     ESC-class; the paper preset's is 0.64 each)
  --stiffness-uncertainty S  relative one-sigma of the axle cornering stiffnesses, counted in
                     the prediction and the ay update (default: 0, left out): the tire model's
                     error, which no adaptation sees; 0.05 makes the MLP-RAEKF's sideslip
                     sigma honest with real tires (docs/estimator.md)
  --lowest-friction MU  the lowest road friction allowed for: the linear tire's error at the
                     grip each axle uses against MU g joins the stiffness uncertainty (default:
                     0, left out; docs/estimator.md)
  --preset default|paper tunables (default: default; paper = Prakash & Dheer's x0, Q0, R0, UKF
                     weights, adapting both, exact inputs)
  --vehicle FILE     vehicle description (key = value; default: the paper's car)
  --dt SECONDS       step period (default: the log's mean sample period, or its median one
                     if rows are missing). A row 1.5 steps or more after the one before it is
                     preceded by predict-only steps, the inputs held, up to 1000 (a warning
                     names a longer gap, and rows closer than a step)
  --noise-columns    append the Q and R diagonals to every row (what the adaptation did)
  --quiet            no summary on standard error
  --help             this text

The initial Vx is the log's first Vx sample. A summary (technique, rows, fused and rejected
measurements, resets, and RMSE against beta_true/r_true columns if the log has them) goes to
standard error.
)";

struct Options {
  std::string input = "-";
  std::string output = "-";
  vse::estimator::Technique technique{};
  bool single_precision = false;
  bool paper_preset = false;
  vse::estimator::TunableOptions tunables;  // over the preset's
  std::string vehicle;
  double dt = 0.0;
  bool quiet = false;
  bool noise_columns = false;
};

int fail(const std::string& message) {
  std::fprintf(stderr, "vse-estimate: %s\n", message.c_str());
  return 2;
}

// Returns -1 to continue, otherwise the exit code.
int parseArgs(int argc, char** argv, Options& o) {
  bool positional_seen = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    std::string v;
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--quiet") {
      o.quiet = true;
    } else if (a == "--noise-columns") {
      o.noise_columns = true;
    } else if (a == "--input" || a == "--output" || a == "--filter" || a == "--adapt" ||
               a == "--scalar" || a == "--preset" || a == "--vehicle" || a == "--dt" ||
               vse::estimator::TunableOptions::isOption(a)) {
      if (!value(v)) return fail(a + " needs a value (see --help)");
      if (vse::estimator::TunableOptions::isOption(a)) {
        if (const char* form = o.tunables.parse(a, v))
          return fail(a + " must be " + form + ", not '" + v + "'");
      } else if (a == "--input") {
        o.input = v;
      } else if (a == "--output") {
        o.output = v;
      } else if (a == "--vehicle") {
        o.vehicle = v;
      } else if (a == "--filter") {
        if (v == "ekf") {
          o.technique.filter = vse::estimator::FilterKind::kEkf;
        } else if (v == "ukf") {
          o.technique.filter = vse::estimator::FilterKind::kUkf;
        } else {
          return fail("--filter must be ekf or ukf, not '" + v + "'");
        }
      } else if (a == "--adapt") {
        if (v == "none") {
          o.technique.adapt = vse::estimator::AdaptKind::kNone;
        } else if (v == "cm") {
          o.technique.adapt = vse::estimator::AdaptKind::kCm;
        } else if (v == "mlp") {
          o.technique.adapt = vse::estimator::AdaptKind::kMlp;
        } else {
          return fail("--adapt must be none, cm or mlp, not '" + v + "'");
        }
      } else if (a == "--scalar") {
        if (v != "float" && v != "double") return fail("--scalar must be float or double");
        o.single_precision = (v == "float");
      } else if (a == "--preset") {
        if (v != "default" && v != "paper") return fail("--preset must be default or paper");
        o.paper_preset = (v == "paper");
      } else if (a == "--dt") {
        char* end = nullptr;
        o.dt = std::strtod(v.c_str(), &end);
        if (end == v.c_str() || *end != '\0' || !(o.dt > 0.0) || !std::isfinite(o.dt)) {
          return fail("--dt must be a positive number of seconds");
        }
      }
    } else if (!a.empty() && a[0] == '-' && a != "-") {
      return fail("unknown option '" + a + "' (see --help)");
    } else {
      if (positional_seen) return fail("only one input file may be given");
      positional_seen = true;
      o.input = a;
    }
  }
  return -1;
}

void writeEstimates(std::FILE* out, const std::vector<vse::tools::EstimateRow>& rows,
                    bool single_precision, bool noise_columns) {
  // Enough digits to round-trip the scalar type, so the golden test sees every bit.
  const char* num = single_precision ? "%.9g" : "%.17g";
  auto write = [&](const double* values, int count) {
    for (int i = 0; i < count; ++i) {
      std::fputc(',', out);
      std::fprintf(out, num, values[i]);
    }
  };
  std::fputs("t,vx,vy,r,fxf,fxr,beta,sd_vx,sd_vy,sd_r,sd_fxf,sd_fxr,sd_beta,nis,status", out);
  std::fputs(noise_columns ? ",q_vx,q_vy,q_r,q_fxf,q_fxr,r_vx,r_r,r_ay\n" : "\n", out);
  for (const auto& e : rows) {
    std::fprintf(out, "%.6f", e.t);
    write(e.x, 5);
    write(&e.beta, 1);
    write(e.sd, 5);
    write(&e.sd_beta, 1);
    write(&e.nis, 1);
    std::fprintf(out, ",%u", static_cast<unsigned>(e.faults));
    if (noise_columns) {
      write(e.q, 5);
      write(e.r, 3);
    }
    std::fputc('\n', out);
  }
}

void printSummary(const Options& o, const vse::estimator::FilterConfig& config,
                  const vse::tools::SensorLog& log, double dt,
                  const std::vector<vse::tools::EstimateRow>& rows, std::size_t gap_steps) {
  long fused[3] = {0, 0, 0}, rejected[3] = {0, 0, 0};
  long predict_only = static_cast<long>(gap_steps);
  std::uint32_t resets = rows.empty() ? 0 : rows.back().reset_count;
  double max_nis = 0.0, sum_nis = 0.0;
  long nis_count = 0;
  for (const auto& e : rows) {
    for (int i = 0; i < 3; ++i) {
      fused[i] += (e.fused >> i) & 1u;
      rejected[i] += (e.rejected >> i) & 1u;
    }
    if (e.fused == 0) ++predict_only;
    if (e.fused != 0) {
      sum_nis += e.nis;
      ++nis_count;
      if (e.nis > max_nis) max_nis = e.nis;
    }
  }
  // The fixed techniques adapt nothing, so their summary names no Q form.
  const bool fixed = o.technique.adapt == vse::estimator::AdaptKind::kNone;
  const std::string q_form = vse::estimator::adaptedQForm(o.technique, config);
  const std::string q_form_text = q_form == "none" ? "" : ", Q " + q_form;
  std::fprintf(stderr,
               "vse-estimate: %s (%s, preset %s, adapts %s%s, input noise %s, Q0 %s, R0 %s, "
               "stiffness sd %g, lowest friction %g), %zu rows, dt %.4f s\n",
               std::string(o.technique.name()).c_str(), o.single_precision ? "float" : "double",
               o.paper_preset ? "paper" : "default",
               fixed ? "nothing" : vse::estimator::adaptedNoise(config), q_form_text.c_str(),
               vse::estimator::formatNumberList(config.input_noise).c_str(),
               vse::estimator::formatNumberList(config.q0).c_str(),
               vse::estimator::formatNumberList(vse::estimator::effectiveR0(config)).c_str(),
               config.stiffness_uncertainty, config.lowest_friction, rows.size(), dt);
  std::fprintf(stderr, "  fused       vx %ld, r %ld, ay %ld\n", fused[0], fused[1], fused[2]);
  std::fprintf(stderr, "  gated out   vx %ld, r %ld, ay %ld\n", rejected[0], rejected[1],
               rejected[2]);
  std::fprintf(stderr, "  predict-only steps %ld, resets %u, mean NIS %.3f, max NIS %.3f\n",
               predict_only, resets, nis_count ? sum_nis / static_cast<double>(nis_count) : 0.0,
               max_nis);
  const std::vector<double> beta_true = log.extraSeries("beta_true");
  const std::vector<double> r_true = log.extraSeries("r_true");
  if (!beta_true.empty() && !r_true.empty() && !rows.empty()) {
    std::fprintf(stderr, "  against the log's truth: beta RMSE %.3e rad, r RMSE %.3e rad/s\n",
                 vse::tools::rmse(vse::tools::sideslipSeries(rows), beta_true),
                 vse::tools::rmse(vse::tools::stateSeries(rows, 2), r_true));
  }
}

// Gaps are stepped through (run_estimator.hpp); what the filter cannot follow is a warning. Rows
// are numbered from 1, the header not counted.
void reportSampling(const vse::tools::SamplingReport& r, double dt) {
  if (r.gaps > 0) {
    std::fprintf(stderr,
                 "vse-estimate: %zu gap%s in the log stepped through with %zu predict-only steps, "
                 "the inputs held (the longest: rows %zu and %zu, %.6g s apart)\n",
                 r.gaps, r.gaps == 1 ? "" : "s", r.fill_steps, r.longest_gap_row,
                 r.longest_gap_row + 1, r.longest_gap);
  }
  if (r.cut_short > 0) {
    std::fprintf(stderr,
                 "vse-estimate: warning: %zu gap%s longer than %zu steps of %.6g s, the first "
                 "before row %zu: stepped through that far only, so the filter's clock is behind "
                 "the log's from there (split the log at the gap)\n",
                 r.cut_short, r.cut_short == 1 ? "" : "s", vse::tools::kMaxGapFillSteps, dt,
                 r.first_cut_short_row + 1);
  }
  if (r.close > 0) {
    std::fprintf(stderr,
                 "vse-estimate: warning: %zu interval%s under the step of %.6g s (the shortest: "
                 "rows %zu and %zu, %.6g s apart), where the filter still steps once a row: "
                 "resample the log, or give --dt\n",
                 r.close, r.close == 1 ? "" : "s", dt, r.closest_row, r.closest_row + 1, r.closest);
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const int rc = parseArgs(argc, argv, o); rc >= 0) return rc;

  vse::estimator::FilterConfig config =
      o.paper_preset ? vse::estimator::paperConfig() : vse::estimator::defaultConfig();
  o.tunables.applyTo(config);
  if (!o.vehicle.empty()) {
    std::string error;
    if (!vse::tools::loadVehicleFile(o.vehicle, config.vehicle, error)) return fail(error);
  }

  std::string text, error;
  if (!vse::tools::readText(o.input, text, error)) return fail(error);
  vse::tools::SensorLog log;
  vse::tools::ParseError perr;
  if (!vse::tools::parseSensorLog(text, log, perr)) {
    const std::string where = o.input == "-" ? "<stdin>" : o.input;
    return fail(where + (perr.line ? ":" + std::to_string(perr.line) : "") + ": " + perr.message);
  }
  if (log.rows.empty()) return fail("the log has a header but no rows");
  const double dt = o.dt > 0.0 ? o.dt : vse::tools::inferredPeriod(log);
  if (!(dt > 0.0)) return fail("cannot infer the step period from one row: give --dt");
  config.dt = dt;
  config = vse::tools::withInitialSpeed(config, log);
  const vse::tools::SamplingReport sampling = vse::tools::samplingReport(log, dt);
  reportSampling(sampling, dt);

  const auto rows = vse::tools::runTechnique(o.technique, o.single_precision, log, config);

  std::FILE* out = stdout;
  if (o.output != "-") {
    out = std::fopen(o.output.c_str(), "w");
    if (out == nullptr) return fail("cannot write '" + o.output + "'");
  }
  writeEstimates(out, rows, o.single_precision, o.noise_columns);
  if (out != stdout && std::fclose(out) != 0) return fail("error writing '" + o.output + "'");
  if (!o.quiet) printSummary(o, config, log, dt, rows, sampling.fill_steps);
  return 0;
}
