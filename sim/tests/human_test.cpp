// The virtual human, version 2: its geometry and statics (unit tests), and the tests T1-T5 of
// HUMAN_MODEL.md on the whole simulated body (T6: human_stepping_test.cpp). Each T test also runs
// with the part it pins switched off (HumanParams::ablation) and checks that it then fails.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "exo/sim/human/human.hpp"
#include "exo/sim/human/stepping.hpp"
#include "exo/sim/human/support.hpp"
#include "exo/sim/simulator.hpp"
#include "human_whole_body.hpp"

namespace exo::sim {
namespace {

using human::Phase;
using human::Sole;
using human::SupportPolygon;

constexpr double kDeg = M_PI / 180.0;

// --- geometry and statics ------------------------------------------------------------------------

TEST(HumanSupport, HullOfTwoSolesHoldsBothAndProjectsOntoItsEdge) {
  Sole a, b;
  a.centre = {0.0, 0.09};
  b.centre = {0.3, -0.09};
  a.half = b.half = {0.12, 0.045};
  const std::array<Sole, 2> soles{a, b};
  const SupportPolygon p = SupportPolygon::of(soles.data(), 2, 0.0);
  EXPECT_TRUE(p.contains(a.centre));
  EXPECT_TRUE(p.contains(b.centre));
  EXPECT_TRUE(p.contains({0.15, 0.0}));   // between the feet
  EXPECT_FALSE(p.contains({0.15, 0.2}));  // beside them
  // a sole alone: its own rectangle, of its own area
  const SupportPolygon one = SupportPolygon::of(&a, 1, 0.0);
  EXPECT_NEAR(one.area(), 0.24 * 0.09, 1e-12);
  EXPECT_NEAR(one.signed_distance({0.0, 0.09}), -0.045, 1e-12);
  const Eigen::Vector2d q = one.project({0.5, 0.09});
  EXPECT_NEAR(q.x(), 0.12, 1e-12);
  EXPECT_NEAR(one.signed_distance({0.5, 0.09}), 0.38, 1e-12);
  // shrunk by 1 cm: 1 cm less on every side
  const SupportPolygon in = SupportPolygon::of(&a, 1, 0.01);
  EXPECT_NEAR(in.area(), 0.22 * 0.07, 1e-12);
}

TEST(HumanSupport, AYawedSoleContainsWhatLiesAlongItsHeading) {
  Sole s;
  s.yaw_rad = 90 * kDeg;
  s.half = {0.12, 0.045};
  EXPECT_TRUE(s.contains({0.0, 0.11}));
  EXPECT_FALSE(s.contains({0.11, 0.0}));
  EXPECT_NEAR(s.project({0.0, 0.5}).y(), 0.12, 1e-12);
}

TEST(HumanDistribute, SplitsTheLoadByPlaceAlongTheLineAndKeepsTheNetCop) {
  Sole a, b;
  a.centre = {0.0, 0.09};
  b.centre = {0.3, -0.09};
  a.half = b.half = {0.12, 0.045};
  const std::array<Sole, 2> soles{a, b};
  const std::array<Eigen::Vector2d, 2> anchors{a.centre, b.centre};
  std::array<human::FootShare, 2> out{};
  // the middle: half each, the net CoP where asked
  Eigen::Vector2d net = human::distribute(soles, anchors, {0.15, 0.0}, {1.0, 1.0}, out);
  EXPECT_NEAR(out[0].share, 0.5, 1e-12);
  EXPECT_NEAR((net - Eigen::Vector2d(0.15, 0.0)).norm(), 0.0, 1e-12);
  // 2 cm across the line: both feet's CoPs move 2 cm across it (the ankle mechanism)
  const Eigen::Vector2d u = (b.centre - a.centre).normalized(), n(-u.y(), u.x());
  net = human::distribute(soles, anchors, Eigen::Vector2d(0.15, 0.0) + 0.02 * n, {1.0, 1.0}, out);
  EXPECT_NEAR((out[0].cop - a.centre).dot(n), 0.02, 1e-12);
  EXPECT_NEAR((out[1].cop - b.centre).dot(n), 0.02, 1e-12);
  // a quarter of the way: three quarters on the first foot (the load/unload mechanism)
  net = human::distribute(soles, anchors, a.centre + 0.25 * (b.centre - a.centre), {1.0, 1.0}, out);
  EXPECT_NEAR(out[0].share, 0.75, 1e-12);
  // beyond the second foot's centre: all on it, its CoP toward its edge, inside its sole
  net = human::distribute(soles, anchors, b.centre + 0.05 * u, {1.0, 1.0}, out);
  EXPECT_NEAR(out[1].share, 1.0, 1e-12);
  EXPECT_TRUE(b.contains(out[1].cop));
  EXPECT_NEAR((net - (b.centre + 0.05 * u)).norm(), 0.0, 1e-12);
  // a cap on the first foot's share (it is being unloaded): the rest of the target goes to the
  // other foot's CoP, held in its sole
  net = human::distribute(soles, anchors, {0.15, 0.0}, {0.2, 1.0}, out);
  EXPECT_NEAR(out[0].share, 0.2, 1e-12);
  EXPECT_TRUE(b.contains(out[1].cop));
}

TEST(HumanStatics, LegTorquesBalanceTheFootForceAboutEveryJoint) {
  // a straight vertical leg under a hip at the origin: an upward 700 N at a CoP 5 cm ahead of the
  // ankle needs no hip or knee torque about x and pitch torques of -F x about the flexion axes
  human::LegFrames leg;
  const Eigen::Vector3d ex = Eigen::Vector3d::UnitX(), ey = Eigen::Vector3d::UnitY();
  leg.axis = {ex, -ey, Eigen::Vector3d::UnitZ(), ey, -ey, -ex};
  leg.origin = {Eigen::Vector3d::Zero(),     Eigen::Vector3d::Zero(),
                Eigen::Vector3d::Zero(),     Eigen::Vector3d(0, 0, -0.4),
                Eigen::Vector3d(0, 0, -0.8), Eigen::Vector3d(0, 0, -0.8)};
  leg.segment_com = {Eigen::Vector3d(0, 0, -0.2), Eigen::Vector3d(0, 0, -0.6),
                     Eigen::Vector3d(0.05, 0, -0.85)};
  leg.segment_mass_kg = {0.0, 0.0, 0.0};
  std::array<double, human::kLegJoints> tau{};
  human::leg_torques(leg, {0, 0, 700}, {0.05, 0, -0.87}, 0.0, tau);
  EXPECT_NEAR(tau[0], 0.0, 1e-9);
  // the ground pushes the foot up ahead of every joint: the leg must hold a moment of
  // 700 N x 0.05 m about +y at each flexion joint (signs by each axis)
  EXPECT_NEAR(tau[1], -700 * 0.05, 1e-9);  // axis -y
  EXPECT_NEAR(tau[3], 700 * 0.05, 1e-9);   // axis +y
  EXPECT_NEAR(tau[4], -700 * 0.05, 1e-9);  // axis -y
  // gravity alone (a swing leg): the foot's weight ahead of the ankle is held up by it
  leg.segment_mass_kg = {0.0, 0.0, 1.0};
  human::leg_torques(leg, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0, tau);
  EXPECT_NEAR(tau[4], 9.81 * 0.05, 1e-9);
}

// --- the whole body
// --------------------------------------------------------------------------------

using test::fell;
using test::run;
using test::Sample;
using test::shipped;

/// A stance of parallel feet: the lead foot length/2 ahead, width apart (sole centres).
Stance stance(double length_m, double width_m) {
  Stance s;
  s.given = true;
  s.left_m = {0.5 * length_m, 0.5 * width_m};
  s.right_m = {-0.5 * length_m, -0.5 * width_m};
  return s;
}

struct NamedStance {
  const char* name;
  Stance stance;
  double push_n;  ///< the T1 push across the foot line
};

/// The Y1 stances: side by side, staggered after a step (0.3-0.6 x 0.15-0.25 m), tandem, 45
/// degrees.
std::vector<NamedStance> y1_stances() {
  return {{"side by side", stance(0.0, 0.18), 100.0},
          {"staggered 0.30 x 0.15", stance(0.30, 0.15), 100.0},
          {"staggered 0.45 x 0.20", stance(0.45, 0.20), 100.0},
          {"staggered 0.60 x 0.25", stance(0.60, 0.25), 100.0},
          {"tandem", stance(0.26, 0.0), 50.0},
          {"45 degrees", stance(0.3 * std::sin(45 * kDeg), 0.3 * std::cos(45 * kDeg)), 100.0}};
}

/// The unit vector across the line between the feet (left to right, turned +90 degrees).
Eigen::Vector2d across(const Stance& s) {
  const Eigen::Vector2d u = (s.right_m - s.left_m).normalized();
  return {-u.y(), u.x()};
}

/// The response to a push along a direction: its peak, the decay rate of its envelope (1 / the
/// time from the peak until it stays below peak / e) and the half-cycles beyond 10 % of the peak.
struct Response {
  bool fell = false;
  bool stepped = false;
  double peak_m = 0.0;
  double decay_per_s = 0.0;
  int half_cycles = 0;
};

Response response(const std::vector<Sample>& r, const Eigen::Vector2d& dir, double from_s,
                  bool has_fallen) {
  Response out;
  out.fell = has_fallen;
  for (const Sample& s : r) out.stepped = out.stepped || s.phase != 0;
  if (out.fell) return out;
  const double final_x = r.back().com.dot(dir);
  std::size_t ipk = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (r[i].t < from_s) continue;
    const double e = std::abs(r[i].com.dot(dir) - final_x);
    if (e > out.peak_m) {
      out.peak_m = e;
      ipk = i;
    }
  }
  std::size_t settle = r.size() - 1;
  for (std::size_t i = r.size(); i-- > ipk;) {
    if (std::abs(r[i].com.dot(dir) - final_x) > out.peak_m / M_E) {
      settle = i + 1;
      break;
    }
  }
  out.decay_per_s = 1.0 / std::max(r[std::min(settle, r.size() - 1)].t - r[ipk].t, 1e-3);
  int sign = 0;
  for (std::size_t i = ipk; i < r.size(); ++i) {
    const double e = r[i].com.dot(dir) - final_x;
    if (std::abs(e) < 0.1 * out.peak_m) continue;
    const int sg = e > 0 ? 1 : -1;
    if (sign != 0 && sg != sign) ++out.half_cycles;
    sign = sg;
  }
  return out;
}

/// T1: a push across the foot line at t = 2 s, 5 s more; stepping off (T1 pins the balance
/// layer's own decay: in tandem, where the support is 7 cm wide, a 50 N push makes the person step)
Response push_across(SimParams p, const Stance& st, double force_n, double sign) {
  p.stance = st;
  p.human.stepping = false;
  Simulator sim(p);
  const Eigen::Vector2d n = sign * across(st);
  sim.add_push(test::push_at(2.0, force_n, std::atan2(n.y(), n.x()) / kDeg));
  const double duration = 7.0;
  const auto r = run(sim, duration);
  return response(r, n, 2.0, fell(r, duration));
}

bool t1_holds(const Response& r) {
  return !r.fell && !r.stepped && r.decay_per_s > 0.5 && r.half_cycles <= 4;
}

TEST(HumanT1, PushesAcrossTheFootLineDecayInEveryStance) {
  for (const NamedStance& s : y1_stances()) {
    for (double sign : {1.0, -1.0}) {
      const Response r = push_across(shipped(), s.stance, s.push_n, sign);
      EXPECT_TRUE(t1_holds(r)) << s.name << " sign " << sign << ": fell " << r.fell << " stepped "
                               << r.stepped << " peak " << r.peak_m << " m, decay " << r.decay_per_s
                               << " 1/s, " << r.half_cycles << " half-cycles";
    }
  }
}

TEST(HumanT1, HoldsOverTheRangeOfDelaysAndGains) {
  const Stance st = stance(0.45, 0.20);
  for (double delay : {0.08, 0.12, 0.15}) {
    for (double gain : {1.2, 1.6, 2.0}) {
      SimParams p = shipped();
      p.human.cns_delay_s = delay;
      p.human.dcm_gain_across = gain;
      const Response r = push_across(p, st, 100.0, 1.0);
      EXPECT_TRUE(t1_holds(r)) << "cns delay " << delay << " s, K_n " << gain << ": fell " << r.fell
                               << " stepped " << r.stepped << " decay " << r.decay_per_s << " 1/s, "
                               << r.half_cycles << " half-cycles";
    }
  }
}

TEST(HumanT1, PushesDecayWearingTheExoskeleton) {
  SimParams p = shipped();
  p.with_exo = true;  // its actuators unpowered: zero torque commanded, friction and inertia left
  for (const Stance& st : {stance(0.0, 0.18), stance(0.45, 0.20)}) {
    for (double sign : {1.0, -1.0}) {
      const Response r = push_across(p, st, 100.0, sign);
      EXPECT_TRUE(t1_holds(r)) << "stance length " << 2 * st.left_m.x() << " sign " << sign
                               << ": decay " << r.decay_per_s << " 1/s, " << r.half_cycles;
    }
  }
}

TEST(HumanT1, FailsWhenTheDelayedGainIsTooHigh) {
  // the risk T1 pins: a delayed CoP gain too high for the delay oscillates (HUMAN_MODEL.md B2:
  // K_n >= 2.4 at 150 ms is unstable without the internal model)
  SimParams p = shipped();
  p.human.predict_over_delay = false;
  p.human.cns_delay_s = 0.15;
  p.human.dcm_gain_across = 3.0;
  const Response r = push_across(p, stance(0.45, 0.20), 100.0, 1.0);
  EXPECT_FALSE(t1_holds(r)) << "decay " << r.decay_per_s << " 1/s, " << r.half_cycles;
}

// T2: quiet stance for 60 s: the CoM drifts less than 1 cm per minute and each foot carries more
// than 15 % of the weight.
struct QuietStance {
  double drift_m_per_min = 0.0;
  double least_share = 1.0;
  double feet_moved_m = 0.0;  ///< the farther a sole centre moved from where it stood at t = 0
  bool fell = false;
};

QuietStance quiet(SimParams p, const Stance& st, double duration_s = 61.0) {
  p.stance = st;
  Simulator sim(p);
  const auto r = run(sim, duration_s);
  QuietStance q;
  q.fell = fell(r, duration_s);
  if (q.fell) return q;
  // the mean CoM over the first and the last 5 s
  Eigen::Vector2d first = Eigen::Vector2d::Zero(), last = Eigen::Vector2d::Zero();
  int nf = 0, nl = 0;
  for (const Sample& s : r) {
    if (s.t <= 5.0) first += s.com, ++nf;
    if (s.t >= duration_s - 5.0) last += s.com, ++nl;
    const double total = s.load[0] + s.load[1];
    if (total > 1.0)
      q.least_share = std::min({q.least_share, s.load[0] / total, s.load[1] / total});
  }
  q.drift_m_per_min = (last / nl - first / nf).norm() / ((duration_s - 5.0) / 60.0);
  for (int f = 0; f < 2; ++f)
    q.feet_moved_m = std::max(q.feet_moved_m, (r.back().foot[f] - r.front().foot[f]).norm());
  return q;
}

TEST(HumanT2, StandsAMinuteInEveryStanceWithoutDriftOnBothFeet) {
  for (const NamedStance& s : y1_stances()) {
    const QuietStance q = quiet(shipped(), s.stance);
    EXPECT_FALSE(q.fell) << s.name;
    EXPECT_LT(q.drift_m_per_min, 0.01) << s.name;
    EXPECT_GT(q.least_share, 0.15) << s.name;
    EXPECT_LT(q.feet_moved_m, 0.5e-3) << s.name << ": planted feet stay where they stand";
  }
}

// Static friction: without Bullet's friction anchors the iterative solver leaves a little slip in
// every step and the planted feet creep (measured 2026-12-25 at 2 kHz: 2-5 mm a minute, 5.1 mm in
// this stance; 4-9 mm at 1 kHz), a person standing on ice.
TEST(HumanT2, FeetCreepWithoutStaticFriction) {
  SimParams p = shipped();
  p.friction_anchors = false;
  const QuietStance q = quiet(p, stance(0.60, 0.25));
  ASSERT_FALSE(q.fell);
  EXPECT_GT(q.feet_moved_m, 2e-3);
}

TEST(HumanT2, DriftsWithoutTheCnsGainAcrossTheFootLine) {
  // version 1's gap (HUMAN_MODEL.md A1): the ankles alone are weaker than gravity across the line
  SimParams p = shipped();
  p.human.ablation.cns_across_gain = false;
  for (const Stance& st : {stance(0.30, 0.15), stance(0.26, 0.0)}) {
    const QuietStance q = quiet(p, st, 31.0);
    EXPECT_TRUE(q.fell || q.drift_m_per_min >= 0.01 || q.least_share <= 0.15)
        << q.drift_m_per_min << " m/min, " << q.least_share;
  }
}

TEST(HumanT2, StandsAMinuteWearingTheExoskeleton) {
  for (const Stance& st : {stance(0.0, 0.18), stance(0.45, 0.20)}) {
    SimParams p = shipped();
    p.with_exo = true;
    const QuietStance q = quiet(p, st);
    EXPECT_FALSE(q.fell);
    EXPECT_LT(q.drift_m_per_min, 0.01);
    EXPECT_GT(q.least_share, 0.15);
    EXPECT_LT(q.feet_moved_m, 0.5e-3);
  }
}

// T3: with the feedback gains at zero, the -J^T w + g(q) feedforward alone reproduces the settled
// muscle torques (the posture springs then carry almost nothing), and the statics agree with the
// ground wrench the physics measured.
struct Settled {
  std::array<double, kHumanJoints> muscle{}, active{}, statics{};
  double knee_rad = 0.0;
  bool fell = false;
};

/// zero_gains: no DCM, trunk or reflex feedback (a side-by-side stance stands on its intrinsic
/// stiffness alone; a staggered one needs the CNS across its foot line, A1)
Settled settle(SimParams p, const Stance& st, bool zero_gains, bool leg_gravity = true) {
  p.stance = st;
  p.human.sway_cmp_ap_m = p.human.sway_cmp_ml_m = 0.0;
  if (zero_gains) {
    p.human.dcm_gain_across = p.human.dcm_gain_along = 0.0;
    p.human.trunk_kp_nm_per_rad = p.human.trunk_kd_nm_s_per_rad = 0.0;
    for (auto& j : p.human.joints) j.k_reflex = j.b_reflex = 0.0;
  }
  Simulator sim(p);
  Settled out;
  int n = 0;
  const auto r = run(sim, 3.0, [&](Simulator& s, double t) {
    if (t < 2.0) return;
    const human::Human& h = s.human();
    for (int leg = 0; leg < 2; ++leg) {
      human::LegFrames frames = h.leg_frames(leg);
      if (!leg_gravity) frames.segment_mass_kg.fill(0.0);
      Eigen::Vector3d force, cop;
      s.foot_ground_wrench(leg, force, cop);
      std::array<double, human::kLegJoints> tau{};
      human::leg_torques(frames, force, cop, 0.0, tau);
      for (int k = 0; k < human::kLegJoints; ++k) {
        out.statics[leg * 6 + k] += tau[k];
        out.muscle[leg * 6 + k] += h.muscle_torque_nm()[leg * 6 + k];
        out.active[leg * 6 + k] += h.active_torque_nm()[leg * 6 + k];
      }
    }
    out.knee_rad = s.human().references_rad()[human::kKnee];
    ++n;
  });
  out.fell = fell(r, 3.0) || n == 0;
  if (out.fell) return out;
  for (int i = 0; i < kHumanJoints; ++i) {
    out.statics[i] /= n;
    out.muscle[i] /= n;
    out.active[i] /= n;
  }
  return out;
}

/// The joints that carry the body (hip flexion, knee, ankle plantar/dorsiflexion, and hip
/// abduction in a wide stance) within 10 % (+ 1 N m) of the reference.
bool within(const std::array<double, kHumanJoints>& got,
            const std::array<double, kHumanJoints>& ref, std::string& why) {
  bool ok = true;
  for (int i = 0; i < kHumanJoints; ++i) {
    const int g = i % 6;
    if (g == human::kHipRotation || g == human::kAnkleInvEv) continue;
    if (std::abs(got[i] - ref[i]) > 0.1 * std::abs(ref[i]) + 1.0) {
      ok = false;
      why += std::string(kHumanJointNames[i]) + ": " + std::to_string(got[i]) + " vs " +
             std::to_string(ref[i]) + "; ";
    }
  }
  return ok;
}

TEST(HumanT3, TheFeedforwardAloneReproducesTheSettledTorques) {
  for (const Stance& st : {stance(0.0, 0.18), stance(0.45, 0.20)}) {
    const Settled s = settle(shipped(), st, st.left_m.x() == 0.0);
    ASSERT_FALSE(s.fell);
    EXPECT_GE(s.knee_rad, 5 * kDeg - 1e-6);
    std::string why;
    EXPECT_TRUE(within(s.statics, s.muscle, why))
        << "stance length " << st.left_m.x() * 2 << ": statics of the ground wrench: " << why;
    why.clear();
    EXPECT_TRUE(within(s.active, s.muscle, why))
        << "stance length " << st.left_m.x() * 2 << ": feedforward: " << why;
  }
}

TEST(HumanT3, FailsWithoutTheLegsGravityOrWithoutTheFeedforward) {
  const Stance st = stance(0.0, 0.18);
  std::string why;
  const Settled no_gravity = settle(shipped(), st, true, false);
  ASSERT_FALSE(no_gravity.fell);
  EXPECT_FALSE(within(no_gravity.statics, no_gravity.muscle, why));
  SimParams p = shipped();
  p.human.ablation.gravity_feedforward = false;
  const Settled no_ff = settle(p, st, true);
  EXPECT_TRUE(no_ff.fell || !within(no_ff.active, no_ff.muscle, why));
}

// T4: a commanded load share on the right foot, 0.5 -> 0.8 -> 0.2 every 2 s (a weight shift: the
// CoM reference moves to where the share holds statically, then the distribution keeps it): from
// 0.3 s after the shift has arrived the share is within 0.1 of the command and each loaded foot's
// CoP at least 1 cm inside its sole. (While the weight moves, the foot taking it reaches its
// sole's edge: the least margin in transit is reported, not asserted; see docs/human_model.md.)
struct ShareRun {
  double worst_share_error = 0.0;  ///< from 0.3 s after each shift arrived
  double worst_at_s = 0.0;
  double least_inside_at_s = 0.0, least_inside_load = 0.0;
  double least_inside_m = 1.0;  ///< ... the least CoP margin inside a loaded sole
  bool fell = false;
};

ShareRun command_shares(SimParams p, const Stance& st) {
  p.stance = st;
  p.human.stepping = false;
  Simulator sim(p);
  const std::array<double, 3> alpha{0.5, 0.8, 0.2};
  std::array<double, 3> arrived{0.0, 1e9, 1e9};
  ShareRun out;
  const auto r = run(sim, 6.0, [&](Simulator& s, double t) {
    const int k = std::min(2, static_cast<int>(t / 2.0));
    s.human().set_load_share(alpha[k]);
    if (s.human().load_share_reached()) arrived[k] = std::min(arrived[k], t);
  });
  out.fell = fell(r, 6.0);
  if (out.fell) return out;
  const auto& a = sim.human().anthropometry();
  const Eigen::Vector2d half(0.5 * a.foot_length, 0.5 * a.foot_width);
  for (const Sample& x : r) {
    const int k = std::min(2, static_cast<int>((x.t - 1e-9) / 2.0));
    const double total = x.load[0] + x.load[1];
    if (x.t >= arrived[k] + 0.3) {
      const double e = std::abs(x.load[1] / total - alpha[k]);
      if (e > out.worst_share_error) out.worst_at_s = x.t;
      out.worst_share_error = std::max(out.worst_share_error, e);
    }
    for (int f = 0; f < 2; ++f) {
      if (x.load[f] < 0.05 * total || x.t < arrived[k] + 0.3) continue;
      const Eigen::Vector2d d = x.cop[f] - x.foot[f];  // parallel feet, heading +x
      const double inside = std::min(half.x() - std::abs(d.x()), half.y() - std::abs(d.y()));
      if (inside < out.least_inside_m) {
        out.least_inside_m = inside;
        out.least_inside_at_s = x.t;
        out.least_inside_load = x.load[f] / total;
      }
    }
  }
  return out;
}

TEST(HumanT4, ACommandedLoadShareIsReachedWithTheCopInsideTheSoles) {
  for (const Stance& st : {stance(0.0, 0.18), stance(0.45, 0.20)}) {
    const ShareRun r = command_shares(shipped(), st);
    ASSERT_FALSE(r.fell);
    EXPECT_LT(r.worst_share_error, 0.1) << "at " << r.worst_at_s << " s";
    EXPECT_GE(r.least_inside_m, 0.01) << "at " << r.least_inside_at_s << " s, a foot with "
                                      << r.least_inside_load << " of the load";
  }
}

TEST(HumanT4, FailsWithoutTheLoadUnloadMechanism) {
  SimParams p = shipped();
  p.human.ablation.load_unload = false;
  const ShareRun r = command_shares(p, stance(0.45, 0.20));
  EXPECT_TRUE(r.fell || r.worst_share_error >= 0.1) << r.worst_share_error;
}

// T5: a torque pulse on the trunk: the CoM moves less than 1 cm and the trunk is upright again
// within 1 s of the pulse's end.
struct TrunkPulse {
  double com_excursion_m = 0.0;
  double pitch_after_1s_rad = 0.0;
  bool fell = false;
};

TrunkPulse trunk_pulse(SimParams p) {
  p.human.sway_cmp_ap_m = p.human.sway_cmp_ml_m = 0.0;
  p.human.stepping = false;
  Simulator sim(p);
  Push pulse;
  pulse.start_s = 2.0;
  pulse.duration_s = 0.2;
  pulse.force_n = 0.0;
  pulse.torque_nm = 15.0;  // tilting the trunk forward: 3 N m s
  sim.add_push(pulse);
  const auto r = run(sim, 5.0);
  TrunkPulse out;
  out.fell = fell(r, 5.0);
  if (out.fell) return out;
  Eigen::Vector2d c0 = Eigen::Vector2d::Zero();
  double pitch0 = 0.0;
  for (const Sample& s : r) {
    if (s.t <= 2.0) {
      c0 = s.com;
      pitch0 = s.pelvis_pitch;
    } else {
      out.com_excursion_m = std::max(out.com_excursion_m, (s.com - c0).norm());
      if (s.t >= 3.2) {
        out.pitch_after_1s_rad =
            std::max(out.pitch_after_1s_rad, std::abs(s.pelvis_pitch - pitch0));
      }
    }
  }
  return out;
}

TEST(HumanT5, ATrunkTorquePulseLeavesTheCoMWhereItWas) {
  const TrunkPulse t = trunk_pulse(shipped());
  EXPECT_FALSE(t.fell);
  EXPECT_LT(t.com_excursion_m, 0.01);
  EXPECT_LT(t.pitch_after_1s_rad, 2 * kDeg);
}

TEST(HumanT5, TheCoMMovesMoreWhenTheTrunkIsRightedThroughTheHipsAlone) {
  // version 1's trunk control (a hip torque by load share, the CoP left where the CoM wants it)
  const TrunkPulse with = trunk_pulse(shipped());
  SimParams p = shipped();
  p.human.ablation.trunk_cop = false;
  const TrunkPulse without = trunk_pulse(p);
  EXPECT_TRUE(without.fell || without.com_excursion_m > 1.25 * with.com_excursion_m)
      << without.com_excursion_m << " m against " << with.com_excursion_m << " m";
}

}  // namespace
}  // namespace exo::sim
