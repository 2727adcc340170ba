#include "exo/controller/lipm.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace exo::controller {
namespace {

// State (x, xdot) of eq. 1, integrated with classical RK4.
struct Rk4State {
  Eigen::Vector2d x, v;
};

Rk4State rk4(const Rk4State& s0, const Eigen::Vector2d& cop, double omega, double t, int steps) {
  const double h = t / steps;
  const double w2 = omega * omega;
  auto acc = [&](const Eigen::Vector2d& x) -> Eigen::Vector2d { return w2 * (x - cop); };  // eq. 1
  Rk4State s = s0;
  for (int i = 0; i < steps; ++i) {
    const Eigen::Vector2d k1x = s.v, k1v = acc(s.x);
    const Eigen::Vector2d k2x = s.v + 0.5 * h * k1v, k2v = acc(s.x + 0.5 * h * k1x);
    const Eigen::Vector2d k3x = s.v + 0.5 * h * k2v, k3v = acc(s.x + 0.5 * h * k2x);
    const Eigen::Vector2d k4x = s.v + h * k3v, k4v = acc(s.x + h * k3x);
    s.x += h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    s.v += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  return s;
}

TEST(Lipm, OmegaIsSqrtGOverHeight) {
  EXPECT_NEAR(lipm_omega(9.81, 0.92), std::sqrt(9.81 / 0.92), 1e-15);
  EXPECT_NEAR(lipm_omega(9.81, 9.81), 1.0, 1e-15);
}

TEST(Lipm, DcmIsComPlusVelocityOverOmega) {
  const Eigen::Vector2d xi = dcm({0.1, -0.2}, {0.6, 0.3}, 3.0);
  EXPECT_NEAR(xi.x(), 0.3, 1e-15);
  EXPECT_NEAR(xi.y(), -0.1, 1e-15);
}

TEST(Lipm, ClosedFormMatchesRk4OfEquationOne) {
  const double omega = lipm_omega(9.81, 0.92);
  const Eigen::Vector2d cops[] = {{0.0, 0.0}, {0.05, -0.09}, {-0.2, 0.3}};
  const Rk4State starts[] = {
      {{0.0, 0.0}, {0.4, 0.0}}, {{0.02, 0.01}, {-0.3, 0.25}}, {{-0.1, 0.05}, {0.0, 0.0}}};
  for (const auto& cop : cops) {
    for (const auto& s0 : starts) {
      for (const double t : {0.05, 0.3, 0.8}) {
        const Rk4State ref = rk4(s0, cop, omega, t, 20000);
        LipmState st;
        st.com_m = s0.x;
        st.dcm_m = dcm(s0.x, s0.v, omega);
        const LipmState out = lipm_propagate(st, cop, omega, t);
        EXPECT_LT((out.com_m - ref.x).cwiseAbs().maxCoeff(), 1e-9) << "t=" << t;
        EXPECT_LT((out.dcm_m - dcm(ref.x, ref.v, omega)).cwiseAbs().maxCoeff(), 1e-9) << "t=" << t;
        EXPECT_LT((lipm_com_velocity(out, omega) - ref.v).cwiseAbs().maxCoeff(), 1e-9);
      }
    }
  }
}

TEST(Lipm, DcmDivergesFromCopAndComConvergesToCapturedDcm) {
  const double omega = 3.0;
  LipmState st;
  st.com_m = {0.0, 0.0};
  st.dcm_m = {0.1, 0.0};
  // eq. 6: the distance to the CoP grows by e^{omega t}
  const LipmState a = lipm_propagate(st, {0.0, 0.0}, omega, 0.5);
  EXPECT_NEAR(a.dcm_m.x(), 0.1 * std::exp(1.5), 1e-12);
  // eq. 5: with the CoP on the DCM the DCM stays and the CoM converges to it
  const LipmState b = lipm_propagate(st, st.dcm_m, omega, 0.5);
  EXPECT_NEAR(b.dcm_m.x(), 0.1, 1e-15);
  EXPECT_NEAR(b.com_m.x(), (0.0 - 0.1) * std::exp(-1.5) + 0.1, 1e-12);
}

}  // namespace
}  // namespace exo::controller
