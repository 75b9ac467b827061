// vse-eval: the paper's study in one command. Simulates the five manoeuvres at mu 0.8 and 0.4 in
// both truth modes, runs the six techniques over K seeds, and writes docs/results.md (tables in
// the paper's layout, summaries, consistency, sensitivity, robustness, computational load) and
// the time series the plots are drawn from. See --help.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "forces_known_ekf.hpp"
#include "maneuver.hpp"
#include "metrics.hpp"
#include "run_estimator.hpp"
#include "simulator.hpp"
#include "vse/estimator/tunable_options.hpp"

namespace {

using namespace vse;
using estimator::AdaptKind;
using estimator::FilterKind;
using estimator::Technique;

constexpr const char* kUsage = R"(usage: vse-eval [options]

Runs the study: 5 manoeuvres x mu 0.8, 0.4 x 6 techniques x K seeds, in the matched and the
Magic Formula truth modes; writes the Markdown report and the plot data.

Options:
  --seeds K        seeds per cell [3]
  --adapt-noise both|q|r  what the adaptive techniques adapt [q, the default tunables': R stays
                   at R0]; both: Q and R, as the paper; r: Q stays at Q0 (vse-estimate --help)
  --input-noise SD_DELTA,SD_AX  input sensors' noise the filters count [1e-4,0.1, the default
                   tunables']; 0,0 takes the inputs as exact, as the paper (vse-estimate --help)
  --q-form full|diagonal  how CM and the MLP-UKF adapt Q [full]; diagonal: held diagonal, as
                   the MLP-EKF always does (vse-estimate --help)
  --q0 VX,VY,R,FXF,FXR  the filters' Q0 diagonal, per 10 ms [0.0001,1e-05,1e-05,25000,25000]
  --r0 VX,R,AY     the filters' R0 diagonal [0.0025,1e-05,0.01, the default tunables'; the
                   sensors' noise stays the simulator's] (vse-estimate --help)
  --stiffness-uncertainty S  relative one-sigma of the cornering stiffnesses the filters count
                   [0, the default tunables': left out] (vse-estimate --help)
  --lowest-friction MU  the lowest road friction the filters allow for [0, the default
                   tunables': left out]; the matched truth's tires never saturate, so its runs
                   leave it out (vse-estimate --help)
  --output FILE    Markdown report [docs/results.md]
  --data DIR       time series for the plots (CSV) [docs/results]
  --subset         only the regression subset (matched truth, sine, seed 1, all techniques,
                   both mu) as a Markdown table on standard output; nothing else is written
  --no-timing      leave out the computational-load table (it is the only part that is not
                   bit-for-bit reproducible)
  --help           this text
)";

const char* kManeuvers[] = {"sine", "dlc", "jturn", "fishhook", "slalom"};
const char* kManeuverTitles[] = {"Sinusoidal steer (table 4)", "Double lane change (table 5)",
                                 "J-turn (table 6)", "Fishhook (table 7)", "Slalom (table 8)"};
const double kFrictions[] = {0.8, 0.4};
constexpr const Technique* kTechniques = estimator::kAllTechniques;
const char* kPaperNumber[] = {"", " (I)", " (II)", "", " (III)", " (IV)"};

// The study's filter setup: the default tunables, started from the paper's x0 (50 kN force
// guesses, so P0 of the forces widened to (50 kN)^2).
estimator::FilterConfig studyConfig(const model::VehicleParams& estimator_car) {
  estimator::FilterConfig c = estimator::defaultConfig();
  c.x0 = {30.0, 0.01, 0.001, 50000.0, 50000.0};
  c.p0[3] = c.p0[4] = 2.5e9;
  c.vehicle = estimator_car;
  return c;
}

// From here on the adaptive techniques have started (adaptation_start_steps, 1 s at 100 Hz) and
// the MLP window (50 innovations) has filled.
constexpr double kSettledFrom = 2.0;  // s

// The grip used: the truth's horizontal acceleration over the road's mu g (the friction circle
// limits each axle's combined force, truth_model.hpp). Bins of the sideslip NEES table.
const std::vector<double> kGripUsedEdges = {0.2, 0.4, 0.6, 0.8};

struct RunMetrics {
  double beta_rmse, r_rmse, beta_max, nees, beta_nees, nis, t_converge;
  double beta_rmse_settled, r_rmse_settled;              // from kSettledFrom on
  tools::BinnedMeans beta_nees_by_grip{kGripUsedEdges};  // from kSettledFrom on
  std::vector<double> beta, r;  // time series (kept for the plots of seed 1)
};

struct Scenario {
  tools::SensorLog log;
  tools::TruthStates truth;
  std::vector<double> t, beta_true, r_true, delta, ax;
  std::vector<double> grip_used;  // sqrt(ax^2 + ay^2) / (mu g) of the truth
  tools::TruthMode mode;
};

Scenario simulateScenario(const char* maneuver, double mu, tools::TruthMode mode,
                          std::uint64_t seed, const model::VehicleParams& truth_car) {
  tools::SimulationConfig sim;
  sim.car = truth_car;
  sim.car.mu = mu;
  sim.truth = mode;
  sim.seed = seed;
  tools::Maneuver m;
  tools::Maneuver::builtIn(maneuver, sim.car, sim.initial_speed, m);
  const auto samples = tools::simulate(m, sim);
  Scenario s;
  s.mode = mode;
  s.log = tools::toSensorLog(samples);
  for (const auto& x : samples) {
    s.truth.push_back({x.vx_true, x.vy_true, x.r_true, x.fxf_true, x.fxr_true});
    s.t.push_back(x.t);
    s.beta_true.push_back(x.beta_true);
    s.r_true.push_back(x.r_true);
    s.delta.push_back(x.delta);
    s.ax.push_back(x.ax);
    s.grip_used.push_back(std::hypot(x.ax_true, x.ay_true) / (mu * model::kGravity));
  }
  return s;
}

// The matched truth's tires are the model's own, linear and without a friction limit: nothing
// saturates there for a lowest friction to allow for.
RunMetrics evaluate(const Scenario& s, Technique t, estimator::FilterConfig config) {
  if (s.mode == tools::TruthMode::kMatched) config.lowest_friction = 0.0;
  const auto rows = tools::runTechnique(t, false, s.log, config, &s.truth);
  RunMetrics m{};
  std::vector<double> nees, beta_nees, nis;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& e = rows[i];
    m.beta.push_back(e.beta);
    m.r.push_back(e.x[2]);
    nees.push_back(e.nees);
    const double z = (e.beta - s.beta_true[i]) / e.sd_beta;  // 0 at standstill
    beta_nees.push_back(z * z);
    if (s.t[i] >= kSettledFrom) m.beta_nees_by_grip.add(s.grip_used[i], z * z);
    if (e.fused == 0b111) nis.push_back(e.nis);
  }
  m.beta_rmse = tools::rmse(m.beta, s.beta_true);
  m.r_rmse = tools::rmse(m.r, s.r_true);
  m.beta_max = tools::maxAbsError(m.beta, s.beta_true);
  m.nees = tools::mean(nees);
  m.beta_nees = tools::mean(beta_nees);
  m.nis = tools::mean(nis);
  m.t_converge = tools::timeToConverge(s.t, m.beta, s.beta_true, 1e-3);
  std::size_t first = 0;
  while (first < s.t.size() && s.t[first] < kSettledFrom) ++first;
  auto tail = [first](const std::vector<double>& v) {
    return std::vector<double>(v.begin() + static_cast<std::ptrdiff_t>(first), v.end());
  };
  m.beta_rmse_settled = tools::rmse(tail(m.beta), tail(s.beta_true));
  m.r_rmse_settled = tools::rmse(tail(m.r), tail(s.r_true));
  return m;
}

std::string sci(double v) {
  if (!std::isfinite(v)) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, "%.2e", v);
  return b;
}
std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "never";
  char b[32];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}
std::string pm(const std::vector<double>& v) {
  return sci(tools::mean(v)) + " ± " + sci(tools::standardDeviation(v));
}

// results[mode][maneuver][mu][technique][seed]
using Results = std::vector<std::vector<std::vector<std::vector<std::vector<RunMetrics>>>>>;

const char* modeName(int mode) {
  return mode == 0 ? "matched" : "magic-formula";
}

void writeTables(std::ostream& md, const Results& res, int mode, int seeds) {
  for (int m = 0; m < 5; ++m) {
    md << "\n#### " << kManeuverTitles[m] << "\n\n";
    md << "| technique | run | β RMSE μ=0.8 (rad) | r RMSE μ=0.8 (rad/s) | β RMSE μ=0.4 (rad) | r "
          "RMSE μ=0.4 (rad/s) |\n";
    md << "|---|---|---|---|---|---|\n";
    for (int t = 0; t < 6; ++t) {
      for (int k = 0; k < seeds; ++k) {
        const RunMetrics& a = res[mode][m][0][t][k];
        const RunMetrics& b = res[mode][m][1][t][k];
        md << "| " << (k == 0 ? std::string(kTechniques[t].name()) + kPaperNumber[t] : "") << " | "
           << k + 1 << " | " << sci(a.beta_rmse) << " | " << sci(a.r_rmse) << " | "
           << sci(b.beta_rmse) << " | " << sci(b.r_rmse) << " |\n";
      }
    }
  }
  md << "\n#### Summary over the " << seeds
     << " seeds (mean ± sd), consistency and convergence\n\n";
  md << "NEES: mean over the run of the 5-state normalised estimation error squared (5 for a "
        "consistent filter); β NEES: the same for the sideslip alone, (β error / sd_β)^2 with "
        "sd_β the filter's own one-sigma of β (1 for a consistent filter); NIS: mean over fully "
        "fused steps (3 expected); convergence: first time after which |β error| stays below "
        "1e-3 rad (seed 1).\n\n";
  md << "| manoeuvre | μ | technique | β RMSE (rad) | r RMSE (rad/s) | max abs β error (rad) | "
        "NEES | β NEES | NIS | converged (s) |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (int m = 0; m < 5; ++m) {
    for (int f = 0; f < 2; ++f) {
      for (int t = 0; t < 6; ++t) {
        std::vector<double> b, r, bm, ne, bn, ni;
        for (int k = 0; k < seeds; ++k) {
          const RunMetrics& x = res[mode][m][f][t][k];
          b.push_back(x.beta_rmse);
          r.push_back(x.r_rmse);
          bm.push_back(x.beta_max);
          ne.push_back(x.nees);
          bn.push_back(x.beta_nees);
          ni.push_back(x.nis);
        }
        md << "| " << kManeuvers[m] << " | " << kFrictions[f] << " | " << kTechniques[t].name()
           << " | " << pm(b) << " | " << pm(r) << " | " << sci(tools::mean(bm)) << " | "
           << fixed(tools::mean(ne), 2) << " | " << fixed(tools::mean(bn), 2) << " | "
           << fixed(tools::mean(ni), 2) << " | " << fixed(res[mode][m][f][t][0].t_converge, 2)
           << " |\n";
      }
    }
  }
  // The ranking of the paper's four techniques by mean β RMSE over all cells.
  double mean_rmse[6] = {};
  for (int t = 0; t < 6; ++t) {
    std::vector<double> all;
    for (int m = 0; m < 5; ++m)
      for (int f = 0; f < 2; ++f)
        for (int k = 0; k < seeds; ++k) all.push_back(res[mode][m][f][t][k].beta_rmse);
    mean_rmse[t] = tools::mean(all);
  }
  int order[4] = {1, 2, 4, 5};
  std::sort(order, order + 4, [&](int a, int b) { return mean_rmse[a] < mean_rmse[b]; });
  md << "\nRanking of the paper's techniques by β RMSE averaged over all manoeuvres, frictions and "
        "seeds (best first): ";
  for (int i = 0; i < 4; ++i) {
    md << (i ? " < " : "") << kTechniques[order[i]].name() << kPaperNumber[order[i]] << " "
       << sci(mean_rmse[order[i]]);
  }
  const bool same = order[0] == 2 && order[1] == 1 && order[2] == 5 && order[3] == 4;
  md << ". The paper's ranking is II < I < IV < III; "
     << (same ? "ours agrees." : "**ours differs.**") << " Fixed-noise EKF: " << sci(mean_rmse[0])
     << ", fixed-noise UKF: " << sci(mean_rmse[3]) << ".\n";
}

// A study setting varied: each of `configs` (labelled `labels`) runs the techniques `include`
// picks over the study's scenarios at the given frictions (the first only with the matched
// truth, which has no friction limit); configs[main] is the study's own, whose figures come
// from `res`. One row per truth mode, manoeuvre, friction and technique, each cell "a / b / ..."
// over the variants, means over the seeds.
struct Variants {
  std::vector<std::string> labels;
  std::vector<estimator::FilterConfig> configs;
  std::size_t main;
  std::vector<double> frictions;
  bool (*include)(Technique);

  // "a / b / ...", as the cells list the variants.
  std::string joinedLabels() const {
    std::string names;
    for (const std::string& l : labels) names += (names.empty() ? "" : " / ") + l;
    return names;
  }
};

void writeVariantRows(std::ostream& md, const Results& res, int seeds,
                      const model::VehicleParams& car, const Variants& v) {
  const std::string names = v.joinedLabels();
  md << "| truth | manoeuvre | μ | technique | β RMSE " << names << " (rad) | r RMSE " << names
     << " (rad/s) | NEES " << names << " | β NEES " << names << " |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  const std::size_t n = v.configs.size();
  for (int mode = 0; mode < 2; ++mode) {
    const auto truth_mode =
        mode == 0 ? tools::TruthMode::kMatched : tools::TruthMode::kMagicFormula;
    for (int m = 0; m < 5; ++m) {
      for (double mu : v.frictions) {
        const int f = mu == kFrictions[0] ? 0 : 1;
        if (mode == 0 && f == 1) continue;  // the matched truth has no friction limit
        std::vector<Scenario> scenarios;
        for (int k = 0; k < seeds; ++k) {
          scenarios.push_back(simulateScenario(kManeuvers[m], mu, truth_mode,
                                               static_cast<std::uint64_t>(k + 1), car));
        }
        for (int t = 0; t < 6; ++t) {
          if (!v.include(kTechniques[t])) continue;
          std::vector<std::array<double, 4>> sums(n);  // beta, r, NEES, beta NEES
          for (int k = 0; k < seeds; ++k) {
            const auto seed = static_cast<std::size_t>(k);
            for (std::size_t c = 0; c < n; ++c) {
              const RunMetrics run = c == v.main
                                         ? res[mode][m][f][t][seed]
                                         : evaluate(scenarios[seed], kTechniques[t], v.configs[c]);
              const double metrics[4] = {run.beta_rmse, run.r_rmse, run.nees, run.beta_nees};
              for (std::size_t i = 0; i < 4; ++i) sums[c][i] += metrics[i] / seeds;
            }
          }
          md << "| " << (mode == 0 ? "matched" : "Magic Formula") << " | " << kManeuvers[m] << " | "
             << mu << " | " << kTechniques[t].name();
          for (std::size_t i = 0; i < 4; ++i) {
            md << " |";
            for (std::size_t c = 0; c < n; ++c) {
              char out[32];
              std::snprintf(out, sizeof out, i < 2 ? " %.2e" : " %.3g", sums[c][i]);
              md << (c ? " /" : "") << out;
            }
          }
          md << " |\n";
        }
      }
    }
  }
}

// Adapting one covariance or both: lag-0 innovation statistics cannot tell Q from R
// (docs/estimator.md, identifiability), so the adaptive techniques run adapting both (the
// paper's form), Q only (R held at R0) and R only (Q held at Q0), at mu 0.8.
void writeOneCovarianceTable(std::ostream& md, const Results& res, int seeds,
                             const model::VehicleParams& car, const estimator::FilterConfig& study,
                             const std::string& main_choice) {
  Variants v{{"both", "q", "r"}, {study, study, study}, 0, {kFrictions[0]}, [](Technique t) {
               return t.adapt != estimator::AdaptKind::kNone;
             }};
  for (std::size_t c = 0; c < 3; ++c) {
    estimator::setAdaptedNoise(v.labels[c], v.configs[c]);
    if (v.labels[c] == main_choice) v.main = c;
  }
  md << "\n## Adapting one covariance\n\n"
     << "Lag-0 innovation statistics cannot separate Q from R (docs/estimator.md), so the adaptive "
        "techniques run adapting both (`both`, the paper's form), Q only with R held at R0 (`q`: "
        "R from the sensors' data sheets, the default) and R only with Q held at Q0 (`r`); `"
     << main_choice << "` is the tables above. μ = 0.8, mean over the " << seeds
     << " seeds (`vse-eval --adapt-noise both|q|r` gives the full tables).\n\n";
  writeVariantRows(md, res, seeds, car, v);
}

// The adapted Q as a full matrix (the study's) or held diagonal (FilterConfig::diagonal_q), for
// the techniques that option changes.
void writeQFormTable(std::ostream& md, const Results& res, int seeds,
                     const model::VehicleParams& car, const estimator::FilterConfig& study) {
  const std::size_t main = study.diagonal_q ? 1 : 0;
  Variants v{
      {"full", "diagonal"}, {study, study}, main, {kFrictions[0], kFrictions[1]}, [](Technique t) {
        return t.adapt == estimator::AdaptKind::kCm ||
               (t.adapt == estimator::AdaptKind::kMlp && t.filter == FilterKind::kUkf);
      }};
  v.configs[0].diagonal_q = false;
  v.configs[1].diagonal_q = true;
  md << "\n## Adapted Q: full or diagonal\n\n"
     << "CM (eq 55) and the MLP-UKF's EM form (eq 67) adapt Q as a full matrix (`full`, the "
        "paper's form and the default) or on its diagonal only (`diagonal`, "
        "FilterConfig::diagonal_q, `--q-form`), as the MLP-EKF always does; `"
     << v.labels[main]
     << "` is the tables above. Only the diagonal forms recover a constant diagonal Q on a "
        "synthetic system (docs/estimator.md, identifiability). Mean over the "
     << seeds << " seeds.\n\n";
  writeVariantRows(md, res, seeds, car, v);
}

// The values of one setting a table compares, with the study's own added if it is another.
std::vector<double> withStudyValue(std::vector<double> values, double study) {
  if (std::find(values.begin(), values.end(), study) == values.end()) {
    values.push_back(study);
    std::sort(values.begin(), values.end());
  }
  return values;
}

// The techniques of the stiffness tables: the fixed UKF and the CM-RAUKF give the EKF's and the
// CM-RAEKF's figures to three digits and are left out.
bool inStiffnessTables(Technique t) {
  return t.filter == FilterKind::kEkf || t.adapt == AdaptKind::kMlp;
}

// The cornering stiffnesses counted as uncertain (FilterConfig::stiffness_uncertainty) or not:
// the tire model's error, which the innovations do not show (docs/estimator.md). 0, 0.05 and 0.1,
// and the study's own value if it is another.
void writeStiffnessTable(std::ostream& md, const Results& res, int seeds,
                         const model::VehicleParams& car, const estimator::FilterConfig& study) {
  const std::vector<double> values = withStudyValue({0.0, 0.05, 0.1}, study.stiffness_uncertainty);
  Variants v{{}, {}, 0, {kFrictions[0], kFrictions[1]}, inStiffnessTables};
  for (std::size_t c = 0; c < values.size(); ++c) {
    std::ostringstream label;
    label << values[c];
    v.labels.push_back(label.str());
    v.configs.push_back(study);
    v.configs.back().stiffness_uncertainty = values[c];
    if (values[c] == study.stiffness_uncertainty) v.main = c;
  }
  md << "\n## Counting the tire model's error\n\n"
     << "The filters count each axle's cornering stiffness as known to a relative one-sigma of "
     << v.joinedLabels() << " (`--stiffness-uncertainty`; " << v.labels[v.main]
     << " is the tables above): the Magic Formula tires are not the model's linear ones, an "
        "error the innovations do not show (docs/estimator.md). The fixed UKF and the CM-RAUKF "
        "give the EKF's and the CM-RAEKF's figures to three digits and are left out. Mean over "
        "the "
     << seeds << " seeds.\n\n";
  writeVariantRows(md, res, seeds, car, v);
}

// The sideslip's NEES by the grip the car uses, pooled over the manoeuvres the linear-tire
// model can follow, both frictions and the seeds: how far a consumer can trust sd_beta. The
// stiffness uncertainty at 0 and 0.1 (the RAV4 profile's) and the lowest friction allowed for at
// 0 and 0.4 (the wet road's), and the study's own of each if it is another. Then, for the
// study's stiffness uncertainty, what allowing for the wet road costs and gains on each road.
void writeGripUsedTables(std::ostream& md, const Results& res, int seeds,
                         const model::VehicleParams& car, const estimator::FilterConfig& study) {
  const std::vector<double> stiffness = withStudyValue({0.0, 0.1}, study.stiffness_uncertainty);
  const std::vector<double> lowest = withStudyValue({0.0, 0.4}, study.lowest_friction);
  const int followable[] = {0, 1, 4};  // sine, dlc, slalom
  std::vector<Scenario> scenarios;     // [maneuver][friction][seed], flattened
  for (int m : followable) {
    for (double mu : kFrictions) {
      for (int k = 0; k < seeds; ++k) {
        scenarios.push_back(simulateScenario(kManeuvers[m], mu, tools::TruthMode::kMagicFormula,
                                             static_cast<std::uint64_t>(k + 1), car));
      }
    }
  }
  struct Row {
    std::string technique;
    double stiffness, lowest_friction;
    tools::BinnedMeans nees{kGripUsedEdges};
    double beta_rmse[2] = {}, r_rmse[2] = {}, beta_nees[2] = {}, nis[2] = {};  // by road mu
  };
  std::vector<Row> rows;
  const double runs_per_road = static_cast<double>(std::size(followable) * seeds);
  for (int t = 0; t < 6; ++t) {
    if (!inStiffnessTables(kTechniques[t])) continue;
    for (double s : stiffness) {
      for (double mu_min : lowest) {
        Row row{std::string(kTechniques[t].name()), s, mu_min};
        estimator::FilterConfig c = study;
        c.stiffness_uncertainty = s;
        c.lowest_friction = mu_min;
        const bool from_study = s == study.stiffness_uncertainty && mu_min == study.lowest_friction;
        std::size_t i = 0;
        for (int m : followable) {
          for (int f = 0; f < 2; ++f) {
            for (int k = 0; k < seeds; ++k, ++i) {
              const RunMetrics run = from_study ? res[1][m][f][t][static_cast<std::size_t>(k)]
                                                : evaluate(scenarios[i], kTechniques[t], c);
              row.nees.add(run.beta_nees_by_grip);
              row.beta_rmse[f] += run.beta_rmse / runs_per_road;
              row.r_rmse[f] += run.r_rmse / runs_per_road;
              row.beta_nees[f] += run.beta_nees / runs_per_road;
              row.nis[f] += run.nis / runs_per_road;
            }
          }
        }
        rows.push_back(std::move(row));
      }
    }
  }
  const tools::BinnedMeans& steps = rows.front().nees;  // the truth's bins: the same in every row
  md << "\n## Sideslip sigma against the grip used\n\n"
     << "The mean of (β error / sd_β)^2, 1 for an honest sd_β, by the grip the car uses: u = "
        "sqrt(ax^2 + ay^2) / (μ g) of the truth. Magic Formula truth; the sine, DLC and slalom "
        "(the manoeuvres a linear-tire model can follow) at μ 0.8 and 0.4 and the "
     << seeds << " seeds pooled, every step from " << kSettledFrom
     << " s on; a column head gives the share of those steps in its bin. S is the stiffness "
        "uncertainty the filters count (`--stiffness-uncertainty`; "
     << study.stiffness_uncertainty
     << " is the tables above, 0.1 the RAV4 profile's), lowest μ the lowest road friction they "
        "allow for (`--lowest-friction`; "
     << study.lowest_friction
     << " is the tables above, 0.4 the wet road's); the techniques of the table above.\n\n"
     << "| technique | S | lowest μ |";
  for (std::size_t b = 0; b < steps.bins(); ++b) {
    const auto& e = steps.edges();
    const std::string range = b == 0 ? "u < " + fixed(e[0], 1)
                              : b == steps.bins() - 1
                                  ? "u ≥ " + fixed(e.back(), 1)
                                  : fixed(e[b - 1], 1) + " ≤ u < " + fixed(e[b], 1);
    md << " " << range << " ("
       << fixed(100.0 * static_cast<double>(steps.count(b)) / static_cast<double>(steps.total()), 1)
       << " %) |";
  }
  md << " all |\n|---|---|---|";
  for (std::size_t b = 0; b <= steps.bins(); ++b) md << "---|";
  md << "\n";
  for (const Row& row : rows) {
    md << "| " << row.technique << " | " << row.stiffness << " | " << row.lowest_friction;
    for (std::size_t b = 0; b <= row.nees.bins(); ++b) {  // the bins, then all of them
      char cell[32];
      std::snprintf(cell, sizeof cell, " %.3g",
                    b < row.nees.bins() ? row.nees.mean(b) : row.nees.overallMean());
      md << " |" << cell;
    }
    md << " |\n";
  }

  // The same runs by road, at the study's S: lowest μ 0, then each other value.
  std::vector<const Row*> shown;
  for (const Row& row : rows) {
    if (row.stiffness == study.stiffness_uncertainty) shown.push_back(&row);
  }
  std::ostringstream names;
  for (std::size_t j = 0; j < lowest.size(); ++j) names << (j == 0 ? "" : " / ") << lowest[j];
  md << "\nBy road, at S = " << study.stiffness_uncertainty
     << ": the same runs' whole-run β and r RMSE, β NEES (1 for an honest sd_β) and NIS (3 "
        "expected), each the mean over the three manoeuvres and the seeds, with lowest μ "
     << names.str()
     << ". Lowest μ 0.4 on the dry road allows for twice the grip used that the road's own μ "
        "would, so there sd_β errs on the safe side.\n\n"
     << "| technique | μ | β RMSE, lowest μ " << names.str()
     << " (rad) | r RMSE, same (rad/s) | β NEES, "
     << "same | NIS, same |\n|---|---|---|---|---|---|\n";
  for (std::size_t first = 0; first < shown.size(); first += lowest.size()) {
    for (int f = 0; f < 2; ++f) {
      md << "| " << shown[first]->technique << " | " << kFrictions[f];
      const auto cell = [&](auto metric, bool scientific) {
        md << " | ";
        for (std::size_t j = 0; j < lowest.size(); ++j) {
          const double v = metric(*shown[first + j]);
          md << (j == 0 ? "" : " / ") << (scientific ? sci(v) : fixed(v, 2));
        }
      };
      cell([f](const Row& r) { return r.beta_rmse[f]; }, true);
      cell([f](const Row& r) { return r.r_rmse[f]; }, true);
      cell([f](const Row& r) { return r.beta_nees[f]; }, false);
      cell([f](const Row& r) { return r.nis[f]; }, false);
      md << " |\n";
    }
  }
}

// The matched truth's noise is known exactly: the truth adds none of its own, so the only process
// noise is the input sensors' (which the input-noise term carries), and the sensors' sigmas are
// the simulator's. A fixed EKF given exactly that (Q of Vx, Vy and r zero, R the simulated
// variances, the input-noise term at the simulated sigmas) is as good as a filter on this model
// can be expected to be, but for the forces: the truth's follow the ax profile's steps, which no
// random walk matches, so their Q, the one free choice, is scanned.
constexpr double kForceQGrid[] = {1e3, 3e3, 1e4, 3e4, 1e5};  // N^2 a step
constexpr std::size_t kForceQs = std::size(kForceQGrid);

estimator::FilterConfig noiseExactConfig(estimator::FilterConfig c, double force_q) {
  const tools::SensorNoise noise = tools::SimulationConfig{}.noise;
  c.q0 = {0.0, 0.0, 0.0, force_q, force_q};
  c.r0 = {noise.vx * noise.vx, noise.r * noise.r, noise.ay * noise.ay};
  c.input_noise = {noise.delta, noise.ax};
  c.stiffness_uncertainty = 0.0;  // the matched truth's tires are the model's own
  return c;
}

// What the noise-exact table reports of a run: beta and r RMSE over the whole run and from
// kSettledFrom on, and the NEES.
enum ReferenceMetric { kBeta, kYawRate, kBetaSettled, kYawRateSettled, kNees, kReferenceMetrics };

std::array<double, kReferenceMetrics> referenceMetrics(const RunMetrics& run) {
  return {run.beta_rmse, run.r_rmse, run.beta_rmse_settled, run.r_rmse_settled, run.nees};
}

// `res`: the study's runs, whose matched mu 0.8 MLP-RAEKF ones the table compares.
void writeNoiseExactTable(std::ostream& md, const Results& res, int seeds,
                          const model::VehicleParams& car, const estimator::FilterConfig& study) {
  std::string grid;
  for (double q : kForceQGrid) {  // as "3e3"
    const int exponent = static_cast<int>(std::floor(std::log10(q)));
    char b[16];
    std::snprintf(b, sizeof b, "%ge%d", q / std::pow(10.0, exponent), exponent);
    grid += (grid.empty() ? "" : " / ") + std::string(b);
  }
  md << "\n## Against a filter that knows the noise\n\n"
     << "Matched truth, where the noise is known exactly. A fixed EKF given it (Q of Vx, Vy and r "
        "zero, since the truth adds no process noise but the input sensors', which the "
        "input-noise term carries; R the simulated sensor variances) is as good as a filter on "
        "this model can be expected to be, but for one free choice: the forces' Q, since the "
        "truth's forces follow the ax profile's steps, which no random walk matches. It is "
        "scanned over "
     << grid
     << " N^2 a step; its NEES (5 for a consistent filter) says how well it knows its own "
        "error. The MLP-RAEKF is the study's (default tunables); its ratios are to the best of "
        "the scan (for β and for r separately, by whole-run RMSE), over the whole run and from "
     << kSettledFrom
     << " s on, once its adaptation has started and its window has filled. The last column is a "
        "floor under every filter: the noise-exact EKF told the truth's axle forces at every "
        "step (tools/vse-eval/forces_known_ekf.hpp), states the others must estimate from the "
        "speed and ay alone. Mean over the "
     << seeds << " seeds.\n\n"
     << "| manoeuvre | noise-exact EKF β RMSE, force Q " << grid
     << " (rad) | noise-exact EKF r RMSE, same (rad/s) | noise-exact EKF NEES, same | MLP-RAEKF "
        "β / r | MLP-RAEKF over the best noise-exact, β / r | the same from "
     << kSettledFrom << " s on | told the forces: β / r |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  for (int m = 0; m < 5; ++m) {
    // sums[c]: configuration c (the grid, then the MLP-RAEKF), mean over the seeds
    std::vector<std::array<double, kReferenceMetrics>> sums(kForceQs + 1);
    double told[2] = {0.0, 0.0};  // beta, r RMSE of the EKF told the forces, mean over the seeds
    for (int k = 0; k < seeds; ++k) {
      const Scenario s = simulateScenario(kManeuvers[m], kFrictions[0], tools::TruthMode::kMatched,
                                          static_cast<std::uint64_t>(k + 1), car);
      const tools::ForcesKnownRun floor =
          tools::runForcesKnownEkf(s.log, s.truth, noiseExactConfig(study, kForceQGrid[0]));
      told[0] += tools::rmse(floor.beta, s.beta_true) / seeds;
      told[1] += tools::rmse(floor.r, s.r_true) / seeds;
      for (std::size_t c = 0; c <= kForceQs; ++c) {
        const auto x = referenceMetrics(
            c < kForceQs ? evaluate(s, kTechniques[0], noiseExactConfig(study, kForceQGrid[c]))
                         : res[0][m][0][2][k]);
        for (std::size_t i = 0; i < x.size(); ++i) sums[c][i] += x[i] / seeds;
      }
    }
    std::string cells[3];  // beta, r, NEES over the grid
    std::size_t best[2] = {0, 0};
    for (std::size_t c = 0; c < kForceQs; ++c) {
      for (int i : {kBeta, kYawRate}) {
        cells[i] += (c ? " / " : "") + sci(sums[c][i]);
        if (sums[c][i] < sums[best[i]][i]) best[i] = c;
      }
      cells[2] += (c ? " / " : "") + fixed(sums[c][kNees], 2);
    }
    const auto& mlp = sums[kForceQs];
    auto ratio = [&](int metric, int best_of) {
      return fixed(mlp[metric] / sums[best[best_of]][metric], 2);
    };
    md << "| " << kManeuvers[m] << " | " << cells[0] << " | " << cells[1] << " | " << cells[2]
       << " | " << sci(mlp[kBeta]) << " / " << sci(mlp[kYawRate]) << " | " << ratio(kBeta, kBeta)
       << " / " << ratio(kYawRate, kYawRate) << " | " << ratio(kBetaSettled, kBeta) << " / "
       << ratio(kYawRateSettled, kYawRate) << " | " << sci(told[0]) << " / " << sci(told[1])
       << " |\n";
  }
}

void writeSeries(const std::string& dir, const char* mode, const char* maneuver, double mu,
                 const Scenario& s, const std::vector<const RunMetrics*>& runs) {
  char name[256];
  std::snprintf(name, sizeof name, "%s/series_%s_%s_mu%02d.csv", dir.c_str(), mode, maneuver,
                static_cast<int>(std::lround(mu * 10)));
  std::ofstream out(name);
  out << "t,delta,ax,beta_true,r_true";
  for (int t = 0; t < 6; ++t) {
    out << ",beta_" << kTechniques[t].name() << ",r_" << kTechniques[t].name();
  }
  out << "\n";
  char buf[64];
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.2f", s.t[i]);
    out << buf;
    for (double v : {s.delta[i], s.ax[i], s.beta_true[i], s.r_true[i]}) {
      std::snprintf(buf, sizeof buf, ",%.6g", v);
      out << buf;
    }
    for (const RunMetrics* r : runs) {
      std::snprintf(buf, sizeof buf, ",%.6g,%.6g", r->beta[i], r->r[i]);
      out << buf;
    }
    out << "\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 3;
  std::string output = "docs/results.md", data = "docs/results";
  bool subset = false, timing = true;
  estimator::TunableOptions tunables;  // over the default tunables
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--subset") {
      subset = true;
    } else if (a == "--no-timing") {
      timing = false;
    } else if ((a == "--seeds" || a == "--output" || a == "--data" ||
                estimator::TunableOptions::isOption(a)) &&
               i + 1 < argc) {
      const std::string v = argv[++i];
      if (estimator::TunableOptions::isOption(a)) {
        if (const char* form = tunables.parse(a, v)) {
          std::fprintf(stderr, "vse-eval: %s must be %s, not '%s'\n", a.c_str(), form, v.c_str());
          return 2;
        }
      } else if (a == "--seeds") {
        seeds = std::atoi(v.c_str());
        if (seeds < 1 || seeds > 1000) {
          std::fprintf(stderr, "vse-eval: --seeds must be 1..1000\n");
          return 2;
        }
      } else if (a == "--output") {
        output = v;
      } else {
        data = v;
      }
    } else {
      std::fprintf(stderr, "vse-eval: unknown option '%s' (see --help)\n", a.c_str());
      return 2;
    }
  }
  const auto start = std::chrono::steady_clock::now();
  const model::VehicleParams car = model::paperVehicle();
  estimator::FilterConfig config = studyConfig(car);
  tunables.applyTo(config);
  const std::string adapted_noise = estimator::adaptedNoise(config);

  if (subset) {
    std::printf(
        "| technique | μ | β RMSE (rad) | r RMSE (rad/s) | NEES | NIS "
        "|\n|---|---|---|---|---|---|\n");
    for (double mu : kFrictions) {
      const Scenario s = simulateScenario("sine", mu, tools::TruthMode::kMatched, 1, car);
      for (int t = 0; t < 6; ++t) {
        const RunMetrics r = evaluate(s, kTechniques[t], config);
        std::printf("| %s | %.1f | %.6e | %.6e | %.4f | %.4f |\n",
                    std::string(kTechniques[t].name()).c_str(), mu, r.beta_rmse, r.r_rmse, r.nees,
                    r.nis);
      }
    }
    return 0;
  }

  std::filesystem::create_directories(data);
  Results res(2,
              std::vector(5, std::vector(2, std::vector(6, std::vector<RunMetrics>(
                                                               static_cast<std::size_t>(seeds))))));
  for (int mode = 0; mode < 2; ++mode) {
    const auto truth_mode =
        mode == 0 ? tools::TruthMode::kMatched : tools::TruthMode::kMagicFormula;
    for (int m = 0; m < 5; ++m) {
      for (int f = 0; f < 2; ++f) {
        for (int k = 0; k < seeds; ++k) {
          const Scenario s = simulateScenario(kManeuvers[m], kFrictions[f], truth_mode,
                                              static_cast<std::uint64_t>(k + 1), car);
          std::vector<const RunMetrics*> runs;
          for (int t = 0; t < 6; ++t) {
            res[mode][m][f][t][k] = evaluate(s, kTechniques[t], config);
            runs.push_back(&res[mode][m][f][t][k]);
          }
          if (k == 0) writeSeries(data, modeName(mode), kManeuvers[m], kFrictions[f], s, runs);
          for (int t = 0; t < 6; ++t) {  // the series are only needed for the plots
            res[mode][m][f][t][k].beta.clear();
            res[mode][m][f][t][k].r.clear();
          }
        }
      }
    }
  }
  const double study_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::ostringstream md;
  md << "# Results: the paper's study, reproduced\n\n"
     << "Generated by `bash tools/make-results.sh` (vse-eval --seeds " << seeds;
  tunables.forEachGiven(
      [&md](const char* option, const char* value) { md << ' ' << option << ' ' << value; });
  md << "); do not edit by hand. What the tables show: "
        "[results-commentary.md](results-commentary.md). "
        "Definitions: `tools/common/maneuver.hpp` (manoeuvres), "
        "`tools/common/simulator.hpp` (truth modes, sensor noise), `docs/estimator.md` "
        "(filters).\n\n"
     << "Setup: the paper's car (table 3) and tire (table 1) at 30 m/s; 20 s per run, sensors at "
        "100 Hz with ESC-class noise (one sigma: Vx 0.03 m/s, r 2.5e-3 rad/s, ay 0.1 m/s^2, ax "
        "0.1 m/s^2, steering 1e-4 rad road wheel); filters with the default tunables started from "
        "the paper's x0 = [30, 0.01, 0.001, 50000, 50000] (force variances (50 kN)^2); double "
        "precision. The adaptive techniques adapt "
     << (adapted_noise == "both" ? "Q and R, as the paper does"
         : adapted_noise == "q"  ? "Q, with R held at the data-sheet R0 (the default)"
                                 : "R, with Q held at Q0")
     << (config.diagonal_q ? "; CM and the MLP-UKF hold the adapted Q diagonal" : "")
     << "; every technique counts the input sensors' noise (steering, ax) at one sigma "
     << estimator::formatNumberList(config.input_noise).c_str()
     << " (rad, m/s^2; 0 = taken as exact)";
  if (tunables.q0)
    md << "; Q0 = diag(" << estimator::formatNumberList(config.q0).c_str() << ") per 10 ms (--q0)";
  if (tunables.r0)
    md << "; R0 = diag(" << estimator::formatNumberList(estimator::effectiveR0(config)).c_str()
       << ") (--r0, against the simulated sensors' variances)";
  if (config.stiffness_uncertainty != 0.0)
    md << ", and the cornering stiffnesses as known to a relative one-sigma of "
       << config.stiffness_uncertainty << " (--stiffness-uncertainty)";
  if (config.lowest_friction != 0.0)
    md << ", allowing for roads down to a friction of " << config.lowest_friction
       << " in the Magic Formula runs (--lowest-friction)";
  md << ". Seeds 1.." << seeds << ".\n";
  for (int mode = 0; mode < 2; ++mode) {
    md << "\n## "
       << (mode == 0 ? "Matched truth (the estimator's own discrete linear model)"
                     : "Magic Formula truth (Pacejka tires, saturation, load transfer)")
       << "\n";
    writeTables(md, res, mode, seeds);
  }
  writeOneCovarianceTable(md, res, seeds, car, config, adapted_noise);
  writeQFormTable(md, res, seeds, car, config);
  writeStiffnessTable(md, res, seeds, car, config);
  writeGripUsedTables(md, res, seeds, car, config);
  writeNoiseExactTable(md, res, seeds, car, config);

  // Sensitivity (tables 9-10): the estimator's parameter perturbed by +-1 %, truth nominal; O is
  // the RMS over the run of the MLP-RAEKF's estimate.
  md << "\n## Sensitivity (tables 9-10)\n\n"
     << "SI = (P/O) dO/dP (eq 70) by central difference (±1 %) for the estimator's m, lf and lr, "
        "the truth keeping the nominal car; O is the RMS over the run of the MLP-RAEKF's β (or r) "
        "estimate. Magic Formula truth, μ = 0.8, seed 1.\n\n"
     << "| manoeuvre | SI β, m | SI β, lf | SI β, lr | SI r, m | SI r, lf | SI r, lr "
        "|\n|---|---|---|---|---|---|---|\n";
  for (int m = 0; m < 5; ++m) {
    const Scenario s =
        simulateScenario(kManeuvers[m], 0.8, tools::TruthMode::kMagicFormula, 1, car);
    double si[2][3];
    for (int p = 0; p < 3; ++p) {
      for (int o = 0; o < 2; ++o) {
        auto estimate_rms = [&](double value) {
          estimator::FilterConfig c = config;
          (p == 0 ? c.vehicle.mass : p == 1 ? c.vehicle.lf : c.vehicle.lr) = value;
          const RunMetrics r = evaluate(s, kTechniques[2], c);
          const std::vector<double>& v = o == 0 ? r.beta : r.r;
          double sq = 0.0;
          for (double x : v) sq += x * x;
          return std::sqrt(sq / static_cast<double>(v.size()));
        };
        si[o][p] = tools::sensitivityIndex(estimate_rms, p == 0   ? car.mass
                                                         : p == 1 ? car.lf
                                                                  : car.lr);
      }
    }
    md << "| " << kManeuvers[m];
    for (int o = 0; o < 2; ++o)
      for (int p = 0; p < 3; ++p) md << " | " << fixed(si[o][p], 3);
    md << " |\n";
  }

  // Robustness (figure 19): the truth's CG moves, the estimator keeps the nominal lf, lr.
  md << "\n## Robustness to the CG position (figure 19)\n\n"
     << "The truth's lf/lr become 0.96/1.61 m (CG forward) and 1.06/1.51 m (CG back) while every "
        "estimator keeps the nominal 1.01/1.56 m. β RMSE (rad), Magic Formula truth, μ = 0.8, seed "
        "1.\n\n"
     << "| manoeuvre | technique | nominal | CG forward | change | CG back | change "
        "|\n|---|---|---|---|---|---|---|\n";
  for (int m = 0; m < 5; ++m) {
    double rm[3][6];
    const double lfs[3] = {car.lf, 0.96, 1.06};
    for (int c = 0; c < 3; ++c) {
      model::VehicleParams truth_car = car;
      truth_car.lf = lfs[c];
      truth_car.lr = car.wheelbase() - lfs[c];
      const Scenario s =
          simulateScenario(kManeuvers[m], 0.8, tools::TruthMode::kMagicFormula, 1, truth_car);
      for (int t = 0; t < 6; ++t) rm[c][t] = evaluate(s, kTechniques[t], config).beta_rmse;
    }
    for (int t = 0; t < 6; ++t) {
      md << "| " << (t == 0 ? kManeuvers[m] : "") << " | " << kTechniques[t].name() << " | "
         << sci(rm[0][t]) << " | " << sci(rm[1][t]) << " | "
         << fixed(100.0 * (rm[1][t] / rm[0][t] - 1.0), 0) << " % | " << sci(rm[2][t]) << " | "
         << fixed(100.0 * (rm[2][t] / rm[0][t] - 1.0), 0) << " % |\n";
    }
  }

  if (timing) {
    // Computational load (table 11): wall time of one technique over a whole 20 s simulation
    // (2001 steps) of the double lane change, median of 11 repetitions.
    const Scenario s = simulateScenario("dlc", 0.8, tools::TruthMode::kMagicFormula, 1, car);
    md << "\n## Computational load (table 11)\n\n"
       << "Wall time of the estimator alone over a whole 20 s run (2001 steps, double lane "
          "change), "
          "median of 11 repetitions, double precision, this build (release preset, g++ -O2) on "
          "this "
          "2-core machine; wall-clock figures are noisy here (docs/benchmarks.md has the "
          "callgrind instruction counts). The paper reports 62-107 s per simulation in MATLAB.\n\n"
       << "| technique | per run (ms) | per step (µs) |\n|---|---|---|\n";
    for (int t = 0; t < 6; ++t) {
      std::vector<double> ms;
      for (int rep = 0; rep < 11; ++rep) {
        const auto t0 = std::chrono::steady_clock::now();
        const auto rows = tools::runTechnique(kTechniques[t], false, s.log, config);
        ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
        if (rows.empty()) return 1;
      }
      std::sort(ms.begin(), ms.end());
      md << "| " << kTechniques[t].name() << " | " << fixed(ms[5], 2) << " | "
         << fixed(1000.0 * ms[5] / 2001.0, 2) << " |\n";
    }
    md << "\nThe whole study above (" << 2 * 5 * 2 * seeds << " simulations, "
       << 2 * 5 * 2 * 6 * seeds << " estimator runs) took " << fixed(study_seconds, 1)
       << " s of wall time.\n";
  }

  md << "\n## Plots\n\nβ and r of every technique against the truth, with the inputs and a zoom on "
        "the "
        "transient after the steering starts (seed 1):\n\n";
  for (int mode = 0; mode < 2; ++mode) {
    for (int m = 0; m < 5; ++m) {
      for (double mu : kFrictions) {
        char name[128];
        std::snprintf(name, sizeof name, "results/series_%s_%s_mu%02d.png", modeName(mode),
                      kManeuvers[m], static_cast<int>(std::lround(mu * 10)));
        md << "- [" << modeName(mode) << ", " << kManeuvers[m] << ", μ = " << mu << "](" << name
           << ")\n";
      }
    }
  }

  std::ofstream out(output);
  out << md.str();
  if (!out) {
    std::fprintf(stderr, "vse-eval: cannot write %s\n", output.c_str());
    return 2;
  }
  std::fprintf(stderr, "vse-eval: wrote %s and %s/ in %.1f s\n", output.c_str(), data.c_str(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return 0;
}
