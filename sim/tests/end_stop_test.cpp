// The end stops (URDF joint limits) on a rod hanging from a fixed base, whose effective inertia
// about the joint is m l^2 / 3 exactly: the soft stop's spring and damper against their closed
// forms and across physics steps, and the hard stop's step-bound overshoot.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "exo/sim/multibody.hpp"
#include "exo/sim/world.hpp"

namespace exo::sim {
namespace {

constexpr double kG = 9.81;
constexpr double kMass = 2.0;    // kg
constexpr double kLength = 0.8;  // m, the COM at half of it below the joint
constexpr double kInertia = kMass * kLength * kLength / 3.0;  // about the joint, kg m^2

std::string rod_urdf(double lower, double upper) {
  std::ostringstream s;
  const double i_cm = kMass * kLength * kLength / 12.0;
  s << "<robot name='rod'><link name='anchor'><inertial><mass value='1'/>"
    << "<inertia ixx='1e-4' iyy='1e-4' izz='1e-4' ixy='0' ixz='0' iyz='0'/></inertial></link>"
    << "<link name='rod'><inertial><origin xyz='0 0 " << -kLength / 2 << "'/><mass value='" << kMass
    << "'/><inertia ixx='" << i_cm << "' iyy='" << i_cm
    << "' izz='1e-4' ixy='0' ixz='0' iyz='0'/></inertial></link>"
    << "<joint name='hinge' type='revolute'><parent link='anchor'/><child link='rod'/>"
    << "<origin xyz='0 0 2'/><axis xyz='0 1 0'/><limit lower='" << lower << "' upper='" << upper
    << "' effort='10' velocity='10'/></joint></robot>";
  return s.str();
}

struct Swing {
  std::vector<double> q;  ///< the joint's angle at every millisecond
  double deepest = 0.0;   ///< the deepest overshoot past the upper bound, rad
  std::int64_t engaged = 0;
};

/// The rod let go at q0 with velocity w0, simulated for t_s at the given step.
Swing swing(const EndStopModel& model, double lower, double upper, double q0, double w0,
            double rate_hz, double t_s) {
  World world(WorldParams{kG, 1.0, 10, false});
  BuildOptions o{true};
  o.joint_limits = true;
  o.end_stops = model;
  o.collides = false;
  MultiBody body(world, rod_urdf(lower, upper), "rod", o);
  const int hinge = body.joint("hinge");
  body.set_joint_position(hinge, q0);
  body.bullet().setJointVel(hinge, w0);
  Swing s;
  const int per_ms = static_cast<int>(std::lround(rate_hz / 1000.0));
  const int n = static_cast<int>(std::lround(t_s * rate_hz));
  for (int k = 1; k <= n; ++k) {
    world.step(1.0 / rate_hz);
    body.update_kinematics();
    const double q = body.bullet().getJointPos(hinge);
    s.deepest = std::max(s.deepest, q - upper);
    if (k % per_ms == 0) s.q.push_back(q);
  }
  EXPECT_EQ(body.end_stops().size(), 1U);
  s.engaged = body.end_stops().at(0).second->engaged_steps();
  return s;
}

constexpr double kOmega = 50.0;  // rad/s: the stops' natural frequency on the rod, below
constexpr double kStiffness = kInertia * kOmega * kOmega;  // N m / rad

EndStopModel soft(double stiffness = kStiffness, double damping_ratio = 1.0) {
  return {true, stiffness, damping_ratio};
}

// Resting on its lower bound, gravity presses the rod into the stop with m g l/2 sin(q): the soft
// stop holds it at the depth of its spring, the hard one at the bound.
TEST(EndStops, ASoftStopHoldsItsLoadAtTheDepthOfItsSpring) {
  const double bound = 0.5;
  for (const double k : {300.0, 1000.0, 10000.0}) {
    const Swing s = swing(soft(k), bound, 1.0, bound, 0.0, 2000.0, 2.0);
    const double depth = bound - s.q.back();
    const double load = kMass * kG * kLength / 2.0 * std::sin(bound - depth);
    EXPECT_NEAR(depth, load / k, 0.01 * load / k) << "stiffness " << k;
    EXPECT_EQ(s.engaged, 3999) << "on the stop at every step after the first (at the bound)";
  }
  const Swing hard = swing(EndStopModel{}, bound, 1.0, bound, 0.0, 2000.0, 2.0);
  EXPECT_LT(std::abs(bound - hard.q.back()), 1e-4);
  EXPECT_GT(hard.engaged, 3900);
}

// Swung into its upper bound at w0, a critically damped stop of natural frequency w (k = I w^2)
// stops it w0 / (e w) past the bound (x = w0 t e^-wt), the same at 1, 2 and 8 kHz, and the swing
// after it is the same; a hard stop's overshoot is at most what one step travels, so it shrinks
// with the step.
TEST(EndStops, ASoftStopIsTheSameStopAtAnyStep) {
  const double upper = 0.3;
  const double w0 = 3.0;  // rad/s at q = 0: 2.71 at the bound
  std::vector<Swing> soft_runs, hard_runs;
  for (const double rate : {1000.0, 2000.0, 8000.0}) {
    soft_runs.push_back(swing(soft(), -1.0, upper, 0.0, w0, rate, 0.5));
    hard_runs.push_back(swing(EndStopModel{}, -1.0, upper, 0.0, w0, rate, 0.5));
  }
  // the speed at the bound, from energy: w^2 = w0^2 - 2 (m g l/2) (1 - cos q) / I
  const double w_hit =
      std::sqrt(w0 * w0 - 2.0 * kMass * kG * kLength / 2.0 * (1.0 - std::cos(upper)) / kInertia);
  const double expected = w_hit / (std::exp(1.0) * kOmega);  // 20 mrad
  for (const Swing& s : soft_runs) EXPECT_NEAR(s.deepest, expected, 0.1 * expected);
  const auto worst = [](const Swing& a, const Swing& fine) {
    double w = 0.0;
    for (size_t i = 0; i < fine.q.size(); ++i) w = std::max(w, std::abs(a.q[i] - fine.q[i]));
    return w;
  };
  // measured: 0.97 mrad at 1 kHz and 1.01 at 2 kHz (5 % of the depth)
  for (int i = 0; i < 2; ++i)
    EXPECT_LT(worst(soft_runs[i], soft_runs[2]), 0.06 * expected) << "against 8 kHz";
  // the hard stop: an overshoot of a step's travel or less (measured 1.8 mrad at 1 kHz, 0.45 at
  // 2 kHz), and at 1 kHz a swing after it 42 mrad away from 8 kHz's (0.36 at 2 kHz)
  EXPECT_GT(hard_runs[0].deepest, 2.0 * hard_runs[2].deepest);
  EXPECT_LT(hard_runs[0].deepest, w_hit * 1e-3);
  EXPECT_LT(hard_runs[2].deepest, 2.0 * w_hit / 8000.0);  // measured 0.11 mrad
  EXPECT_GT(worst(hard_runs[0], hard_runs[2]), 10.0 * worst(soft_runs[0], soft_runs[2]));
}

// Without gravity, the rod swung into the stop leaves it at a speed its damping ratio sets: a
// bounce that falls with the ratio, and at 1 the e^-2 at which a critically damped stop lets go.
TEST(EndStops, ASoftStopsDampingRatioSetsItsBounce) {
  const double upper = 0.3;
  const auto speed_after = [&](double zeta) {
    World world(WorldParams{0.0, 1.0, 10, false});  // no gravity: the stop alone sends it back
    BuildOptions o{true};
    o.joint_limits = true;
    o.end_stops = soft(kStiffness, zeta);
    o.collides = false;
    MultiBody body(world, rod_urdf(-1.0, upper), "rod", o);
    const int hinge = body.joint("hinge");
    body.set_joint_position(hinge, 0.0);
    body.bullet().setJointVel(hinge, 2.0);
    for (int k = 0; k < 2000; ++k) {
      world.step(0.5e-3);
      body.update_kinematics();
    }
    return -body.bullet().getJointVel(hinge) / 2.0;  // back out, as a fraction of 2 rad/s
  };
  // a unilateral spring-damper lets go when its force is 0: a rebound of exp(-zeta pi /
  // sqrt(1 - zeta^2)) or more, so a bounce that falls with zeta; at zeta 1 it lets go slowly
  const double r01 = speed_after(0.1), r03 = speed_after(0.3), r1 = speed_after(1.0);
  // measured 0.71, 0.43 and 0.13 (a critically damped stop lets go at t = 2 / w, at e^-2 of w0);
  // 0.71 against the continuous 0.73: the implicit step's own damping, about 2 % at 2 kHz
  EXPECT_GT(r01, std::exp(-0.1 * M_PI / std::sqrt(1 - 0.01)) - 0.05);
  EXPECT_GT(r01, r03);
  EXPECT_GT(r03, r1);
  EXPECT_NEAR(r1, std::exp(-2.0), 0.02);
}

}  // namespace
}  // namespace exo::sim
