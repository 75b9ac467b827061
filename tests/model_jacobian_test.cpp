// Point 1: the analytic Jacobians F and H equal central finite differences and forward-mode
// automatic differentiation (Eigen's AutoDiff) over a grid that includes large steering, hard
// braking, low speed (kinematic mode) and reversing.
#include <gtest/gtest.h>

#include <Eigen/Core>
// AutoDiff needs Eigen/Core first.
#include <unsupported/Eigen/AutoDiff>

#include "vse/model/single_track_model.hpp"

namespace {

using vse::model::LateralMode;
using vse::model::SingleTrackModel;
using Model = SingleTrackModel<double>;
using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, 5, 1>>;
using ADModel = SingleTrackModel<AD>;

struct Point {
  Model::State x;
  Model::Input u;
};

std::vector<Point> grid() {
  std::vector<Point> pts;
  const double speeds[] = {30.0, 12.0, 3.5, 1.0, 0.01, -2.0};
  const double steers[] = {0.0, 0.02, -0.1, 0.6};
  const double accels[] = {0.0, 2.0, -8.0};
  for (double vx : speeds) {
    for (double d : steers) {
      for (double ax : accels) {
        Model::State x;
        x << vx, 0.3 * d * std::abs(vx) + 0.05, 0.4 * d + 0.01, 1500.0 * ax + 200.0, -800.0;
        pts.push_back({x, Model::Input(d, ax)});
      }
    }
  }
  return pts;
}

double tolerance(double a, double b, double scale) {
  return 1e-6 * std::max(std::abs(a), std::abs(b)) + 1e-12 * scale;
}

template <typename A, typename B>
void expectClose(const A& analytic, const B& reference, const char* what, const Point& p) {
  const double scale = analytic.cwiseAbs().maxCoeff();
  for (int i = 0; i < analytic.rows(); ++i) {
    for (int j = 0; j < analytic.cols(); ++j) {
      EXPECT_NEAR(analytic(i, j), reference(i, j),
                  tolerance(analytic(i, j), reference(i, j), scale))
          << what << "(" << i << "," << j << ") at vx=" << p.x(0) << " delta=" << p.u(0)
          << " ax=" << p.u(1);
    }
  }
}

TEST(ModelJacobian, MatchesFiniteDifferencesAndAutoDiff) {
  const Model model;
  const ADModel ad_model;
  const double dt = 0.01;
  int kinematic_points = 0;
  for (const Point& p : grid()) {
    // The mode comes from the speed, as in the filter (fresh hysteresis state).
    const Model::Context c = model.context(p.u, p.x(0), LateralMode::kDynamic);
    if (c.mode == LateralMode::kKinematic) ++kinematic_points;
    const Model::StateMatrix F = model.transitionJacobian(c, p.x, dt);
    const Model::StateMatrix G = model.derivativeJacobian(c, p.x);
    const Model::MeasurementMatrix H = model.measurementJacobian(c, p.x);
    EXPECT_EQ(F, Model::StateMatrix(Model::StateMatrix::Identity() + G * dt));

    // Central differences of g and h (F = I + dg/dx dt; differencing f itself would drown the
    // dt-sized terms in the rounding of x), step relative to each state's size.
    Model::StateMatrix G_fd;
    Model::MeasurementMatrix H_fd;
    for (int j = 0; j < 5; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(p.x(j)));
      Model::State xp = p.x, xm = p.x;
      xp(j) += h;
      xm(j) -= h;
      G_fd.col(j) = (model.derivative(c, xp) - model.derivative(c, xm)) / (2 * h);
      H_fd.col(j) = (model.measure(c, xp) - model.measure(c, xm)) / (2 * h);
    }
    expectClose(G, G_fd, "dg/dx vs finite difference", p);
    expectClose(H, H_fd, "H vs finite difference", p);

    // Forward-mode AD through the same templated model code.
    Eigen::Matrix<AD, 5, 1> xa;
    for (int j = 0; j < 5; ++j) xa(j) = AD(p.x(j), 5, j);
    const Eigen::Matrix<AD, 2, 1> ua(AD(p.u(0)), AD(p.u(1)));
    const ADModel::Context ca = ad_model.context(ua, xa(0), LateralMode::kDynamic);
    const auto fa = ad_model.transition(ca, xa, AD(dt));
    const auto ha = ad_model.measure(ca, xa);
    Model::StateMatrix F_ad;
    Model::MeasurementMatrix H_ad;
    for (int i = 0; i < 5; ++i) F_ad.row(i) = fa(i).derivatives().transpose();
    for (int i = 0; i < 3; ++i) H_ad.row(i) = ha(i).derivatives().transpose();
    expectClose(F, F_ad, "F vs AutoDiff", p);
    expectClose(H, H_ad, "H vs AutoDiff", p);
  }
  EXPECT_GT(kinematic_points, 0) << "the grid must reach the kinematic low-speed mode";
}

// The input Jacobian df/du (the filters' input-noise term) against central differences of f in
// u and AutoDiff seeded on u, over the same grid plus a clamped steering angle and an ax that
// unloads the front axle completely (both pass no input change on).
TEST(ModelJacobian, InputJacobianMatchesFiniteDifferencesAndAutoDiff) {
  using AD2 = Eigen::AutoDiffScalar<Eigen::Matrix<double, 2, 1>>;
  const Model model;
  const SingleTrackModel<AD2> ad_model;
  const double dt = 0.01;
  std::vector<Point> pts = grid();
  pts.push_back({Model::State(20.0, 0.5, 0.3, 500.0, -300.0), Model::Input(1.2, 0.5)});
  pts.push_back({Model::State(20.0, 0.5, 0.3, 500.0, -300.0), Model::Input(0.05, 40.0)});
  int clamped = 0, unloaded = 0;
  for (const Point& p : pts) {
    const Model::Context c = model.context(p.u, p.x(0), LateralMode::kDynamic);
    clamped += c.steering_clamped ? 1 : 0;
    unloaded += c.fz.front == 0.0 ? 1 : 0;
    const Model::InputMatrix B = model.inputJacobian(c, p.x, dt);
    Model::InputMatrix B_fd;
    for (int j = 0; j < 2; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(p.u(j)));
      Model::Input up = p.u, um = p.u;
      up(j) += h;
      um(j) -= h;
      // The mode is the one of the point itself: differencing must not cross the hysteresis.
      Model::Context cp = model.context(up, p.x(0), LateralMode::kDynamic);
      Model::Context cm = model.context(um, p.x(0), LateralMode::kDynamic);
      cp.mode = cm.mode = c.mode;
      B_fd.col(j) = (model.derivative(cp, p.x) - model.derivative(cm, p.x)) * dt / (2 * h);
    }
    expectClose(B, B_fd, "df/du vs finite difference", p);

    Eigen::Matrix<AD2, 5, 1> xa;
    for (int j = 0; j < 5; ++j) xa(j) = AD2(p.x(j));
    const Eigen::Matrix<AD2, 2, 1> ua(AD2(p.u(0), 2, 0), AD2(p.u(1), 2, 1));
    const auto ca = ad_model.context(ua, xa(0), LateralMode::kDynamic);
    const auto fa = ad_model.transition(ca, xa, AD2(dt));
    Model::InputMatrix B_ad;
    for (int i = 0; i < 5; ++i) B_ad.row(i) = fa(i).derivatives().transpose();
    expectClose(B, B_ad, "df/du vs AutoDiff", p);
  }
  EXPECT_EQ(clamped, 1);
  EXPECT_EQ(unloaded, 1);
}

// The stiffness Jacobian df/d(dC/C) (the filters' stiffness-uncertainty term) against central
// differences of f in each axle's cornering stiffness, over the same grid: zero wherever the
// mode is kinematic, non-zero where a tire carries a lateral force.
TEST(ModelJacobian, StiffnessJacobianMatchesFiniteDifferences) {
  const Model model;
  const double dt = 0.01;
  int kinematic = 0, loaded = 0;
  for (const Point& p : grid()) {
    const Model::Context c = model.context(p.u, p.x(0), LateralMode::kDynamic);
    const Model::StiffnessMatrix G = model.stiffnessJacobian(c, p.x, dt);
    Model::StiffnessMatrix G_fd;
    const double h = 1e-6;
    for (int j = 0; j < 2; ++j) {
      Model::Context cp = c, cm = c;
      (j == 0 ? cp.cf : cp.cr) *= 1.0 + h;
      (j == 0 ? cm.cf : cm.cr) *= 1.0 - h;
      G_fd.col(j) = (model.derivative(cp, p.x) - model.derivative(cm, p.x)) * dt / (2 * h);
    }
    expectClose(G, G_fd, "df/ds vs finite difference", p);
    if (c.mode == LateralMode::kKinematic) {
      ++kinematic;
      EXPECT_EQ(G, Model::StiffnessMatrix::Zero());
    }
    if (G.cwiseAbs().maxCoeff() > 0.0) ++loaded;
  }
  EXPECT_GT(kinematic, 0);
  EXPECT_GT(loaded, 0);
}

TEST(ModelJacobian, StructureTheBenchmarksRelyOn) {
  const Model model;
  const Model::State x(25.0, 0.4, 0.2, 1000.0, -500.0);
  const Model::Context c = model.context(Model::Input(0.05, -1.0), x(0), LateralMode::kDynamic);
  const Model::StateMatrix F = model.transitionJacobian(c, x, 0.01);
  // Rows 4-5 of F are identity rows (random-walk forces).
  EXPECT_EQ(F.row(3), Model::StateMatrix::Identity().row(3));
  EXPECT_EQ(F.row(4), Model::StateMatrix::Identity().row(4));
  const Model::MeasurementMatrix H = model.measurementJacobian(c, x);
  EXPECT_EQ(H.row(0), Model::StateMatrix::Identity().row(0));
  EXPECT_EQ(H.row(1), Model::StateMatrix::Identity().row(2));
}

}  // namespace
