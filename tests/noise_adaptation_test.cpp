// Point 3: covariance matching and the maximum-likelihood window recover a known constant Q and R
// on a synthetic linear system, and track a step change in R.
//
// The system is test::LinearModel (every state reaches a measurement within two steps). Truth: Q =
// diag(1e-3, 1e-3, 1e-3, 1e-4, 1e-4), R = diag(1e-2, 2e-2, 5e-3). The filters start from Q0 = 4 Q
// and R0 = R / 4 (both wrong by 4x, in opposite directions). Its two random walks' Q is beyond
// any estimator in the run (tools/analysis/noise_identifiability.py), so every Q diagonal is
// checked on two systems built for it: "coupled" (the random walks drive the measured states)
// and "seen" (they are measured too).
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>

#include "test_support.hpp"
#include "vse/estimator/ekf.hpp"
#include "vse/estimator/noise_adaptation.hpp"
#include "vse/estimator/ukf.hpp"

namespace {

using namespace vse;
using test::LinearModel;
using test::Mat3;
using test::Mat5;
using test::Vec3;
using test::Vec5;

constexpr double kTrueQ[5] = {1e-3, 1e-3, 1e-3, 1e-4, 1e-4};
constexpr double kTrueR[3] = {1e-2, 2e-2, 5e-3};

struct Averages {
  Vec5 q = Vec5::Zero();
  Vec3 r = Vec3::Zero();
};

enum class Adapt { kQ, kR, kBoth };

// Drives `filter` with `steps` steps of `model` under Q = diag(q_true), R = diag(kTrueR), noise
// from `seed`; R's first diagonal is multiplied by r_step_factor from r_step_at on. Returns the
// adapted diagonals averaged over the last `average_over` steps (the estimates fluctuate step to
// step; the average is what "recovered" means here).
template <typename Filter>
Averages simulate(Filter& filter, const LinearModel<double>& model, const Vec5& q_true,
                  std::uint64_t seed, int steps, int average_over, double r_step_factor = 1.0,
                  int r_step_at = -1, double* mean_nis = nullptr) {
  tools::GaussianNoise noise(seed);
  const Mat5 Q = q_true.asDiagonal();
  double nis_sum = 0.0;
  Vec5 x = Vec5::Zero();
  Averages avg;
  for (int k = 0; k < steps; ++k) {
    Mat3 R = Vec3(kTrueR).asDiagonal();
    if (r_step_at >= 0 && k >= r_step_at) R(0, 0) *= r_step_factor;
    const Eigen::Vector2d u(std::sin(0.05 * k), std::cos(0.03 * k));
    x = model.A * x + model.B * u + test::sample<5>(noise, Q);
    const Vec3 y = model.C * x + test::sample<3>(noise, R);
    filter.step(u, estimator::MeasurementSample<double>::all(y));
    if (k >= steps - average_over) {
      nis_sum += filter.status().nis;
      avg.q += filter.processNoise().diagonal() / average_over;
      avg.r += filter.measurementNoise().diagonal() / average_over;
    }
  }
  if (mean_nis != nullptr) *mean_nis = nis_sum / average_over;
  return avg;
}

// test::LinearModel with Q = diag(kTrueQ); what adapts starts 4x off (Q0 = 4 Q, R0 = R / 4).
template <typename Filter>
Averages run(Adapt which, int steps, int average_over, double r_step_factor = 1.0,
             int r_step_at = -1, double* mean_nis = nullptr) {
  const LinearModel<double> model;
  estimator::FilterConfig c = test::linearConfig();
  c.adapt_process_noise = which != Adapt::kR;
  c.adapt_measurement_noise = which != Adapt::kQ;
  for (int i = 0; i < 5; ++i) c.q0[i] = (which == Adapt::kR ? 1.0 : 4.0) * kTrueQ[i];
  for (int i = 0; i < 3; ++i) c.r0[i] = (which == Adapt::kQ ? 1.0 : 0.25) * kTrueR[i];
  Filter filter(model, c);
  return simulate(filter, model, Vec5(kTrueQ), 3, steps, average_over, r_step_factor, r_step_at,
                  mean_nis);
}

void expectWithin(const Averages& a, Adapt which, double tolerance, const char* name) {
  if (which != Adapt::kQ) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(a.r(i) / kTrueR[i], 1.0, tolerance) << name << " R(" << i << "," << i << ")";
    }
  }
  if (which != Adapt::kR) {
    for (int i = 0; i < 5; ++i) {
      EXPECT_NEAR(a.q(i) / kTrueQ[i], 1.0, tolerance) << name << " Q(" << i << "," << i << ")";
    }
  }
  std::printf("%s: R/R_true = %.3f %.3f %.3f, Q/Q_true = %.3f %.3f %.3f %.3f %.3f\n", name,
              a.r(0) / kTrueR[0], a.r(1) / kTrueR[1], a.r(2) / kTrueR[2], a.q(0) / kTrueQ[0],
              a.q(1) / kTrueQ[1], a.q(2) / kTrueQ[2], a.q(3) / kTrueQ[3], a.q(4) / kTrueQ[4]);
}

template <typename T, int N, int M>
using Mlp200 = estimator::MaximumLikelihoodWindow<T, N, M, 200>;
using CmEkf = estimator::Ekf<double, LinearModel, estimator::CovarianceMatching>;
using MlpEkf = estimator::Ekf<double, LinearModel, Mlp200>;
using CmUkf = estimator::Ukf<double, LinearModel, estimator::CovarianceMatching>;
using MlpUkf = estimator::Ukf<double, LinearModel, Mlp200>;

// Documented: with the other covariance known, each technique brings the adapted one from 4x off
// to within 20 % after 30,000 steps (averaged over the last 10,000). CM uses b = 0.997; MLP a
// 200-step window.
TEST(NoiseAdaptation, RecoversRWhenQIsKnown) {
  expectWithin(run<CmEkf>(Adapt::kR, 30000, 10000), Adapt::kR, 0.2, "CM-EKF, R adapted");
  expectWithin(run<MlpEkf>(Adapt::kR, 30000, 10000), Adapt::kR, 0.2, "MLP-EKF, R adapted");
  expectWithin(run<CmUkf>(Adapt::kR, 30000, 10000), Adapt::kR, 0.2, "CM-UKF, R adapted");
  expectWithin(run<MlpUkf>(Adapt::kR, 30000, 10000), Adapt::kR, 0.2, "MLP-UKF (EM), R adapted");
}

// Q with R known is only partly recovered, and this test pins exactly what holds (measured,
// 30,000 steps, mean of the last 10,000, Q/Q_true for states 0-4):
//   CM-EKF and CM-UKF   1.15 1.03 1.05 | 0.07 0.007
//   MLP-EKF (N = 200)   0.86 1.33 1.05 | 2934 0.51 (Q kept diagonal)
//   MLP-UKF (EM)        1.29 1.23 1.01 | 4.0  4.0 (not moved)
// The directly measured states (0-2) are within 20 % for CM and within 40 % for MLP; the two
// random-walk states, which reach the measurements only through A, are not recovered by any.
// tools/analysis/noise_identifiability.py shows why: no lag-0 statistic sees Q(4,4) at all (it
// shares one innovation variance with Q(2,2)) and Q(3,3) barely (sensitivity 1.6e-4), and even
// with every lag the Cramer-Rao bound at 30,000 steps is 30 % and 21 % (docs/estimator.md).
// A shortfall, reported in the issue note, not hidden by a wider tolerance on the states that
// do converge.
void expectMeasuredStatesQ(const Averages& a, double tolerance, const char* name) {
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(a.q(i) / kTrueQ[i], 1.0, tolerance) << name << " Q(" << i << "," << i << ")";
  }
  expectWithin(a, Adapt::kBoth, 1e9, name);  // prints all
}

TEST(NoiseAdaptation, RecoversQOfMeasuredStatesWhenRIsKnown) {
  expectMeasuredStatesQ(run<CmEkf>(Adapt::kQ, 30000, 10000), 0.2, "CM-EKF, Q adapted");
  expectMeasuredStatesQ(run<CmUkf>(Adapt::kQ, 30000, 10000), 0.2, "CM-UKF, Q adapted");
  expectMeasuredStatesQ(run<MlpEkf>(Adapt::kQ, 30000, 10000), 0.4, "MLP-EKF, Q adapted");
  expectMeasuredStatesQ(run<MlpUkf>(Adapt::kQ, 30000, 10000), 0.4, "MLP-UKF (EM), Q adapted");
}

// Where the measurements do carry every Q diagonal, MLP recovers them all. The "coupled" system
// of tools/analysis/noise_identifiability.py: test::LinearModel with the random walks driving all
// three measured states and those coupled (lag-0 singular values 0.17 0.11 0.066 0.054 0.038, no
// zero), Q = 1e-3 I, R known. Recovering a constant Q is a long-memory problem, so the window is
// 5,000 innovations (the product's 50 is for tracking). Measured, 300,000 steps, mean of the last
// 150,000, Q/Q_true, MLP-EKF: 1.00-1.09 0.96-1.13 0.95-1.04 0.97-1.09 0.97-1.11 over seeds 7-11
// (seeds 3-6, 400,000 steps: at most 1.18). The others do not (printed; the EM form's zero rows
// asserted):
//   CM (eq 55, the full Sage-Husa Q), here 1.55 2.01 2.43 0.51 0.094, and biased the same way
//     for seeds 3-5 and with b = 0.9997 (1.30-1.75 on states 0-2, 0.27-0.46 on 3-4): its update
//     K (e e' - S) K' moves Q only within the span the gain reaches, and it settles on a Q with
//     off-diagonal terms that gives the same S, not on the diagonal truth;
//   MLP-UKF (EM): Gq = Q P-^-1 K has zero rows for the random walks, so their Q never moves.
LinearModel<double> coupledModel() {
  LinearModel<double> model;
  const double couplings[][3] = {{0, 2, 0.184},  {0, 3, -0.297}, {0, 4, 0.155},  {1, 2, 0.047},
                                 {1, 3, -0.299}, {1, 4, 0.209},  {2, 0, -0.242}, {2, 1, -0.087},
                                 {2, 3, 0.212},  {2, 4, 0.121}};
  for (const auto& a : couplings) model.A(static_cast<int>(a[0]), static_cast<int>(a[1])) = a[2];
  return model;
}

// The coupled system with the random walks measured as well (C's columns 3-4 no longer zero;
// lag-0 singular values 0.18 0.11 0.065 0.050 0.041, the best of 150 random draws,
// noise_identifiability.py --system seen), so that h depends on every state.
LinearModel<double> seenModel() {
  LinearModel<double> model = coupledModel();
  const double columns[][3] = {{0, 3, 0.331},  {0, 4, -0.437}, {1, 3, 0.325},
                               {1, 4, -0.335}, {2, 3, -0.125}, {2, 4, -0.183}};
  for (const auto& c : columns) model.C(static_cast<int>(c[0]), static_cast<int>(c[1])) = c[2];
  return model;
}

// How Q adapts (FilterConfig::cm_forgetting, diagonal_q); the default is FilterConfig's.
struct QForm {
  double forgetting = estimator::FilterConfig{}.cm_forgetting;
  bool diagonal = estimator::FilterConfig{}.diagonal_q;
};

// Q/Q_true averaged over the last `average_over` of `steps` steps on `model` with Q = 1e-3 I,
// R known, from Q0 = 4 Q.
template <typename Filter>
Vec5 meanQ(const LinearModel<double>& model, int steps, int average_over, QForm form = {}) {
  const Vec5 q_true = Vec5::Constant(1e-3);
  estimator::FilterConfig c = test::linearConfig();
  c.adapt_measurement_noise = false;
  c.cm_forgetting = form.forgetting;
  c.diagonal_q = form.diagonal;
  for (int i = 0; i < 5; ++i) c.q0[i] = 4.0 * q_true(i);
  auto filter = std::make_unique<Filter>(model, c);  // the 5,000-innovation window: 160 kB
  return simulate(*filter, model, q_true, 7, steps, average_over).q.cwiseQuotient(q_true);
}

void printQ(const char* name, const Vec5& q) {
  std::printf("%s: Q/Q_true %.3f %.3f %.3f %.3f %.3f\n", name, q(0), q(1), q(2), q(3), q(4));
}

template <typename T, int N, int M>
using Mlp5000 = estimator::MaximumLikelihoodWindow<T, N, M, 5000>;

TEST(NoiseAdaptation, MlpRecoversEveryQDiagonalWhereTheInnovationsCarryThem) {
  const LinearModel<double> coupled = coupledModel();
  const Vec5 mlp = meanQ<estimator::Ekf<double, LinearModel, Mlp5000>>(coupled, 300000, 150000);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(mlp(i), 1.0, 0.2) << "MLP-EKF Q(" << i << "," << i << ")";
  const Vec5 cm = meanQ<CmEkf>(coupled, 300000, 150000);
  // Structural, so a shorter run shows it (the window fills at step 5,000).
  const Vec5 em = meanQ<estimator::Ukf<double, LinearModel, Mlp5000>>(coupled, 20000, 10000);
  EXPECT_NEAR(em(3), 4.0, 1e-9) << "the EM form's random-walk Q stays at Q0";
  EXPECT_NEAR(em(4), 4.0, 1e-9);
  EXPECT_GT((em.head<3>() - Vec3::Constant(4.0)).cwiseAbs().minCoeff(), 0.1) << "the others move";
  printQ("coupled system, MLP-EKF", mlp);
  printQ("coupled system, CM-EKF", cm);
  printQ("coupled system, MLP-UKF (EM), 20,000 steps", em);
}

// CM recovers them all too once its Q is held diagonal (diagonal_q), as the MLP-EKF's is: eq
// 55's update then stands still where diag(K (C - S) K') = 0, five equations for five unknowns,
// which on this system hold only at the truth. The forgetting factor sets a bias as well as the
// speed: a constant-gain stochastic approximation settles O(1 - b) away from its fixed point.
// Measured, seeds 3-8, mean of the second half of the run, Q/Q_true:
//   b = 0.997 (the paper's), 3,000,000 steps: 0.83-0.95 on states 0-2, 1.08-1.18 on 3-4;
//   b = 0.999, 1,000,000 steps: 0.95-1.06 on every state (3,000,000: 0.96-1.03);
//   b = 0.9997: not settled at 1,000,000 steps (0.43-1.56), 0.97-1.06 at 3,000,000.
// Like the MLP's 5,000-innovation window, b = 0.999 (a memory of 1,000 steps) is a setting for a
// constant Q; the product keeps the paper's 0.997 for tracking. The UKF's CM is the same update
// with the UKF's gain.
TEST(NoiseAdaptation, CmRecoversEveryQDiagonalWhereTheInnovationsCarryThemWhenQIsHeldDiagonal) {
  const LinearModel<double> coupled = coupledModel();
  const QForm diagonal{0.999, true};
  const Vec5 ekf = meanQ<CmEkf>(coupled, 1000000, 500000, diagonal);
  const Vec5 ukf = meanQ<CmUkf>(coupled, 1000000, 500000, diagonal);
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(ekf(i), 1.0, 0.2) << "CM-EKF, diagonal Q, Q(" << i << "," << i << ")";
    EXPECT_NEAR(ukf(i), 1.0, 0.2) << "CM-UKF, diagonal Q, Q(" << i << "," << i << ")";
  }
  printQ("coupled system, CM-EKF, diagonal Q, b = 0.999, 1,000,000 steps", ekf);
  printQ("coupled system, CM-UKF, diagonal Q, b = 0.999, 1,000,000 steps", ukf);

  // The diagonal form keeps Q diagonal; the full form, on the same data, does not.
  for (const bool diagonal_q : {true, false}) {
    estimator::FilterConfig c = test::linearConfig();
    c.adapt_measurement_noise = false;
    c.diagonal_q = diagonal_q;
    CmEkf filter(coupled, c);
    simulate(filter, coupled, Vec5::Constant(1e-3), 7, 2000, 1);
    const Mat5 q = filter.processNoise();
    const double off_diagonal = (q - Mat5(q.diagonal().asDiagonal())).cwiseAbs().maxCoeff();
    if (diagonal_q) {
      EXPECT_EQ(off_diagonal, 0.0);
    } else {
      EXPECT_GT(off_diagonal, 0.0);
    }
    EXPECT_TRUE(test::isSymmetricPositiveDefinite(q));
  }
}

// The EM form (MLP-UKF) recovers every Q diagonal where the measurements depend on every state
// (seenModel: its Gq = Q H' S^-1 then has no zero row) and Q is held diagonal. Measured, 300,000
// steps, mean of the last 150,000, 5,000-innovation window, Q/Q_true: 0.94-1.17 on every state
// over seeds 3-8 (1,000,000 steps: 0.95-1.11). Held full, as eq 67 has it, it settles on a
// correlated Q like CM's eq 55 (1.31 1.39 0.42 3.40 3.23 at 1,000,000 steps, seed 7; printed
// here at 300,000). On this system the K-congruence updates do not settle (scratch runs, seeds
// 3 and 7, 1,000,000 steps): diagonal CM at b = 0.999 ends 0.008-70x off, and the MLP-EKF's
// measured states' Q ends 11-31x off with a 200-innovation window, 0.49-4.2x with 1,000, and at
// its floor with 5,000 and 20,000. Which law converges depends on the system; none of the
// three recovers Q on both. The linearised mean dynamics at the truth say why
// (noise_identifiability.py, rate eigenvalues): here CM's and the MLP-EKF's have a negative
// one, -5.1e-5; on the coupled system the EM form's has two zeros.
TEST(NoiseAdaptation,
     EmRecoversEveryQDiagonalWhereTheMeasurementsSeeEveryStateWhenQIsHeldDiagonal) {
  using MlpUkf5000 = estimator::Ukf<double, LinearModel, Mlp5000>;
  const LinearModel<double> seen = seenModel();
  const Vec5 diagonal = meanQ<MlpUkf5000>(seen, 300000, 150000, {0.997, true});
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(diagonal(i), 1.0, 0.2) << "MLP-UKF (EM), diagonal Q, Q(" << i << "," << i << ")";
  }
  const Vec5 full = meanQ<MlpUkf5000>(seen, 300000, 150000);
  printQ("seen system, MLP-UKF (EM), diagonal Q", diagonal);
  printQ("seen system, MLP-UKF (EM), full Q", full);
}

// Adapting both (techniques I-IV as the paper runs them): the innovation covariance is matched,
// so the mean NIS is close to its expected 3, but Q and R separately are not identifiable from
// lag-0 innovations (noise_adaptation.hpp) and are only printed.
TEST(NoiseAdaptation, AdaptingBothMatchesTheInnovationCovariance) {
  double nis = 0.0;
  run<CmEkf>(Adapt::kBoth, 30000, 10000, 1.0, -1, &nis);
  EXPECT_NEAR(nis, 3.0, 0.3) << "CM-EKF";
  const Averages both = run<MlpEkf>(Adapt::kBoth, 30000, 10000, 1.0, -1, &nis);
  EXPECT_NEAR(nis, 3.0, 0.3) << "MLP-EKF";
  std::printf("MLP-EKF adapting both, mean NIS %.3f: ", nis);
  expectWithin(both, Adapt::kBoth, 1e9, "");
}

// R(0,0) quadruples at step 20,000 (Q known); 5,000 steps later the estimate has followed to
// within 20 % of the new value (averaged over the last 1,000 steps).
TEST(NoiseAdaptation, TracksAStepInR) {
  const Averages cm = run<CmEkf>(Adapt::kR, 25000, 1000, 4.0, 20000);
  EXPECT_NEAR(cm.r(0) / (4.0 * kTrueR[0]), 1.0, 0.2) << "CM";
  const Averages mlp = run<MlpEkf>(Adapt::kR, 25000, 1000, 4.0, 20000);
  EXPECT_NEAR(mlp.r(0) / (4.0 * kTrueR[0]), 1.0, 0.2) << "MLP";
  std::printf("after the R step: CM %.3f, MLP %.3f of the new R(0,0)\n", cm.r(0) / (4 * kTrueR[0]),
              mlp.r(0) / (4 * kTrueR[0]));
}

}  // namespace

namespace {

// Nothing about a covariance that does not adapt may reach the status: R floors far above R0
// would clamp every R candidate (kNoiseClamped), but with R known no candidate is computed (R
// starts at, and stays on, its floors: effectiveR0). Adapting R with the same floors shows that
// the bit is then set, so the first case can fail.
template <typename Filter>
int stepsWithNoiseFaults(bool adapt_q, bool adapt_r) {
  const LinearModel<double> model;
  estimator::FilterConfig c = test::linearConfig();
  c.adapt_process_noise = adapt_q;
  c.adapt_measurement_noise = adapt_r;
  for (int i = 0; i < 3; ++i) c.bounds.r_floor[i] = 10.0 * c.r0[i];
  Filter filter(model, c);
  tools::GaussianNoise noise(5);
  Vec5 x = Vec5::Zero();
  int flagged = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector2d u(std::sin(0.05 * k), std::cos(0.03 * k));
    x = model.A * x + model.B * u + test::sample<5>(noise, Mat5(Vec5(kTrueQ).asDiagonal()));
    const Vec3 y = model.C * x + test::sample<3>(noise, Mat3(Vec3(kTrueR).asDiagonal()));
    const auto& status = filter.step(u, estimator::MeasurementSample<double>::all(y));
    if (status.has(estimator::kNoiseClamped) || status.has(estimator::kNoiseFallback)) ++flagged;
  }
  for (int i = 0; i < 3 && !adapt_r; ++i)
    EXPECT_EQ(filter.measurementNoise()(i, i), c.bounds.r_floor[i]);
  for (int i = 0; i < 5 && !adapt_q; ++i) EXPECT_EQ(filter.processNoise()(i, i), c.q0[i]);
  return flagged;
}

TEST(NoiseAdaptation, FaultBitsDescribeOnlyTheCovarianceThatAdapts) {
  EXPECT_EQ((stepsWithNoiseFaults<CmEkf>(false, false)), 0);
  EXPECT_EQ((stepsWithNoiseFaults<MlpEkf>(false, false)), 0);
  EXPECT_GT((stepsWithNoiseFaults<CmEkf>(false, true)), 1000);
  EXPECT_GT((stepsWithNoiseFaults<MlpEkf>(false, true)), 1000);
}

}  // namespace
