// Analytic checks of the Bullet multibody built by our URDF builder: pendulums against RK4,
// a free-falling and a sliding box against their closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "exo/sim/joint_damper.hpp"
#include "exo/sim/multibody.hpp"
#include "exo/sim/world.hpp"

namespace exo::sim {
namespace {

constexpr double kG = 9.81;
constexpr double kDt = 0.5e-3;  // 2 kHz, the simulator's default physics rate

std::string link_xml(const std::string& name, double mass, const Eigen::Vector3d& com,
                     const Eigen::Vector3d& inertia, const std::string& collision = "") {
  std::ostringstream s;
  s << "<link name='" << name << "'><inertial><origin xyz='" << com.x() << " " << com.y() << " "
    << com.z() << "'/><mass value='" << mass << "'/><inertia ixx='" << inertia.x() << "' iyy='"
    << inertia.y() << "' izz='" << inertia.z() << "' ixy='0' ixz='0' iyz='0'/></inertial>"
    << collision << "</link>";
  return s.str();
}

std::string joint_xml(const std::string& name, const std::string& parent, const std::string& child,
                      const Eigen::Vector3d& xyz) {
  std::ostringstream s;
  s << "<joint name='" << name << "' type='continuous'><parent link='" << parent
    << "'/><child link='" << child << "'/><origin xyz='" << xyz.x() << " " << xyz.y() << " "
    << xyz.z() << "'/><axis xyz='0 1 0'/></joint>";
  return s.str();
}

// Rod of mass m and length l hanging from its joint, COM at l/2: I_cm = m l^2 / 12 about y.
struct Rod {
  double m, l;
  double i_cm() const { return m * l * l / 12.0; }
};

std::string double_pendulum_urdf(const Rod& a, const Rod& b) {
  const Eigen::Vector3d small(1e-4, 1e-4, 1e-4);
  return "<robot name='pendulum'>" + link_xml("anchor", 1.0, {0, 0, 0}, small) +
         link_xml("upper", a.m, {0, 0, -a.l / 2}, {a.i_cm(), a.i_cm(), 1e-4}) +
         joint_xml("shoulder", "anchor", "upper", {0, 0, 2.0}) +
         (b.m > 0 ? link_xml("lower", b.m, {0, 0, -b.l / 2}, {b.i_cm(), b.i_cm(), 1e-4}) +
                        joint_xml("elbow", "upper", "lower", {0, 0, -a.l})
                  : std::string()) +
         "</robot>";
}

// Planar double pendulum of two rods (Lagrange), angles from the downward vertical, about +y.
// With the angle q about +y, a rod hanging down swings its tip to -x... only the relative
// geometry matters for the dynamics, so the ODE is the standard one.
struct State2 {
  double q1, q2, w1, w2;
};

State2 deriv(const State2& s, const Rod& a, const Rod& b) {
  const double m1 = a.m, m2 = b.m, l1 = a.l;
  const double c1 = a.l / 2, c2 = b.l / 2;
  const double i1 = a.i_cm(), i2 = b.i_cm();
  const double d = s.q1 - s.q2;
  // mass matrix
  const double m11 = i1 + m1 * c1 * c1 + m2 * l1 * l1;
  const double m12 = m2 * l1 * c2 * std::cos(d);
  const double m22 = i2 + m2 * c2 * c2;
  const double h1 =
      m2 * l1 * c2 * std::sin(d) * s.w2 * s.w2 + (m1 * c1 + m2 * l1) * kG * std::sin(s.q1);
  const double h2 = -m2 * l1 * c2 * std::sin(d) * s.w1 * s.w1 + m2 * c2 * kG * std::sin(s.q2);
  const double det = m11 * m22 - m12 * m12;
  const double a1 = (-h1 * m22 + h2 * m12) / det;
  const double a2 = (h1 * m12 - h2 * m11) / det;
  return {s.w1, s.w2, a1, a2};
}

State2 rk4(State2 s, const Rod& a, const Rod& b, double t, int n) {
  const double h = t / n;
  auto add = [](const State2& x, const State2& k, double f) {
    return State2{x.q1 + f * k.q1, x.q2 + f * k.q2, x.w1 + f * k.w1, x.w2 + f * k.w2};
  };
  for (int i = 0; i < n; ++i) {
    const State2 k1 = deriv(s, a, b);
    const State2 k2 = deriv(add(s, k1, h / 2), a, b);
    const State2 k3 = deriv(add(s, k2, h / 2), a, b);
    const State2 k4 = deriv(add(s, k3, h), a, b);
    s.q1 += h / 6 * (k1.q1 + 2 * k2.q1 + 2 * k3.q1 + k4.q1);
    s.q2 += h / 6 * (k1.q2 + 2 * k2.q2 + 2 * k3.q2 + k4.q2);
    s.w1 += h / 6 * (k1.w1 + 2 * k2.w1 + 2 * k3.w1 + k4.w1);
    s.w2 += h / 6 * (k1.w2 + 2 * k2.w2 + 2 * k3.w2 + k4.w2);
  }
  return s;
}

double energy(const State2& s, const Rod& a, const Rod& b) {
  const double c1 = a.l / 2, c2 = b.l / 2;
  const double d = s.q1 - s.q2;
  const double t = 0.5 * (a.i_cm() + a.m * c1 * c1 + b.m * a.l * a.l) * s.w1 * s.w1 +
                   0.5 * (b.i_cm() + b.m * c2 * c2) * s.w2 * s.w2 +
                   b.m * a.l * c2 * std::cos(d) * s.w1 * s.w2;
  const double v = -(a.m * c1 + b.m * a.l) * kG * std::cos(s.q1) - b.m * c2 * kG * std::cos(s.q2);
  return t + v;
}

// The period of a swing from its downward zero crossings, sample k at time k dt, linearly
// interpolated between samples.
class DownCrossings {
 public:
  DownCrossings(double q0, double dt) : last_(q0), dt_(dt) {}
  void add(int k, double q) {
    if (last_ > 0 && q <= 0) {
      const double t = (k - 1 + last_ / (last_ - q)) * dt_;
      if (n_ == 0) first_ = t;
      last_t_ = t;
      ++n_;
    }
    last_ = q;
  }
  [[nodiscard]] int count() const { return n_; }
  [[nodiscard]] double period() const { return (last_t_ - first_) / (n_ - 1); }

 private:
  double last_, dt_, first_ = 0.0, last_t_ = 0.0;
  int n_ = 0;
};

TEST(Physics, PendulumMatchesRk4PeriodAndEnergy) {
  World world(WorldParams{kG, 1.0, 10, false});
  const Rod rod{2.0, 0.8};
  MultiBody body(world, double_pendulum_urdf(rod, Rod{0, 0}), "pendulum", BuildOptions{true});
  const int j = body.joint("shoulder");
  const double q0 = 0.6;
  body.set_joint_position(j, q0);
  State2 ref{q0, 0, 0, 0};
  double e_max = 0.0;
  const double e0 = energy(ref, rod, Rod{1e-12, 1e-12});
  // zero crossings going down give the period
  DownCrossings sim(q0, kDt);
  for (int k = 1; k <= 10000; ++k) {  // 5 s
    world.step(kDt);
    body.update_kinematics();
    const double q = body.bullet().getJointPos(j);
    const double w = body.bullet().getJointVel(j);
    sim.add(k, q);
    e_max = std::max(e_max, std::abs(energy(State2{q, 0, w, 0}, rod, Rod{1e-12, 1e-12}) - e0));
  }
  // reference period from RK4: time between downward zero crossings
  State2 s = ref;
  const double h = 1e-4;
  DownCrossings rk(q0, h);
  for (int k = 1; k <= 50000; ++k) {
    s = rk4(s, rod, Rod{1e-12, 1e-12}, h, 1);
    rk.add(k, s.q1);
  }
  ASSERT_GE(sim.count(), 3);
  ASSERT_GE(rk.count(), 3);
  const double period = sim.period();
  const double ref_period = rk.period();
  EXPECT_NEAR(period, ref_period, 1e-3 * ref_period) << "period within 0.1 %";
  EXPECT_LT(e_max, 1e-3 * std::abs(e0)) << "energy within 0.1 % over 5 s";
  RecordProperty("period_s", std::to_string(period));
}

// A rotor's reflected inertia on the joint: the torque-to-acceleration ratio and the small-swing
// period both see I_pivot + J_armature.
TEST(Physics, ArmatureAddsReflectedInertiaAtTheJoint) {
  const Rod rod{2.0, 0.8};
  const double i_pivot = rod.m * rod.l * rod.l / 3.0;
  const double armature = 0.2;
  World world(WorldParams{kG, 1.0, 10, false});
  MultiBody body(world, double_pendulum_urdf(rod, Rod{0, 0}), "pendulum", BuildOptions{true});
  const int j = body.joint("shoulder");
  body.add_armature(j, armature);
  // from rest, hanging: the first step's acceleration is tau / (I + J)
  const double tau = 3.0;
  body.bullet().addJointTorque(j, tau);
  world.step(kDt);
  body.update_kinematics();
  EXPECT_NEAR(body.bullet().getJointVel(j) / kDt, tau / (i_pivot + armature),
              1e-3 * tau / (i_pivot + armature));
  // small swing: T = 2 pi sqrt((I + J) / (m g l / 2))
  body.bullet().setJointVel(j, 0.0);
  body.set_joint_position(j, 0.02);
  DownCrossings swing(0.02, kDt);
  for (int k = 1; k <= 20000; ++k) {
    world.step(kDt);
    body.update_kinematics();
    swing.add(k, body.bullet().getJointPos(j));
  }
  ASSERT_GE(swing.count(), 3);
  const double period = swing.period();
  const double expected = 2.0 * M_PI * std::sqrt((i_pivot + armature) / (rod.m * kG * rod.l / 2));
  EXPECT_NEAR(period, expected, 2e-3 * expected);
  EXPECT_THROW(body.add_armature(j, -1.0), ModelError);
}

// A rod on a free pivot (no gravity) with a JointDamper on its joint, stepped at dt.
struct DampedRod {
  World world{WorldParams{0.0, 1.0, 10, false}};  // no gravity: the damper alone
  MultiBody body;
  int j;
  JointDamper* damper;
  double dt;
  // a collider on the rod: Bullet solves a multibody's constraints in the islands its
  // colliders make (nothing to collide with: no ground)
  static std::string urdf(const Rod& r) {
    const Eigen::Vector3d small(1e-4, 1e-4, 1e-4);
    std::ostringstream box;
    box << "<collision><origin xyz='0 0 " << -r.l / 2 << "'/><geometry><box size='0.02 0.02 " << r.l
        << "'/></geometry></collision>";
    return "<robot name='pendulum'>" + link_xml("anchor", 1.0, {0, 0, 0}, small) +
           link_xml("upper", r.m, {0, 0, -r.l / 2}, {r.i_cm(), r.i_cm(), 1e-4}, box.str()) +
           joint_xml("shoulder", "anchor", "upper", {0, 0, 2.0}) + "</robot>";
  }
  explicit DampedRod(const Rod& r, double step_s = kDt)
      : body(world, urdf(r), "pendulum", BuildOptions{true}),
        j(body.joint("shoulder")),
        damper(
            static_cast<JointDamper*>(world.own(std::make_unique<JointDamper>(&body.bullet(), j)))),
        dt(step_s) {}
  double position() const { return body.bullet().getJointPos(j); }
  double velocity() const { return body.bullet().getJointVel(j); }
  void step() {
    world.step(dt);
    body.update_kinematics();
  }
};

// The muscles' damping as a soft row of Bullet's solver (JointDamper): on a free joint of inertia
// I it is backward Euler, v' = (v + b dt v_ref / I) / (1 + b dt / I), at any b dt / I, where the
// explicit torque b (v_ref - v) from the step's start overshoots once b dt / I passes 1 and grows
// past 2. Small b dt / I gives the exponential decay; the bounds cap its torque.
TEST(Physics, ImplicitJointDamperIsBackwardEulerWhereExplicitDampingBlowsUp) {
  const Rod rod{2.0, 0.8};
  const double inertia = rod.m * rod.l * rod.l / 3.0;  // about the pivot
  const double big = 10.0 * inertia / kDt;             // b dt / I = 10
  {
    DampedRod p(rod);
    p.body.bullet().setJointVel(p.j, 1.0);
    p.damper->set(big, 0.0, -1e9, 1e9);
    double v = 1.0;
    for (int k = 0; k < 5; ++k) {
      p.step();
      v /= 11.0;
      EXPECT_NEAR(p.velocity(), v, 1e-5 * v) << "step " << k;  // to the solver's tolerance
    }
    EXPECT_NEAR(p.damper->torque_nm(), -big * p.velocity(), 1e-6 * big * v)
        << "the torque of the last step, b (v_ref - v) at its end";
  }
  {  // the same damping explicit: v' = v (1 - b dt / I) = -9 v
    DampedRod p(rod);
    p.body.bullet().setJointVel(p.j, 1.0);
    for (int k = 0; k < 3; ++k) {
      p.body.bullet().addJointTorque(p.j, -big * p.velocity());
      p.step();
    }
    EXPECT_NEAR(p.velocity(), -729.0, 1e-3 * 729.0) << "explicit: grows 9 times a step";
  }
  {  // light damping (b dt / I = 1e-3): exp(-b t / I) over 1 s, toward v_ref
    const double b = 1e-3 * inertia / kDt;
    DampedRod p(rod);
    p.damper->set(b, 0.5, -1e9, 1e9);
    for (int k = 0; k < 2000; ++k) p.step();
    const double expected = 0.5 * (1.0 - std::exp(-b * 1.0 / inertia));
    EXPECT_NEAR(p.velocity(), expected, 2e-3 * expected);
  }
  {  // bounded: the torque stops at its bound, the velocity falls as tau_max dt / I a step
    DampedRod p(rod);
    p.body.bullet().setJointVel(p.j, 1.0);
    const double tau_max = 5.0;
    p.damper->set(big, 0.0, -tau_max, 2.0 * tau_max);
    p.step();
    EXPECT_NEAR(p.damper->torque_nm(), -tau_max, 1e-9);
    EXPECT_NEAR(p.velocity(), 1.0 - tau_max * kDt / inertia, 1e-7);
    // bounds that do not hold 0 (what the strength leaves when the rest of a muscle's torque is
    // beyond it): the row applies at least the lower bound, at the damped velocity itself
    p.body.bullet().setJointVel(p.j, 0.0);
    p.damper->set(big, 0.0, 1.0, 2.0);
    p.step();
    EXPECT_NEAR(p.damper->torque_nm(), 1.0, 1e-9);
    EXPECT_NEAR(p.velocity(), 1.0 * kDt / inertia, 1e-9);
    p.body.bullet().setJointVel(p.j, 1.0 - tau_max * kDt / inertia);
    p.damper->set(0.0, 0.0, -tau_max, tau_max);  // b = 0: no row, no torque
    p.step();
    EXPECT_EQ(p.damper->torque_nm(), 0.0);
    EXPECT_NEAR(p.velocity(), 1.0 - tau_max * kDt / inertia, 1e-7);
  }
}

// With b infinite the row is hard: Coulomb friction as the actuators have it with
// physics.actuator_coulomb: implicit. Below its bound a torque leaves the joint at rest, exactly
// and at any step, where the explicit -mu tanh(v / 0.01) creeps at the speed whose friction
// equals the torque; above it the joint accelerates at (tau - mu) / I; coasting, it stops in
// I v0 / mu and stays stopped. The same at 2 and 8 kHz.
TEST(Physics, AHardJointRowIsCoulombFrictionThatSticksAndSlipsAtAnyStep) {
  const Rod rod{2.0, 0.8};
  const double inertia = rod.m * rod.l * rod.l / 3.0;  // about the pivot
  const double mu = 2.0;
  const double inf = std::numeric_limits<double>::infinity();
  for (const double dt : {kDt, kDt / 4.0}) {
    SCOPED_TRACE(testing::Message() << "dt " << dt);
    const int one_second = static_cast<int>(std::lround(1.0 / dt));
    {  // sticks under 0.8 mu
      DampedRod p(rod, dt);
      for (int k = 0; k < one_second; ++k) {
        p.damper->set(inf, 0.0, -mu, mu);
        p.body.bullet().addJointTorque(p.j, 0.8 * mu);
        p.step();
      }
      EXPECT_NEAR(p.velocity(), 0.0, 1e-9);
      EXPECT_NEAR(p.position(), 0.0, 1e-9);
      EXPECT_NEAR(p.damper->torque_nm(), -0.8 * mu, 1e-9) << "the friction balances the torque";
    }
    {  // the explicit friction under the same torque creeps at 0.01 atanh(0.8) = 0.011 rad/s
      DampedRod p(rod, dt);
      for (int k = 0; k < one_second; ++k) {
        p.body.bullet().addJointTorque(p.j, 0.8 * mu - mu * std::tanh(p.velocity() / 0.01));
        p.step();
      }
      EXPECT_NEAR(p.velocity(), 0.01 * std::atanh(0.8), 1e-4);
      EXPECT_GT(p.position(), 0.009) << "creeps about 0.01 rad in a second";
    }
    {  // slips under 2 mu: (2 mu - mu) / I
      DampedRod p(rod, dt);
      for (int k = 0; k < one_second; ++k) {
        p.damper->set(inf, 0.0, -mu, mu);
        p.body.bullet().addJointTorque(p.j, 2.0 * mu);
        p.step();
      }
      EXPECT_NEAR(p.velocity(), mu / inertia, 1e-6 * mu / inertia);
      EXPECT_NEAR(p.damper->torque_nm(), -mu, 1e-9);
    }
    {  // coasts from 1 rad/s to rest in I / mu, over I / (2 mu) rad, and stays there
      DampedRod p(rod, dt);
      p.body.bullet().setJointVel(p.j, 1.0);
      int stopped_at = -1;
      for (int k = 0; k < one_second; ++k) {
        p.damper->set(inf, 0.0, -mu, mu);
        p.step();
        if (stopped_at < 0 && std::abs(p.velocity()) < 1e-12) stopped_at = k + 1;
        if (stopped_at >= 0) {
          ASSERT_NEAR(p.velocity(), 0.0, 1e-12) << "at rest, step " << k;
        }
      }
      const double t_stop = inertia / mu;
      ASSERT_LT(t_stop, 1.0);
      EXPECT_NEAR(stopped_at * dt, t_stop, dt + 1e-12);
      EXPECT_NEAR(p.position(), inertia / (2.0 * mu), 1.0 * dt)
          << "the distance of uniform braking";
    }
  }
}

// URDF joint limits, when asked for, are end stops: a double pendulum kicked beyond its limits'
// mirror images stays within the range (to a few milliradians of constraint softness), without
// collision geometry of its own (the exo's URDF has none) and on the elbow too, whose parent is a
// link: Bullet's own limit is solved only where its joint's link or parent has a collider.
TEST(Physics, JointLimitsFromTheUrdfStopTheJoint) {
  const Rod rod{2.0, 0.8};
  std::string urdf = double_pendulum_urdf(rod, rod);
  // both joints revolute and limited
  const std::string from = "type='continuous'";
  const std::string axis = "<axis xyz='0 1 0'/>";
  const std::string limited = axis + "<limit lower='-0.3' upper='0.3' effort='10' velocity='10'/>";
  for (size_t at = urdf.find(from); at != std::string::npos; at = urdf.find(from, at))
    urdf.replace(at, from.size(), "type='revolute'");
  for (size_t at = urdf.find(axis); at != std::string::npos;
       at = urdf.find(axis, at + limited.size()))
    urdf.replace(at, axis.size(), limited);
  ASSERT_EQ(urdf.find("<collision"), std::string::npos);
  ASSERT_EQ(urdf.find(from), std::string::npos);
  ASSERT_NE(urdf.find("<limit", urdf.find("name='elbow'")), std::string::npos);
  for (const bool limits : {false, true}) {
    World world(WorldParams{kG, 1.0, 10, false});
    BuildOptions o{true};
    o.joint_limits = limits;
    o.collides = false;
    MultiBody body(world, urdf, "limited pendulum", o);
    const int shoulder = body.joint("shoulder");
    const int elbow = body.joint("elbow");
    body.set_joint_position(shoulder, -0.28);  // swings through 0 to +0.28 and beyond with a kick
    body.bullet().setJointVel(shoulder, 1.0);
    body.set_joint_position(elbow, -0.28);
    body.bullet().setJointVel(elbow, 2.0);
    double shoulder_max = -1.0, elbow_max = -1.0;
    for (int k = 0; k < 4000; ++k) {
      world.step(kDt);
      body.update_kinematics();
      shoulder_max = std::max(shoulder_max, body.bullet().getJointPos(shoulder));
      elbow_max = std::max(elbow_max, body.bullet().getJointPos(elbow));
    }
    if (limits) {
      EXPECT_LT(shoulder_max, 0.3 + 0.01);
      EXPECT_LT(elbow_max, 0.3 + 0.01);
    } else {  // the same swing without the stops goes well past them
      EXPECT_GT(shoulder_max, 0.35);
      EXPECT_GT(elbow_max, 0.35);
    }
  }
}

// The builder's frames under a rotated and shifted root: every link pose and the CoM move with the
// root, and a yaw of the base (about gravity) leaves the swing unchanged.
TEST(Physics, RotatedBaseMovesEveryFrameAndKeepsTheDynamics) {
  const Rod a{2.0, 0.8}, b{1.0, 0.6};
  const Eigen::Isometry3d root = Eigen::Translation3d(0.3, -0.2, 0.5) *
                                 Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX());
  World w0(WorldParams{kG, 1.0, 10, false});
  World w1(WorldParams{kG, 1.0, 10, false});
  MultiBody p0(w0, double_pendulum_urdf(a, b), "straight", BuildOptions{true});
  MultiBody p1(w1, double_pendulum_urdf(a, b), "rotated", BuildOptions{true});
  p0.set_root_pose(Eigen::Isometry3d::Identity());
  p1.set_root_pose(root);
  for (MultiBody* p : {&p0, &p1}) {
    p->set_joint_position(p->joint("shoulder"), 0.4);
    p->set_joint_position(p->joint("elbow"), -0.3);
  }
  for (const char* name : {"anchor", "upper", "lower"}) {
    const int l = p0.link(name);
    EXPECT_LT((p1.link_pose(l).matrix() - (root * p0.link_pose(l)).matrix()).norm(), 1e-9) << name;
  }
  EXPECT_LT((p1.com() - root * p0.com()).norm(), 1e-9);
  // yaw only (about gravity): the same motion
  const Eigen::Isometry3d yaw =
      Eigen::Translation3d(0.3, -0.2, 0.0) * Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ());
  p1.set_root_pose(yaw);
  p1.set_joint_position(p1.joint("shoulder"), 0.4);
  p1.set_joint_position(p1.joint("elbow"), -0.3);
  for (int k = 0; k < 2000; ++k) {
    w0.step(kDt);
    w1.step(kDt);
    p0.update_kinematics();
    p1.update_kinematics();
  }
  for (const char* j : {"shoulder", "elbow"}) {
    EXPECT_NEAR(p1.bullet().getJointPos(p1.joint(j)), p0.bullet().getJointPos(p0.joint(j)), 1e-6)
        << j;
  }
}

TEST(Physics, DoublePendulumMatchesRk4) {
  World world(WorldParams{kG, 1.0, 10, false});
  const Rod a{2.0, 0.6}, b{1.0, 0.5};
  MultiBody body(world, double_pendulum_urdf(a, b), "double pendulum", BuildOptions{true});
  const int j1 = body.joint("shoulder"), j2 = body.joint("elbow");
  const State2 s0{0.4, 0.0, 0.0, 0.0};
  body.bullet().setJointPos(j1, s0.q1);
  body.bullet().setJointPos(j2, s0.q2 - s0.q1);  // Bullet's elbow angle is relative
  body.update_kinematics();
  const double e0 = energy(s0, a, b);
  double max_err = 0.0, max_de = 0.0;
  State2 ref = s0;
  for (int k = 1; k <= 4000; ++k) {  // 2 s
    world.step(kDt);
    body.update_kinematics();
    ref = rk4(ref, a, b, kDt, 5);
    const double q1 = body.bullet().getJointPos(j1);
    const double q2 = q1 + body.bullet().getJointPos(j2);
    const double w1 = body.bullet().getJointVel(j1);
    const double w2 = w1 + body.bullet().getJointVel(j2);
    max_err = std::max({max_err, std::abs(q1 - ref.q1), std::abs(q2 - ref.q2)});
    max_de = std::max(max_de, std::abs(energy(State2{q1, q2, w1, w2}, a, b) - e0));
  }
  EXPECT_LT(max_err, 5e-3) << "angles within 5 mrad over 2 s";
  EXPECT_LT(max_de, 2e-3 * std::abs(e0)) << "energy within 0.2 %";
}

std::string box_urdf(double mass, double half) {
  const double i = mass * (2 * half) * (2 * half) / 6.0;
  std::ostringstream col;
  col << "<collision><geometry><box size='" << 2 * half << " " << 2 * half << " " << 2 * half
      << "'/></geometry></collision>";
  return "<robot name='box'>" + link_xml("box", mass, {0, 0, 0}, {i, i, i}, col.str()) + "</robot>";
}

TEST(Physics, FreeFallMatchesTheClosedForm) {
  World world(WorldParams{kG, 1.0, 10, false});
  MultiBody box(world, box_urdf(3.0, 0.1), "box");
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(0, 0, 10.0);
  box.set_root_pose(pose);
  box.bullet().setBaseVel(btVector3(1.0, 0.0, 2.0));
  const int n = 2000;  // 1 s
  for (int k = 0; k < n; ++k) world.step(kDt);
  box.update_kinematics();
  const double t = n * kDt;
  const Eigen::Vector3d p = box.link_com(-1);
  const Eigen::Vector3d v = box.com_velocity();
  // semi-implicit Euler is first order: the position error is g t dt / 2
  EXPECT_NEAR(p.z(), 10.0 + 2.0 * t - 0.5 * kG * t * t, 0.6 * kG * t * kDt);
  EXPECT_NEAR(p.x(), 1.0 * t, 1e-9);
  EXPECT_NEAR(v.z(), 2.0 - kG * t, 1e-9);
  EXPECT_NEAR(v.x(), 1.0, 1e-9);
}

TEST(Physics, SlidingBoxStopsWhereCoulombFrictionSays) {
  World world(WorldParams{kG, 1.0, 20, true, true});  // with static friction, as shipped
  const double mu = 0.5;
  BuildOptions o;
  o.friction = mu;  // combined with the ground's 1.0 by product
  MultiBody box(world, box_urdf(3.0, 0.1), "box", o);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(0, 0, 0.1);
  box.set_root_pose(pose);
  for (int k = 0; k < 400; ++k) world.step(kDt);  // settle
  box.update_kinematics();
  const double x0 = box.link_com(-1).x();
  const double v0 = 2.0;
  box.bullet().setBaseVel(btVector3(v0, 0, 0));
  double t_stop = -1;
  for (int k = 1; k <= 4000; ++k) {
    world.step(kDt);
    box.update_kinematics();
    if (t_stop < 0 && box.com_velocity().x() < 1e-3) t_stop = k * kDt;
  }
  const double d = box.link_com(-1).x() - x0;
  EXPECT_NEAR(d, v0 * v0 / (2 * mu * kG), 0.02 * v0 * v0 / (2 * mu * kG)) << "distance within 2 %";
  EXPECT_NEAR(t_stop, v0 / (mu * kG), 0.02 * v0 / (mu * kG)) << "stopping time within 2 %";
  EXPECT_NEAR(box.link_com(-1).z(), 0.1, 2e-3) << "resting on the ground";
}

// A sole on the floor resists turning only through its corners' friction: up to mu N r with the
// corners at r from the centre (the load shared evenly), no more (the shipped spinning friction
// of 1.027 m per point before 2026-12-18 held it against four times that, a foot that could not
// turn).
TEST(Physics, SoleTurnsWhenTheYawTorqueExceedsItsCornersFriction) {
  const double mu = 0.9, mass = 70.0, half_l = 0.13, half_w = 0.05, half_h = 0.03;
  const double r = std::hypot(half_l, half_w);
  const double tau_max = mu * mass * kG * r;
  auto yaw_rate_after = [&](double tau) {
    World world(WorldParams{kG, 1.0, 10, true, true});  // with static friction, as shipped
    BuildOptions o;
    o.friction = mu;
    const double ix = mass * (4 * half_w * half_w + 4 * half_h * half_h) / 12.0;
    const double iy = mass * (4 * half_l * half_l + 4 * half_h * half_h) / 12.0;
    const double iz = mass * (4 * half_l * half_l + 4 * half_w * half_w) / 12.0;
    std::ostringstream col;
    col << "<collision><geometry><box size='" << 2 * half_l << " " << 2 * half_w << " "
        << 2 * half_h << "'/></geometry></collision>";
    MultiBody sole(world,
                   "<robot name='sole'>" +
                       link_xml("sole", mass, {0, 0, 0}, {ix, iy, iz}, col.str()) + "</robot>",
                   "sole", o);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() = Eigen::Vector3d(0, 0, half_h);
    sole.set_root_pose(pose);
    for (int k = 0; k < 400; ++k) world.step(kDt);  // settle
    for (int k = 0; k < 1000; ++k) {                // 0.5 s of the torque
      sole.update_kinematics();
      sole.apply_wrench(-1, sole.link_com(-1), Eigen::Vector3d::Zero(), {0, 0, tau});
      world.step(kDt);
    }
    sole.update_kinematics();
    Eigen::Vector3d omega, v;
    sole.link_velocity(-1, omega, v);
    return omega.z();
  };
  EXPECT_LT(std::abs(yaw_rate_after(0.8 * tau_max)), 1e-3) << "holds below mu N r";
  // above it the rest of the torque spins it up: 0.25 mu N r on I_z = 0.45 kg m^2 for 0.5 s
  EXPECT_GT(yaw_rate_after(1.25 * tau_max), 5.0) << "turns above mu N r";
}

TEST(Physics, LinkVelocitiesMatchFiniteDifferences) {
  World world(WorldParams{kG, 1.0, 10, false});
  const Rod a{2.0, 0.6}, b{1.0, 0.5};
  MultiBody body(world, double_pendulum_urdf(a, b), "double pendulum", BuildOptions{true});
  body.bullet().setJointPos(body.joint("shoulder"), 0.7);
  body.update_kinematics();
  for (int k = 0; k < 300; ++k) world.step(kDt);
  body.update_kinematics();
  const int lower = body.link("lower");
  const Eigen::Vector3d tip_local(0.0, 0.0, -0.5);
  const Eigen::Vector3d p0 = body.link_pose(lower) * tip_local;
  const Eigen::Vector3d v0 = body.point_velocity(lower, p0);
  world.step(kDt);
  body.update_kinematics();
  const Eigen::Vector3d p1 = body.link_pose(lower) * tip_local;
  const Eigen::Vector3d v1 = body.point_velocity(lower, p1);
  // semi-implicit Euler moves the coordinates with the new velocity: compare with v1; the rest is
  // the curvature of the tip's path within one step
  EXPECT_LT(((p1 - p0) / kDt - v1).norm(), 2e-3 * v1.norm());
  EXPECT_GT(((p1 - p0) / kDt - v0).norm(), ((p1 - p0) / kDt - v1).norm());
  EXPECT_GT(v0.norm(), 0.5);
}

TEST(Physics, BadUrdfGivesAClearError) {
  World world;
  EXPECT_THROW(MultiBody(world, "<robot name='x'><link name='a'/>", "bad.urdf"), ModelError);
  try {
    const MultiBody body(world, "<robot name='x'><link name='a'/></robot>", "nomass.urdf");
    FAIL() << body.total_mass();
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("nomass.urdf: link 'a': no <inertial>"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace exo::sim
