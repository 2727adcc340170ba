#include "exo/sim/simulator.hpp"

#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <algorithm>
#include <cmath>

#include <deque>

namespace exo::sim {

const std::array<const char*, kExoJoints> kExoJointNames = {
    "left_hip_abd_add",  "left_hip_flex_ext",  "left_knee_flex_ext",
    "right_hip_abd_add", "right_hip_flex_ext", "right_knee_flex_ext"};
const std::array<const char*, kHumanJoints> kHumanJointNames = {
    "left_hip_abd_add",    "left_hip_flex_ext",         "left_hip_rotation",
    "left_knee_flex_ext",  "left_ankle_plantar_dorsi",  "left_ankle_inv_ev",
    "right_hip_abd_add",   "right_hip_flex_ext",        "right_hip_rotation",
    "right_knee_flex_ext", "right_ankle_plantar_dorsi", "right_ankle_inv_ev"};
const std::array<const char*, kCuffs> kCuffNames = {
    "trunk", "left_thigh", "left_shank", "left_foot", "right_thigh", "right_shank", "right_foot"};

double Push::magnitude(double t) const noexcept {
  const double s = t - start_s;
  if (s < 0.0 || s > duration_s || duration_s <= 0.0) return 0.0;
  switch (profile) {
    case PushProfile::kStep:
      return force_n;
    case PushProfile::kRamp:
      return force_n * s / duration_s;
    case PushProfile::kHalfSine:
      return force_n * std::sin(M_PI * s / duration_s);
  }
  return 0.0;
}

namespace {

// A fixed-size delay line of samples taken at the control rate.
template <class T>
class Delay {
 public:
  Delay(int length, const T& initial)
      : buffer_(static_cast<std::size_t>(std::max(length, 0) + 1), initial) {}
  void push(const T& v) {
    head_ = (head_ + 1) % buffer_.size();
    buffer_[head_] = v;
  }
  [[nodiscard]] const T& delayed() const { return buffer_[(head_ + 1) % buffer_.size()]; }

 private:
  std::vector<T> buffer_;
  std::size_t head_ = 0;
};

struct CuffDef {
  int human_link, exo_link;
  Eigen::Vector3d human_local, exo_local;
};

struct BalanceState {
  Eigen::Vector2d dcm = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_velocity = Eigen::Vector2d::Zero();
  double pitch = 0, roll = 0, yaw = 0, pitch_rate = 0, roll_rate = 0, yaw_rate = 0;
};

using JointVec = std::array<double, kHumanJoints>;

enum class StepPhase : std::uint8_t { kStand = 0, kReact = 1, kSwing = 2 };

/// minimum-jerk progress 0 -> 1 over s in [0, 1]
double min_jerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

/// roll (about x), pitch (about y, + = leaning forward) and yaw of a body's orientation
Eigen::Vector3d tilt(const Eigen::Matrix3d& r) {
  return {std::atan2(-r(1, 2), r(2, 2)), std::atan2(r(0, 2), r(2, 2)),
          std::atan2(r(1, 0), r(0, 0))};
}

/// The unit vector along v, or +x when v is (nearly) zero.
Eigen::Vector2d direction_or_x(const Eigen::Vector2d& v) {
  return v.norm() > 1e-9 ? Eigen::Vector2d(v.normalized()) : Eigen::Vector2d::UnitX();
}

/// One leg's joint references (hip rotation held at zero) from its inverse kinematics.
void set_leg(std::array<double, kHumanJoints>& q, int leg, const HumanLegAngles& a) {
  const int b = leg * 6;
  q[b + 0] = a.abd_add;
  q[b + 1] = a.flex_ext;
  q[b + 2] = 0.0;
  q[b + 3] = a.knee;
  q[b + 4] = a.ankle_pd;
  q[b + 5] = a.ankle_ie;
}

constexpr double kPostureBlendS = 0.3;  // the standing posture of a new support is reached in this
constexpr double kCoContractionAfterS = 1.0;
constexpr double kAnkleVelocityGainS = 0.3;
constexpr double kHipLateralGain = 0.15;  // N m per N of weight per m of lateral DCM error
constexpr double kMaxStepWidthM = 0.45;
constexpr double kFollowCuffForceN = 20.0;  // a thigh-cuff pull the user takes as the cue to step

}  // namespace

struct Simulator::Impl {
  World world;
  std::unique_ptr<MultiBody> human;
  std::unique_ptr<MultiBody> exo;
  std::array<int, kHumanJoints> human_joint{};
  std::array<int, kExoJoints> exo_joint{};
  std::vector<int> exo_passive;
  std::array<CuffDef, kCuffs> cuffs{};
  std::array<int, 2> human_foot{};
  int pelvis = -1;
  std::array<double, kHumanJoints> q_ref{};
  std::array<double, kHumanJoints> q_ref_prev{};
  std::array<double, kHumanJoints> qd_ref{};  // rate of the references: damping acts on the error
  std::array<double, kHumanJoints> activation{};
  std::array<double, kHumanJoints> posture_integral{};
  Delay<JointVec> q_delay, qd_delay;
  Delay<BalanceState> cns_delay;
  std::array<common::ActuatorModel, kExoJoints> actuator{};
  std::array<double, kExoJoints> command{};
  std::array<bool, kExoJoints> measured{};
  std::vector<Push> pushes;
  std::mt19937_64 rng;
  std::normal_distribution<double> normal{0.0, 1.0};
  Eigen::Vector3d imu_local{-0.08, 0.0, 0.15};  // the IMU in the back module
  Eigen::Vector3d imu_velocity_prev = Eigen::Vector3d::Zero();
  Eigen::Vector2d balance_ref = Eigen::Vector2d::Zero();
  double total_mass = 0.0;
  // gravity moment about the stance hip in single support: the trunk between the hips, the swing
  // leg (human and exo) at the other hip
  double stance_hip_moment = 0.0;
  double omega = 1.0;
  // per-tick accumulators of the substeps
  std::array<double, 2> foot_force{};
  std::array<Eigen::Vector2d, 2> foot_moment{};
  std::array<Wrench, kCuffs> cuff_sum{};
  std::array<double, kExoJoints> exo_torque_sum{};
  Eigen::Vector3d push_force = Eigen::Vector3d::Zero();
  JointVec muscle{};
  double exo_work = 0.0;
  Anthropometry anthro{};
  // stepping reflex
  bool settling = true;
  StepPhase phase = StepPhase::kStand;
  double phase_t0 = 0.0;
  int swing = -1;
  int steps_taken = 0;
  double lunge_dk = 0.0;             // the stance knee's extra flexion so far in this swing
  std::array<double, 6> lunge_q0{};  // the stance leg's references at foot-off
  double last_touchdown = -1e9;
  Eigen::Vector2d step_target = Eigen::Vector2d::Zero();  // swing foot centre, world
  Eigen::Vector3d ankle0 = Eigen::Vector3d::Zero();       // swing ankle at foot-off, world
  JointVec q_blend_from{}, q_blend_to{};
  double blend_t0 = -1.0;
  std::array<double, 2> load{};                      // last tick's foot loads
  std::array<Eigen::Vector3d, 2> held_ankle{};       // ankles at the last touchdown, world
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // support centre at t = 0
  long tick = 0;

  /// CoM and CoM velocity of the person and the exo together (the person alone without one)
  [[nodiscard]] Eigen::Vector3d system_com() const {
    return exo ? Eigen::Vector3d(
                     (human->com() * human->total_mass() + exo->com() * exo->total_mass()) /
                     total_mass)
               : human->com();
  }
  [[nodiscard]] Eigen::Vector3d system_com_velocity() const {
    return exo ? Eigen::Vector3d((human->com_velocity() * human->total_mass() +
                                  exo->com_velocity() * exo->total_mass()) /
                                 total_mass)
               : human->com_velocity();
  }
  [[nodiscard]] Eigen::Vector2d foot_centre(int f) const {
    return (human->link_pose(human_foot[f]) * Eigen::Vector3d(0.25 * anthro.foot_length, 0, 0))
        .head<2>();
  }
  /// The support polygon of both soles shrunk by a margin (see the free support_region): in a
  /// staggered or diagonal stance a thin band along the feet, not their bounding box.
  bool support_region(const Eigen::Vector2d& p, double margin, Eigen::Vector2d& nearest) const {
    const Eigen::Vector2d c0 = foot_centre(0), c1 = foot_centre(1);
    const Eigen::Vector2d half(std::max(0.5 * anthro.foot_length - margin, 1e-3),
                               std::max(0.5 * anthro.foot_width - margin, 1e-3));
    return exo::sim::support_region(c0, c1, half, p, nearest);
  }
  /// hip-to-ankle distance of a leg with the knee flexed by knee_rad (law of cosines)
  [[nodiscard]] double leg_reach(double knee_rad) const {
    const double l1 = anthro.thigh_length, l2 = anthro.shank_length;
    return std::sqrt(l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * std::cos(knee_rad));
  }
  /// the ankles where they are, over the ground (a heel lifted at touchdown would leave one
  /// hovering): where a foot the body rolls off is held
  void hold_feet() {
    for (int f = 0; f < 2; ++f) {
      held_ankle[f] = human->link_pose(human_foot[f]).translation();
      held_ankle[f].z() = anthro.ankle_height - 0.005;
    }
  }
  void stepping_reflex(const HumanParams& hp, const Eigen::Vector2d& dcm, double t);
  void stand_posture(const HumanParams& hp, const Eigen::Vector2d& dcm, double t);
  void leg_to(int leg, const Eigen::Vector3d& ankle_world);
  void swing_target(const HumanParams& hp, const Eigen::Vector2d& dcm, double t);
  void lunge(const HumanParams& hp, const Eigen::Vector3d& a1, double s);
  [[nodiscard]] int choose_leg(const Eigen::Vector2d& dcm) const;
  [[nodiscard]] int exo_cue(const Eigen::Vector2d& dcm) const;

  Impl(const SimParams& p, int reflex_samples, int cns_samples)
      : world(WorldParams{9.81, p.ground_friction, p.solver_iterations, true}),
        q_delay(reflex_samples, JointVec{}),
        qd_delay(reflex_samples, JointVec{}),
        cns_delay(cns_samples, BalanceState{}),
        rng(p.seed) {}
};

// The virtual human's stepping reflex, once per control tick, on the CNS-delayed DCM. Standing:
// when the DCM leaves the stability region (the support polygon of the feet shrunk by a margin), a
// step is decided; after the reaction delay the swing leg is chosen and lifted, and its ankle
// follows a minimum-jerk path with a clearance bump to a target re-planned by Hof's rule during the
// first 90 % of the swing. Touchdown is the swing foot taking load after 75 % of the swing (or the
// swing running half its duration over); the legs then settle over the new support
// (stand_posture).
void Simulator::Impl::stepping_reflex(const HumanParams& hp, const Eigen::Vector2d& dcm, double t) {
  const double weight = total_mass * 9.81;
  switch (phase) {
    case StepPhase::kStand: {
      if (!hp.stepping || settling || steps_taken >= hp.max_steps ||
          t - last_touchdown < kPostureBlendS)
        return;
      Eigen::Vector2d inside;
      if (support_region(dcm, hp.stability_margin_m, inside)) return;
      phase = StepPhase::kReact;
      phase_t0 = t;
      return;
    }
    case StepPhase::kReact: {
      // the leg: towards a lateral fall the leg on that side (a side step); otherwise the foot
      // furthest behind along the fall, then the less loaded one, then the right. When the exo
      // leads (a foot unloaded by it, or its thigh cuff pulling the leg along the fall), the user
      // goes along with that leg at once: load and skin receptors cut the reaction short
      int leg = choose_leg(dcm);
      const int cued = exo_cue(dcm);
      if (cued >= 0) {
        leg = cued;
      } else if (t - phase_t0 < hp.step_reaction_delay_s) {
        return;
      }
      swing = leg;
      lunge_dk = 0.0;
      for (int k = 0; k < 6; ++k) lunge_q0[k] = q_ref[(1 - leg) * 6 + k];
      ankle0 = human->link_pose(human_foot[swing]).translation();
      phase = StepPhase::kSwing;
      phase_t0 = t;
      swing_target(hp, dcm, t);
      return;
    }
    case StepPhase::kSwing: {
      const double s = (t - phase_t0) / hp.swing_duration_s;
      if (s < 0.9) swing_target(hp, dcm, t);
      // ankle path: minimum jerk to the target, a clearance bump, ending 1 cm below the start so
      // that the foot is pressed onto the ground
      const Eigen::Vector3d a1(step_target.x() - 0.25 * anthro.foot_length, step_target.y(),
                               ankle0.z() - 0.01);
      Eigen::Vector3d target = ankle0 + (a1 - ankle0) * min_jerk(s);
      const double sc = std::clamp(s, 0.0, 1.0);
      target.z() += hp.swing_clearance_m * 16.0 * sc * sc * (1.0 - sc) * (1.0 - sc);
      leg_to(swing, target);
      if (hp.lunge_fraction > 0.0) lunge(hp, a1, s);
      const bool landed = s > 0.75 && load[swing] > 0.2 * weight;
      if (landed || s > 1.5) {
        ++steps_taken;
        last_touchdown = t;
        phase = StepPhase::kStand;
        swing = -1;
        stand_posture(hp, dcm, t);
      }
      return;
    }
  }
}

// A step beyond the swing leg's reach from the current pelvis height (the body rolls over the
// stance toes and the pelvis rises): the stance knee bends, with the hip and ankle by half as much
// each so that the shank and thigh keep their lean, until the swing target a1 is within reach with
// the swing knee 15 degrees flexed; the bend grows over the first lunge_fraction of the swing.
void Simulator::Impl::lunge(const HumanParams& hp, const Eigen::Vector3d& a1, double s) {
  // a step beyond the reach of the swing leg from the current pelvis height: the stance knee
  // bends during the swing and lowers the pelvis (a lunge), fully by lunge_fraction of it
  const int st = 1 - swing;
  const Eigen::Isometry3d pp = human->link_pose(pelvis);
  const Eigen::Vector3d hip_sw =
      pp * Eigen::Vector3d(0, (swing == 0 ? 1.0 : -1.0) * anthro.hip_half_width, 0);
  const double l1 = anthro.thigh_length, l2 = anthro.shank_length;
  const double reach = leg_reach(15.0 * M_PI / 180.0);
  const double horiz = (a1.head<2>() - hip_sw.head<2>()).norm();
  const double z_ok =
      a1.z() + std::sqrt(std::max(reach * reach - horiz * horiz, 0.25 * reach * reach));
  const double dz = std::max(0.0, hip_sw.z() - z_ok);
  const double k0 = lunge_q0[3];
  const double d0 = leg_reach(k0);
  const double d = std::max(d0 - dz, 0.7 * d0);
  const double c = std::clamp((d * d - l1 * l1 - l2 * l2) / (2.0 * l1 * l2), -1.0, 1.0);
  lunge_dk = std::max(lunge_dk, std::max(0.0, std::acos(c) - k0));
  const double dk = lunge_dk * min_jerk(s / hp.lunge_fraction);
  q_ref[st * 6 + 1] = lunge_q0[1] + 0.5 * dk;
  q_ref[st * 6 + 3] = lunge_q0[3] + dk;
  q_ref[st * 6 + 4] = lunge_q0[4] + 0.5 * dk;
}

int Simulator::Impl::choose_leg(const Eigen::Vector2d& dcm) const {
  const double weight = total_mass * 9.81;
  const Eigen::Vector2d c0 = foot_centre(0), c1 = foot_centre(1);
  const Eigen::Vector2d rel = dcm - 0.5 * (c0 + c1);
  const bool sideways = std::abs(rel.y()) > std::abs(rel.x());
  // falling sideways: a side step with the leg on that side while the DCM is still inside that
  // foot; once it is past the foot, that foot carries the body and cannot be lifted, so the other
  // leg crosses over in front of it
  if (sideways && rel.y() > 0.0) {
    return dcm.y() > c0.y() ? 1 : 0;
  } else if (sideways && rel.y() < 0.0) {
    return dcm.y() < c1.y() ? 0 : 1;
  } else {
    const Eigen::Vector2d u = direction_or_x(rel);
    const double behind = u.dot(c0 - c1);  // < 0: the left foot is behind
    if (std::abs(behind) > 0.02) {
      return behind < 0.0 ? 0 : 1;
    } else if (std::abs(load[0] - load[1]) > 0.1 * weight) {
      return load[0] < load[1] ? 0 : 1;
    }
    return 1;
  }
}

// The leg the exo leads, or -1: a foot it has unloaded while the other carries the body, or a
// thigh whose cuff pulls it along the fall (in zero-torque the exo's inertia makes the cuffs pull
// against the fall instead)
int Simulator::Impl::exo_cue(const Eigen::Vector2d& dcm) const {
  if (!exo) return -1;
  const double weight = total_mass * 9.81;
  const Eigen::Vector2d rel = dcm - 0.5 * (foot_centre(0) + foot_centre(1));
  const Eigen::Vector2d u = direction_or_x(rel);
  int best = -1;
  double best_pull = kFollowCuffForceN;
  for (int leg = 0; leg < 2; ++leg) {
    if (load[leg] < 0.1 * weight && load[1 - leg] > 0.6 * weight) return leg;
    const double pull = cuff_sum[1 + 3 * leg].force_n.head<2>().dot(u);
    if (pull > best_pull) {
      best = leg;
      best_pull = pull;
    }
  }
  return best;
}

// The joint references that put one ankle at a world point with a level sole, for the current
// pelvis pose (the human knows where its pelvis is: vestibular and proprioceptive sense).
void Simulator::Impl::leg_to(int leg, const Eigen::Vector3d& ankle_world) {
  const Eigen::Isometry3d pelvis_pose = human->link_pose(pelvis);
  const double sd = leg == 0 ? 1.0 : -1.0;
  const Eigen::Vector3d hip = pelvis_pose * Eigen::Vector3d(0, sd * anthro.hip_half_width, 0);
  const Eigen::Matrix3d r = pelvis_pose.linear();
  const Eigen::Vector3d rpy = tilt(r);
  HumanLegAngles q;
  (void)human_leg_ik(anthro, leg == 0 ? 1 : -1, r.transpose() * (ankle_world - hip), rpy.y(),
                     rpy.x(), q);
  set_leg(q_ref, leg, q);
}

void Simulator::Impl::swing_target(const HumanParams& hp, const Eigen::Vector2d& dcm, double t) {
  const int stance = 1 - swing;
  const Eigen::Vector2d cs = foot_centre(stance);
  // the CoP under the stance foot goes to the edge the DCM is beyond
  // sagittally; laterally the foot rolls, so the prediction takes the centre (conservative)
  const Eigen::Vector2d half(0.5 * anthro.foot_length - 0.02, 0.5 * anthro.foot_width - 0.01);
  const Eigen::Vector2d cop = cs + (dcm - cs).cwiseMax(-half).cwiseMin(half);
  // the DCM is CNS-delayed: extrapolate over the delay and the rest of the swing (eq. 4 of the
  // LIPM), then place the foot beyond it by the margin (Hof)
  const double remaining =
      hp.cns_delay_s + std::max(0.0, hp.swing_duration_s - std::max(0.0, t - phase_t0));
  const Eigen::Vector2d xi = cop + (dcm - cop) * std::exp(omega * remaining);
  const Eigen::Vector2d d = xi - cop;
  const Eigen::Vector2d u = direction_or_x(d);
  // beyond the xCoM along its motion, and outside it laterally (Hof 2008: the lateral CoP is
  // placed outside the lateral xCoM by the margin): to the swing side, or for a crossover step
  // (the swing foot passing in front of the stance foot) to the side of the fall
  const double sd = swing == 0 ? 1.0 : -1.0;
  const bool crossover = sd * (xi.y() - cs.y()) < 0.0 && std::abs(u.y()) > std::abs(u.x());
  const double out = crossover ? -sd : sd;
  Eigen::Vector2d target = xi + hp.step_margin_m * u;
  target.y() = xi.y() + out * 2.0 * hp.step_margin_m;
  if (out * (target.y() - cs.y()) > kMaxStepWidthM) target.y() = cs.y() + out * kMaxStepWidthM;
  if (crossover) {
    // in front of the stance foot, clear of it
    target.x() = std::max(target.x(), cs.x() + 0.6 * anthro.foot_length);
  } else {
    // the feet do not cross: at least 60 % of the hip width between them
    const double min_width = 1.2 * anthro.hip_half_width;
    if (sd * (target.y() - cs.y()) < min_width) target.y() = cs.y() + sd * min_width;
  }
  const Eigen::Vector2d v = target - cs;
  if (v.norm() > hp.max_step_length_m) target = cs + v * (hp.max_step_length_m / v.norm());
  step_target = target;
}

// After a touchdown: the CoM comes to rest over the DCM at touchdown (the capture point), held
// inside the feet's support polygon shrunk by the stability margin; the balance layer's CoM
// reference moves there.
void Simulator::Impl::stand_posture(const HumanParams& hp, const Eigen::Vector2d& dcm, double t) {
  Eigen::Vector2d com_target;
  (void)support_region(dcm, hp.stability_margin_m, com_target);
  hold_feet();
  // the pelvis stays where it is, upright, lowered so that both feet are within reach with the
  // knees bent at least 10 degrees (after a long step the trailing foot would otherwise hang in the
  // air); the legs' references by inverse kinematics, co-contracted (see kCoContractionAfterS)
  const Eigen::Vector3d p0 = human->link_pose(pelvis).translation();
  const double reach = leg_reach(10.0 * M_PI / 180.0);
  double z = p0.z();
  for (int f = 0; f < 2; ++f) {
    const double sd = f == 0 ? 1.0 : -1.0;
    const Eigen::Vector2d hip = p0.head<2>() + Eigen::Vector2d(0.0, sd * anthro.hip_half_width);
    const double r = (held_ankle[f].head<2>() - hip).norm();
    z = std::min(
        z, held_ankle[f].z() + std::sqrt(std::max(reach * reach - r * r, 0.5 * reach * reach)));
  }
  q_blend_from = q_ref;
  q_blend_to = q_ref;
  for (int f = 0; f < 2; ++f) {
    const double sd = f == 0 ? 1.0 : -1.0;
    const Eigen::Vector3d hip(p0.x(), p0.y() + sd * anthro.hip_half_width, z);
    HumanLegAngles q;
    (void)human_leg_ik(anthro, f == 0 ? 1 : -1, held_ankle[f] - hip, 0.0, 0.0, q);
    set_leg(q_blend_to, f, q);
  }
  blend_t0 = t;
  balance_ref = com_target;
}

Simulator::Simulator(const SimParams& params) : params_(params) {
  const double dt_ctrl = 1.0 / params.control_rate_hz;
  impl_ = std::make_unique<Impl>(
      params, static_cast<int>(std::lround(params.human.reflex_delay_s / dt_ctrl)),
      static_cast<int>(std::lround(params.human.cns_delay_s / dt_ctrl)));
  Impl& m = *impl_;
  m.pushes.reserve(kMaxPushes);  // a push sent to a running simulator allocates nothing
  const Anthropometry a = anthropometry(params.subject);
  m.anthro = a;
  BuildOptions human_options;
  human_options.collision_group = kGroupHuman;
  human_options.friction = 1.0;
  m.human = std::make_unique<MultiBody>(m.world, human_urdf(params.subject), "human model",
                                        human_options);
  for (int i = 0; i < kHumanJoints; ++i) m.human_joint[i] = m.human->joint(kHumanJointNames[i]);
  m.human_foot = {m.human->link("left_foot"), m.human->link("right_foot")};
  // the ankles' ranges of motion as Bullet joint-limit constraints (implicit): the foot is too
  // light about these axes for an explicit limit spring-damper at 0.5 ms (it blew up in falls)
  for (int leg = 0; leg < 2; ++leg) {
    for (int g : {4, 5}) {
      const MuscleJoint& j = params.human.joints[g];
      m.world.own(std::make_unique<btMultiBodyJointLimitConstraint>(
          &m.human->bullet(), m.human_joint[leg * 6 + g], j.q_min_rad, j.q_max_rad));
    }
  }
  // a shoe resists turning on the floor: torsional friction up to 0.03 m x the normal force (a
  // 700 N stance load holds ~20 Nm); without it a foot rolled onto one edge spins freely
  for (const int f : m.human_foot)
    m.human->bullet().getLink(f).m_collider->setSpinningFriction(0.03);
  m.pelvis = m.human->link("pelvis");

  // standing posture: hips and knees slightly flexed, the legs leaning forward about flat feet,
  // the trunk upright
  const double hip = params.human.stand_hip_flex_rad - params.human.stand_lean_rad;
  const double knee = params.human.stand_knee_rad;
  const double ankle =
      params.human.stand_knee_rad - params.human.stand_hip_flex_rad + params.human.stand_lean_rad;
  for (int leg = 0; leg < 2; ++leg) {
    m.q_ref[leg * 6 + 1] = hip;
    m.q_ref[leg * 6 + 3] = knee;
    m.q_ref[leg * 6 + 4] = ankle;
  }
  Eigen::Isometry3d pelvis_pose = Eigen::Isometry3d::Identity();
  m.human->set_root_pose(pelvis_pose);
  for (int i = 0; i < kHumanJoints; ++i)
    m.human->bullet().setJointPos(m.human_joint[i], m.q_ref[i]);
  m.human->update_kinematics();
  // soles on the ground (0.1 mm into it, so that contact holds from the first step)
  const double sole = m.human->link_pose(m.human_foot[0]).translation().z() - a.ankle_height;
  stand_pelvis_z_ = -sole - 0.0001;
  pelvis_pose.translation() = Eigen::Vector3d(0, 0, stand_pelvis_z_);
  m.human->set_root_pose(pelvis_pose);
  m.total_mass = m.human->total_mass();
  const double human_leg = a.thigh_mass + a.shank_mass + a.foot_mass;
  double trunk_mass = m.total_mass - 2.0 * human_leg;
  double swing_leg_mass = human_leg;

  if (params.with_exo) {
    BuildOptions exo_options;
    exo_options.collision_group = kGroupExo;
    exo_options.joint_limits = true;  // the exo's mechanical end stops (URDF limits)
    exo_options.collides = false;     // its feet ride on the human's shoes: only those touch ground
    m.exo =
        std::make_unique<MultiBody>(m.world, exo_urdf(params.subject), "exo model", exo_options);
    for (int i = 0; i < kExoJoints; ++i)
      m.exo_joint[i] = m.exo->joint(std::string("exo_") + kExoJointNames[i]);
    for (const char* side : {"left", "right"}) {
      for (const char* j : {"ankle_plantar_dorsi", "ankle_inv_ev", "ankle_abd_add"}) {
        m.exo_passive.push_back(m.exo->joint(std::string("exo_") + side + "_" + j));
      }
    }
    // the motors' reflected inertia on the actuated joints (armature: exact for the joint's own
    // dynamics, see MultiBody::add_armature)
    for (int i = 0; i < kExoJoints; ++i)
      m.exo->add_armature(m.exo_joint[i], params.actuators[i % 3].reflected_inertia_kg_m2);
    m.exo->set_root_pose(pelvis_pose);
    for (int leg = 0; leg < 2; ++leg) {
      m.exo->bullet().setJointPos(m.exo_joint[leg * 3 + 1], hip);
      m.exo->bullet().setJointPos(m.exo_joint[leg * 3 + 2], knee);
      m.exo->bullet().setJointPos(m.exo_passive[leg * 3 + 0], ankle);
    }
    m.exo->update_kinematics();
    m.total_mass += m.exo->total_mass();
    double exo_leg = 0.0;
    for (const char* l : {"exo_left_hip", "exo_left_thigh", "exo_left_shank", "exo_left_ankle_a",
                          "exo_left_ankle_b", "exo_left_foot"})
      exo_leg += m.exo->link_mass(m.exo->link(l));
    trunk_mass += m.exo->total_mass() - 2.0 * exo_leg;
    swing_leg_mass += exo_leg;
    // cuffs: both frames coincide at strap-on; the points are mid-segment
    const auto& h = *m.human;
    const auto& e = *m.exo;
    m.cuffs[0] = {h.link("pelvis"), e.link("exo_back"), {0, 0, 0.1}, {0, 0, 0.1}};
    for (int leg = 0; leg < 2; ++leg) {
      const std::string s = leg == 0 ? "left" : "right";
      m.cuffs[1 + leg * 3] = {h.link(s + "_thigh"),
                              e.link("exo_" + s + "_thigh"),
                              {0, 0, -0.5 * a.thigh_length},
                              {0, 0, -0.5 * a.thigh_length}};
      m.cuffs[2 + leg * 3] = {h.link(s + "_shank"),
                              e.link("exo_" + s + "_shank"),
                              {0, 0, -0.5 * a.shank_length},
                              {0, 0, -0.5 * a.shank_length}};
      const Eigen::Vector3d foot(0.25 * a.foot_length, 0, -0.5 * a.ankle_height);
      m.cuffs[3 + leg * 3] = {h.link(s + "_foot"), e.link("exo_" + s + "_foot"), foot, foot};
    }
    for (int c = 0; c < kCuffs; ++c) m.cuffs[c].exo_local += params.cuffs[c].misalignment_m;
  }
  m.stance_hip_moment = 9.81 * a.hip_half_width * (trunk_mass + 2.0 * swing_leg_mass);
  const Eigen::Vector3d com = m.system_com();
  m.balance_ref = com.head<2>();
  m.omega = std::sqrt(9.81 / com.z());
  JointVec q0{};
  for (int i = 0; i < kHumanJoints; ++i) q0[i] = m.q_ref[i];
  m.q_delay =
      Delay<JointVec>(static_cast<int>(std::lround(params.human.reflex_delay_s / dt_ctrl)), q0);
  BalanceState b0;
  b0.dcm = m.balance_ref;
  m.cns_delay =
      Delay<BalanceState>(static_cast<int>(std::lround(params.human.cns_delay_s / dt_ctrl)), b0);

  // settle into the loaded standing equilibrium, then start the clock
  const ExoCommand none{};
  ExoSensors s;
  Truth t;
  const long settle_ticks = std::lround(params.settle_s * params.control_rate_hz);
  for (long k = 0; k < settle_ticks; ++k) step(none, s, t);
  time_s_ = 0.0;
  m.tick = 0;
  m.settling = false;
  m.hold_feet();
  m.exo_work = 0.0;
  m.origin = 0.5 * (m.foot_centre(0) + m.foot_centre(1));
}

Simulator::~Simulator() = default;

bool Simulator::add_push(const Push& push) {
  if (impl_->pushes.size() >= kMaxPushes) return false;
  impl_->pushes.push_back(push);
  return true;
}

double Simulator::total_mass_kg() const { return impl_->total_mass; }

void Simulator::step(const ExoCommand& command, ExoSensors& sensors, Truth& truth) {
  Impl& m = *impl_;
  const double dt_ctrl = 1.0 / params_.control_rate_hz;
  const int substeps =
      std::max(1, static_cast<int>(std::lround(params_.physics_rate_hz / params_.control_rate_hz)));
  const double dt = dt_ctrl / substeps;
  const HumanParams& hp = params_.human;
  MultiBody& human = *m.human;
  // joint parameters are for the reference subject (1.68 m, 67.7 kg); torques scale with m g h
  const double body = params_.subject.mass_kg / 67.7 * params_.subject.height_m / 1.68;

  // --- the virtual human's delayed layers, once per control tick
  JointVec q{}, qd{};
  for (int i = 0; i < kHumanJoints; ++i) {
    q[i] = human.bullet().getJointPos(m.human_joint[i]);
    qd[i] = human.bullet().getJointVel(m.human_joint[i]);
  }
  m.q_delay.push(q);
  m.qd_delay.push(qd);
  {
    BalanceState b;
    const Eigen::Vector3d com = m.system_com();
    const Eigen::Vector3d vcom = m.system_com_velocity();
    b.dcm = com.head<2>() + vcom.head<2>() / m.omega;
    b.com_velocity = vcom.head<2>();
    const Eigen::Matrix3d r = human.link_pose(m.pelvis).linear();
    const Eigen::Vector3d rpy = tilt(r);
    b.roll = rpy.x();
    b.pitch = rpy.y();
    b.yaw = rpy.z();
    Eigen::Vector3d w, v;
    human.link_velocity(m.pelvis, w, v);
    b.pitch_rate = w.y();
    b.roll_rate = w.x();
    b.yaw_rate = w.z();
    m.cns_delay.push(b);
  }
  const JointVec& qdel = m.q_delay.delayed();
  const JointVec& qddel = m.qd_delay.delayed();
  const BalanceState& cns = m.cns_delay.delayed();
  m.stepping_reflex(hp, cns.dcm, time_s_);
  const bool swinging = m.phase == StepPhase::kSwing;
  // co-contraction from foot-off until the new support has settled
  const bool stepping_now = swinging || time_s_ - m.last_touchdown < kCoContractionAfterS;
  bool blending = false;
  if (m.blend_t0 >= 0.0) {
    const double b = min_jerk((time_s_ - m.blend_t0) / kPostureBlendS);
    for (int i = 0; i < kHumanJoints; ++i)
      m.q_ref[i] = m.q_blend_from[i] + b * (m.q_blend_to[i] - m.q_blend_from[i]);
    blending = b < 1.0;
    if (!blending) m.blend_t0 = -1.0;
  }
  // a foot that the body rolls off (after a step, or leaning on the other leg) keeps its place on
  // the ground: its leg follows the pelvis instead of being carried along with it
  if (m.phase == StepPhase::kStand && !m.settling) {
    for (int f = 0; f < 2; ++f) {
      if (m.load[f] < 0.1 * m.total_mass * 9.81) {
        m.leg_to(f, m.held_ankle[f]);
      } else {
        m.held_ankle[f].head<2>() = human.link_pose(m.human_foot[f]).translation().head<2>();
      }
    }
  }
  JointVec u{};
  {
    // trunk upright through the stance hips (SIMBICON's torso torque), ankle strategy on the DCM
    const double pitch_torque =
        -body * (hp.trunk_kp_nm_per_rad * cns.pitch + hp.trunk_kd_nm_s_per_rad * cns.pitch_rate);
    const double roll_torque =
        body * (hp.trunk_kp_nm_per_rad * cns.roll + hp.trunk_kd_nm_s_per_rad * cns.roll_rate);
    // the pelvis keeps its heading through the stance hips' rotators (without it the pelvis and
    // the stance foot turn under the swing leg's reaction)
    const double yaw_torque =
        0.1 * body * (hp.trunk_kp_nm_per_rad * cns.yaw + hp.trunk_kd_nm_s_per_rad * cns.yaw_rate);
    const double weight = m.total_mass * 9.81;
    for (int leg = 0; leg < 2; ++leg) {
      if (swinging && leg == m.swing) continue;  // the swing leg follows its path only
      // each stance leg carries its share of the load (half each when standing evenly)
      const double total_load = m.load[0] + m.load[1];
      const double share =
          swinging ? 1.0 : (total_load > 0.2 * weight ? m.load[leg] / total_load : 0.5);
      // in single support the ankle strategy works about the stance foot
      // DCM error plus extra damping on the CoM velocity (the body on its ankle springs is
      // otherwise underdamped and the rebound of a push exceeds the push)
      const Eigen::Vector2d e = cns.dcm - (swinging ? m.foot_centre(leg) : m.balance_ref) +
                                kAnkleVelocityGainS / hp.ankle_dcm_gain * cns.com_velocity;
      const double side = leg == 0 ? 1.0 : -1.0;
      u[leg * 6 + 1] = share * pitch_torque;
      u[leg * 6 + 0] = share * side * roll_torque;
      // hip strategy in double support: one leg abducts while the other adducts, which shifts the
      // pelvis sideways over the feet (the legs move as a parallelogram) and the load with it
      if (!swinging) u[leg * 6 + 0] += side * share * weight * kHipLateralGain * e.y();
      // in single support the stance hip's abductors carry the body hung medially of the hip: a
      // feedforward of its gravity moment (anticipatory, as the abductors are activated before
      // foot-off), the roll feedback corrects the rest
      if (swinging) u[leg * 6 + 0] += m.stance_hip_moment;
      u[leg * 6 + 2] = share * side * yaw_torque;
      const double g = !swinging && m.steps_taken > 0 ? hp.post_step_ankle_gain_scale : 1.0;
      u[leg * 6 + 4] = -g * share * weight * hp.ankle_dcm_gain * e.x();
      u[leg * 6 + 5] = g * side * share * weight * hp.ankle_dcm_gain * e.y();
    }
  }
  for (int i = 0; i < kHumanJoints; ++i) {
    // clamped: a reference that jumps (a new posture) is not a velocity to follow
    m.qd_ref[i] =
        m.tick > 0 ? std::clamp((m.q_ref[i] - m.q_ref_prev[i]) / dt_ctrl, -3.0, 3.0) : 0.0;
    m.q_ref_prev[i] = m.q_ref[i];
  }
  const bool adapting = m.phase == StepPhase::kStand && !blending;
  for (int i = 0; i < kHumanJoints; ++i) {
    const MuscleJoint& j = hp.joints[i % 6];
    if (adapting) m.posture_integral[i] += dt_ctrl * (qdel[i] - m.q_ref[i]);
    const double e = body * (-j.k_reflex * (qdel[i] - m.q_ref[i]) - j.b_reflex * qddel[i] -
                             hp.posture_integral_per_s * j.k_intrinsic * m.posture_integral[i]) +
                     u[i];
    // first-order activation, exact for a constant input over the tick
    m.activation[i] += (1.0 - std::exp(-dt_ctrl / hp.activation_time_s)) * (e - m.activation[i]);
  }
  m.command = command.torque_nm;
  m.measured = command.measured;

  // --- physics substeps
  m.foot_force = {0.0, 0.0};
  m.foot_moment = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  for (auto& w : m.cuff_sum) w = Wrench{};
  m.exo_torque_sum.fill(0.0);
  m.push_force.setZero();
  m.muscle.fill(0.0);
  for (int sub = 0; sub < substeps; ++sub) {
    const double t = time_s_ + static_cast<double>(sub) * dt;
    // muscles: intrinsic (undelayed) impedance + saturated active torque + passive joint limits
    for (int i = 0; i < kHumanJoints; ++i) {
      const MuscleJoint& j = hp.joints[i % 6];
      const int link = m.human_joint[i];
      const double qi = human.bullet().getJointPos(link);
      const double vi = human.bullet().getJointVel(link);
      // weaker muscles are also less stiff: strength scales the intrinsic impedance too
      const double strength = hp.strength_scale * body * j.tau_max_nm;
      const double k = hp.strength_scale * body;
      // both legs co-contract during a step: stiffer, with the damping ratio kept
      const int group = i % 6;  // hip abd/add, flex/ext and knee; the ankles stay compliant
      const bool stiff = stepping_now && group <= 3;
      const double ks = stiff ? hp.swing_stiffness_scale : 1.0;
      const double bs = stiff ? std::sqrt(hp.swing_stiffness_scale) : 1.0;
      // the muscle torque (intrinsic + active) is bounded by the joint's strength
      double tau = std::clamp(-k * ks * j.k_intrinsic * (qi - m.q_ref[i]) -
                                  k * bs * j.b_intrinsic * (vi - m.qd_ref[i]) + m.activation[i],
                              -strength, strength);
      const bool implicit_limit = i % 6 >= 4;  // the ankles: constraints, see the constructor
      if (qi > j.q_max_rad && !implicit_limit)
        tau -=
            hp.limit_stiffness_nm_per_rad * (qi - j.q_max_rad) + hp.limit_damping_nm_s_per_rad * vi;
      if (qi < j.q_min_rad && !implicit_limit)
        tau -=
            hp.limit_stiffness_nm_per_rad * (qi - j.q_min_rad) + hp.limit_damping_nm_s_per_rad * vi;
      human.bullet().addJointTorque(link, tau);
      m.muscle[i] += tau / substeps;
    }
    // pushes on the trunk, each at its own height above the hips
    Eigen::Vector3d push = Eigen::Vector3d::Zero();
    for (const Push& p : m.pushes) {
      const double f = p.magnitude(t);
      if (f == 0.0) continue;
      const double dir = p.direction_deg * M_PI / 180.0;
      const Eigen::Vector3d force = f * Eigen::Vector3d(std::cos(dir), std::sin(dir), 0.0);
      human.apply_wrench(m.pelvis, human.link_pose(m.pelvis) * Eigen::Vector3d(0, 0, p.height_m),
                         force, Eigen::Vector3d::Zero());
      push += force;
    }
    m.push_force += push / substeps;
    if (m.exo) {
      MultiBody& exo = *m.exo;
      // actuators: current-loop lag, torque and speed limits, Coulomb + viscous friction
      for (int i = 0; i < kExoJoints; ++i) {
        const ActuatorParams& ap = params_.actuators[i % 3];
        const int link = m.exo_joint[i];
        const double vi = exo.bullet().getJointVel(link);
        double applied = 0.0;
        if (m.measured[i]) {  // a bench actuator's measured output torque, as it is
          applied = std::isfinite(m.command[i]) ? m.command[i] : 0.0;
          m.actuator[i].reset();
        } else {
          applied = m.actuator[i].step(ap, m.command[i], vi, dt);
        }
        const double tm = m.measured[i] ? applied : m.actuator[i].driving_nm();
        exo.bullet().addJointTorque(link, applied);
        m.exo_torque_sum[i] += applied / substeps;
        m.exo_work += std::max(0.0, tm * vi) * dt;
      }
      for (const int link : m.exo_passive)
        exo.bullet().addJointTorque(link, -0.5 * exo.bullet().getJointVel(link));
      // cuffs: 6-D spring-dampers between the strapped frames, equal and opposite
      for (int c = 0; c < kCuffs; ++c) {
        const CuffDef& d = m.cuffs[c];
        const CuffParams& cp = params_.cuffs[c];
        const Eigen::Isometry3d th = human.link_pose(d.human_link);
        const Eigen::Isometry3d te = exo.link_pose(d.exo_link);
        const Eigen::Vector3d ph = th * d.human_local;
        const Eigen::Vector3d pe = te * d.exo_local;
        Eigen::Vector3d wh, vh, we, ve;
        human.link_velocity(d.human_link, wh, vh);
        exo.link_velocity(d.exo_link, we, ve);
        const Eigen::Vector3d vph = human.point_velocity(d.human_link, ph);
        const Eigen::Vector3d vpe = exo.point_velocity(d.exo_link, pe);
        const Eigen::AngleAxisd err(th.linear() * te.linear().transpose());
        const Eigen::Vector3d rot = err.angle() * err.axis();
        const Eigen::Vector3d f_exo =
            cp.k_translation_n_per_m * (ph - pe) + cp.d_translation_n_s_per_m * (vph - vpe);
        const Eigen::Vector3d t_exo =
            cp.k_rotation_nm_per_rad * rot + cp.d_rotation_nm_s_per_rad * (wh - we);
        // equal and opposite at one point, the midpoint, so the pair adds no spurious couple
        const Eigen::Vector3d mid = 0.5 * (ph + pe);
        exo.apply_wrench(d.exo_link, mid, f_exo, t_exo);
        human.apply_wrench(d.human_link, mid, -f_exo, -t_exo);
        m.cuff_sum[c].force_n += -f_exo / substeps;
        m.cuff_sum[c].torque_nm += -t_exo / substeps;
      }
    }
    m.world.step(dt);
    human.update_kinematics();
    if (m.exo) m.exo->update_kinematics();
    // ground reaction under the human's feet
    btDispatcher* disp = m.world.bullet().getDispatcher();
    for (int k = 0; k < disp->getNumManifolds(); ++k) {
      const btPersistentManifold* man = disp->getManifoldByIndexInternal(k);
      for (int f = 0; f < 2; ++f) {
        const btCollisionObject* foot = human.bullet().getLink(m.human_foot[f]).m_collider;
        if (man->getBody0() != foot && man->getBody1() != foot) continue;
        for (int c = 0; c < man->getNumContacts(); ++c) {
          const btManifoldPoint& pt = man->getContactPoint(c);
          const double fz = pt.getAppliedImpulse() / dt;
          const btVector3 p = pt.getPositionWorldOnB();
          m.foot_force[f] += fz / substeps;
          m.foot_moment[f] += Eigen::Vector2d(p.x(), p.y()) * fz / substeps;
        }
      }
    }
  }
  ++m.tick;
  time_s_ = static_cast<double>(m.tick) * dt_ctrl;
  m.load = m.foot_force;

  // --- truth
  truth.time_s = time_s_;
  truth.com_m = m.system_com();
  truth.com_velocity_mps = m.system_com_velocity();
  truth.dcm_m = truth.com_m.head<2>() + truth.com_velocity_mps.head<2>() / m.omega;
  const double fz = m.foot_force[0] + m.foot_force[1];
  truth.cop_m = fz > 1.0 ? Eigen::Vector2d((m.foot_moment[0] + m.foot_moment[1]) / fz)
                         : truth.com_m.head<2>();
  for (int i = 0; i < kHumanJoints; ++i)
    truth.human_q_rad[i] = human.bullet().getJointPos(m.human_joint[i]);
  truth.muscle_torque_nm = m.muscle;
  truth.cuff_on_human = m.cuff_sum;
  truth.exo_torque_nm = m.exo_torque_sum;
  truth.push_force_n = m.push_force;
  truth.pelvis_height_m = human.link_pose(m.pelvis).translation().z();
  truth.pelvis_rpy_rad = tilt(human.link_pose(m.pelvis).linear());
  truth.foot_contact = {m.foot_force[0] > 20.0, m.foot_force[1] > 20.0};
  truth.diverged = truth.diverged || !truth.com_m.allFinite() ||
                   !truth.com_velocity_mps.allFinite() || truth.pelvis_height_m > 3.0 ||
                   truth.com_velocity_mps.norm() > 50.0;
  truth.fell = truth.fell || truth.diverged ||
               !(truth.pelvis_height_m > params_.fall_height_fraction * stand_pelvis_z_);
  for (int f = 0; f < 2; ++f) {
    truth.foot_centre_m[f] = m.foot_centre(f) - m.origin;
  }
  truth.origin_m = m.origin;
  truth.exo_positive_work_j = m.exo_work;
  truth.human_step_phase = static_cast<int>(m.phase);
  truth.human_swing_leg = m.swing;
  truth.human_step_target_m = m.step_target - m.origin;

  // --- the exoskeleton's sensors
  sensors.tick += 1;
  sensors.time_s = time_s_;
  for (int f = 0; f < 2; ++f) {
    sensors.foot_force_n[f] = m.foot_force[f];
    sensors.foot_cop_m[f] = m.foot_force[f] > 1.0
                                ? Eigen::Vector2d(m.foot_moment[f] / m.foot_force[f])
                                : Eigen::Vector2d::Zero();
  }
  if (m.exo) {
    const MultiBody& exo = *m.exo;
    const SensorParams& sp = params_.sensors;
    const Eigen::Isometry3d back = exo.link_pose(-1);
    const Eigen::Vector3d imu = back * m.imu_local;
    const Eigen::Vector3d v = exo.point_velocity(-1, imu);
    Eigen::Vector3d w, vc;
    exo.link_velocity(-1, w, vc);
    const Eigen::Vector3d acc = (v - m.imu_velocity_prev) / dt_ctrl;
    m.imu_velocity_prev = v;
    const Eigen::Matrix3d rt = back.linear().transpose();
    sensors.accel_mps2 = rt * (acc + Eigen::Vector3d(0, 0, 9.81)) + sp.accel_bias_mps2;
    sensors.gyro_radps = rt * w + sp.gyro_bias_radps;
    for (int k = 0; k < 3; ++k) {
      sensors.accel_mps2[k] += sp.accel_noise_mps2 * m.normal(m.rng);
      sensors.gyro_radps[k] += sp.gyro_noise_radps * m.normal(m.rng);
    }
    const double res = 2.0 * M_PI / sp.encoder_counts_per_rev;
    for (int i = 0; i < kExoJoints; ++i) {
      const ActuatorParams& ap = params_.actuators[i % 3];
      const double qi = exo.bullet().getJointPos(m.exo_joint[i]);
      const double vi = exo.bullet().getJointVel(m.exo_joint[i]);
      truth.exo_q_rad[i] = qi;
      truth.exo_qdot_radps[i] = vi;
      sensors.q_rad[i] = std::round(qi / res) * res;
      sensors.qdot_radps[i] = vi + sp.velocity_noise_radps * m.normal(m.rng);
      const double motor = m.measured[i] ? m.exo_torque_sum[i] : m.actuator[i].motor_nm();
      sensors.motor_current_a[i] = motor / ap.torque_per_amp_nm_per_a;
      // flex/ext: a torque sensor at the output; abd/add: the torque the current implies
      sensors.tau_sensor_nm[i] =
          (i % 3 == 0) ? motor : m.exo_torque_sum[i] + ap.torque_sensor_noise_nm * m.normal(m.rng);
    }
  }
}

}  // namespace exo::sim
