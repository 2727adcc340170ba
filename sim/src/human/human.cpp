#include "exo/sim/human/human.hpp"

#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace exo::sim::human {
namespace {

constexpr double kG = 9.81;
constexpr double kPressM = 0.005;          // planted feet's references this far into the ground
constexpr double kUnloadedFraction = 0.2;  // a planted foot is the more unloaded below this ...
constexpr double kUnloadedTimeS = 0.05;    // ... as the CNS judges it over this time
constexpr double kWeightShiftMps = 0.1;    // a deliberate weight shift moves the CoM reference so

constexpr std::array<const char*, kLegJoints> kJointSuffix = {
    "hip_abd_add",   "hip_flex_ext",        "hip_rotation",
    "knee_flex_ext", "ankle_plantar_dorsi", "ankle_inv_ev"};

/// minimum-jerk progress 0 -> 1 over s in [0, 1]
double min_jerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
}

/// roll (about x), pitch (about y, + = leaning forward) and yaw of an orientation
Eigen::Vector3d tilt(const Eigen::Matrix3d& r) {
  return {std::atan2(-r(1, 2), r(2, 2)), std::atan2(r(0, 2), r(2, 2)),
          std::atan2(r(1, 0), r(0, 0))};
}

void set_leg(JointVec& q, int leg, const HumanLegAngles& a, double rotation) {
  const int b = leg * kLegJoints;
  q[b + kHipAbdAdd] = a.abd_add;
  q[b + kHipFlexExt] = a.flex_ext;
  q[b + kHipRotation] = rotation;
  q[b + kKnee] = a.knee;
  q[b + kAnklePlantarDorsi] = a.ankle_pd;
  q[b + kAnkleInvEv] = a.ankle_ie;
}

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

BalanceGains gains_for(const HumanParams& p, const Anthropometry& a, double body) {
  const double k = p.strength_scale * body;
  BalanceGains g;
  g.dcm_gain_across = p.ablation.cns_across_gain ? p.dcm_gain_across : 0.0;
  g.dcm_gain_along = p.dcm_gain_along;
  g.ankle_k_pd = k * p.joints[kAnklePlantarDorsi].k_intrinsic;
  g.ankle_k_ie = k * p.joints[kAnkleInvEv].k_intrinsic;
  g.ankle_b_pd = k * p.joints[kAnklePlantarDorsi].b_intrinsic;
  g.ankle_b_ie = k * p.joints[kAnkleInvEv].b_intrinsic;
  g.ankle_height_m = a.ankle_height;
  g.trunk_kp_nm_per_rad = body * p.trunk_kp_nm_per_rad;
  g.trunk_kd_nm_s_per_rad = body * p.trunk_kd_nm_s_per_rad;
  g.trunk_yaw_scale = p.trunk_yaw_scale;
  g.hip_strategy_max_nm = p.hip_strategy_fraction * k * p.joints[kHipFlexExt].tau_max_nm;
  g.hip_strategy_max_trunk_rad = p.hip_strategy_max_trunk_rad;
  g.hip_strategy_max_s = p.hip_strategy_max_s;
  return g;
}

int samples(double delay_s, double dt) { return static_cast<int>(std::lround(delay_s / dt)); }

}  // namespace

Human::Human(const HumanParams& params, const Subject& subject, World& world, MultiBody& body,
             double control_dt_s, std::uint64_t seed)
    : p_(params),
      anthro_(sim::anthropometry(subject)),
      body_scale_(subject.mass_kg / 67.7 * subject.height_m / 1.68),
      dt_(control_dt_s),
      body_(body),
      q_delay_(samples(params.reflex_delay_s, control_dt_s), JointVec{}),
      qd_delay_(samples(params.reflex_delay_s, control_dt_s), JointVec{}),
      cns_delay_(samples(params.cns_delay_s, control_dt_s), SensedBody{}),
      load_delay_(samples(params.load_delay_s, control_dt_s), std::array<double, 2>{}),
      cmp_history_(samples(params.cns_delay_s, control_dt_s) - 1, Eigen::Vector2d::Zero()),
      stepping_(params, anthro_.foot_length, anthro_.hip_half_width),
      balance_(gains_for(params, anthro_, body_scale_)),
      sway_rng_(seed ^ 0x5157a9b3c1d2e4f5ULL) {
  for (int leg = 0; leg < 2; ++leg) {
    const std::string side = leg == 0 ? "left_" : "right_";
    for (int g = 0; g < kLegJoints; ++g)
      joint_link_[leg * kLegJoints + g] = body.joint(side + kJointSuffix[g]);
    foot_link_[leg] = body.link(side + "foot");
    segment_link_[leg] = {body.link(side + "thigh"), body.link(side + "shank"), foot_link_[leg]};
    // the ankles' ranges of motion as Bullet joint-limit constraints (implicit): the foot is too
    // light about these axes for an explicit limit spring-damper at 0.5 ms (it blew up in falls)
    for (int g : {kAnklePlantarDorsi, kAnkleInvEv}) {
      const MuscleJoint& j = params.joints[g];
      world.own(std::make_unique<btMultiBodyJointLimitConstraint>(
          &body.bullet(), joint_link_[leg * kLegJoints + g], j.q_min_rad, j.q_max_rad));
    }
    // a shoe resists turning on the floor through its corners' friction (world.cpp)
  }
  if (params.implicit_damping) {
    for (int i = 0; i < kJoints; ++i) {
      damper_[i] = static_cast<JointDamper*>(
          world.own(std::make_unique<JointDamper>(&body.bullet(), joint_link_[i])));
    }
  }
  pelvis_ = body.link("pelvis");
}

Eigen::Vector2d Human::foot_centre(int foot) const {
  return (body_.link_pose(foot_link_[foot]) * Eigen::Vector3d(0.25 * anthro_.foot_length, 0, 0))
      .head<2>();
}

Sole Human::sole_at(const Held& h) const noexcept {
  Sole s;
  s.yaw_rad = h.yaw;
  s.centre = h.ankle.head<2>() + 0.25 * anthro_.foot_length * s.axis();
  s.half = Eigen::Vector2d(0.5 * anthro_.foot_length, 0.5 * anthro_.foot_width);
  return s;
}

Human::Held Human::held_now(int foot) const noexcept {
  const Eigen::Isometry3d pose = body_.link_pose(foot_link_[foot]);
  Held h;
  h.ankle = pose.translation();
  h.ankle.z() = anthro_.ankle_height;
  h.yaw = tilt(pose.linear()).z();
  return h;
}

Eigen::Vector2d Human::anchor(const Held& h) const noexcept {
  const double ahead = p_.stand_cop_ahead_of_ankle_m * anthro_.foot_length / (0.152 * 1.68);
  return h.ankle.head<2>() + ahead * Eigen::Vector2d(std::cos(h.yaw), std::sin(h.yaw));
}

LegFrames Human::leg_frames(int leg) const noexcept {
  LegFrames f;
  for (int k = 0; k < kLegJoints; ++k) {
    const int link = joint_link_[leg * kLegJoints + k];
    const Eigen::Isometry3d pose = body_.link_pose(link);
    f.origin[k] = pose.translation();
    f.axis[k] = pose.linear() * to_eigen(body_.bullet().getLink(link).getAxisTop(0));
  }
  for (int s = 0; s < kLegSegments; ++s) {
    const int link = segment_link_[leg][s];
    f.segment_com[s] = body_.link_com(link);
    f.segment_mass_kg[s] = body_.link_mass(link) + extra_leg_mass_[s];
  }
  return f;
}

Eigen::Isometry3d Human::posture_target(JointVec& q, double press_m) const noexcept {
  const double yaw = held_[0].yaw + 0.5 * wrap(held_[1].yaw - held_[0].yaw);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector2d xy = com_ref_ - pelvis_offset_;
  // as high as both feet allow with the standing knee flexion (lower for a long stance)
  const double l1 = anthro_.thigh_length, l2 = anthro_.shank_length;
  const double reach = std::sqrt(l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * std::cos(p_.stand_knee_rad));
  // as high as both feet reach with the standing knee flexion
  double z = 10.0;
  for (int f = 0; f < 2; ++f) {
    const double sd = f == 0 ? 1.0 : -1.0;
    const Eigen::Vector2d hip =
        xy + (r * Eigen::Vector3d(0, sd * anthro_.hip_half_width, 0)).head<2>();
    const double d = (held_[f].ankle.head<2>() - hip).norm();
    const double ankle_z = anthro_.ankle_height - press_m;
    z = std::min(z, ankle_z + std::sqrt(std::max(reach * reach - d * d, 0.5 * reach * reach)));
  }
  Eigen::Isometry3d pelvis = Eigen::Isometry3d::Identity();
  pelvis.linear() = r;
  pelvis.translation() = Eigen::Vector3d(xy.x(), xy.y(), z);
  for (int f = 0; f < 2; ++f) planted_from(pelvis, f, held_[f], press_m, q);
  return pelvis;
}

void Human::stand(const Stance& stance) {
  const Eigen::Vector2d left =
      stance.given ? stance.left_m : Eigen::Vector2d(0.0, anthro_.hip_half_width);
  const Eigen::Vector2d right =
      stance.given ? stance.right_m : Eigen::Vector2d(0.0, -anthro_.hip_half_width);
  const std::array<Eigen::Vector2d, 2> centre{left, right};
  for (int f = 0; f < 2; ++f) {
    held_[f].yaw = 0.0;
    held_[f].ankle = Eigen::Vector3d(centre[f].x() - 0.25 * anthro_.foot_length, centre[f].y(),
                                     anthro_.ankle_height);
  }
  com_ref_ = 0.5 * (anchor(held_[0]) + anchor(held_[1]));
  pelvis_offset_.setZero();
  // the pelvis placed so that the CoM is over com_ref (a few passes: the legs move the CoM)
  for (int pass = 0; pass < 4; ++pass) {
    JointVec q{};
    const Eigen::Isometry3d pelvis = posture_target(q, 0.0001);
    body_.set_root_pose(pelvis);
    for (int i = 0; i < kJoints; ++i) body_.bullet().setJointPos(joint_link_[i], q[i]);
    body_.update_kinematics();
    pelvis_offset_ = body_.com().head<2>() - pelvis.translation().head<2>();
    q_ref_ = q;
  }
  q_ref_prev_ = q_ref_;
}

void Human::carry(double system_mass_kg, const std::array<double, kLegSegments>& extra_leg_mass_kg,
                  const Senses& now) {
  mass_ = system_mass_kg;
  extra_leg_mass_ = extra_leg_mass_kg;
  JointVec q{};
  for (int i = 0; i < kJoints; ++i) q[i] = body_.bullet().getJointPos(joint_link_[i]);
  q_delay_.fill(q);
  qd_delay_.fill(JointVec{});
  SensedBody b;
  b.com_m = now.com_m;
  b.trunk_rpy_rad = tilt(body_.link_pose(pelvis_).linear());
  cns_delay_.fill(b);
  cmp_history_.fill(now.com_m.head<2>());
  load_delay_.fill({0.5 * mass_ * kG, 0.5 * mass_ * kG});
  pelvis_offset_ = now.com_m.head<2>() - body_.link_pose(pelvis_).translation().head<2>();
  first_tick_ = true;
}

bool Human::load_share_reached() const noexcept {
  if (!load_share_) return false;
  const Eigen::Vector2d a0 = anchor(held_[0]), a1 = anchor(held_[1]);
  return (com_ref_ - (a0 + *load_share_ * (a1 - a0))).norm() < 1e-9;
}

void Human::set_settling(bool settling) noexcept {
  if (settling_ && !settling) held_ = {held_now(0), held_now(1)};
  settling_ = settling;
}

void Human::leg_to(int leg, const Eigen::Vector3d& ankle_world, JointVec& q) const noexcept {
  leg_from(body_.link_pose(pelvis_), leg, ankle_world, q);
}

void Human::leg_from(const Eigen::Isometry3d& pelvis, int leg, const Eigen::Vector3d& ankle_world,
                     JointVec& q) const noexcept {
  const double sd = leg == 0 ? 1.0 : -1.0;
  const Eigen::Vector3d hip = pelvis * Eigen::Vector3d(0, sd * anthro_.hip_half_width, 0);
  const Eigen::Matrix3d r = pelvis.linear();
  const Eigen::Vector3d rpy = tilt(r);
  HumanLegAngles a;
  (void)human_leg_ik(anthro_, leg == 0 ? 1 : -1, r.transpose() * (ankle_world - hip), rpy.y(),
                     rpy.x(), a);
  set_leg(q, leg, a, 0.0);
}

void Human::planted_from(const Eigen::Isometry3d& pelvis, int leg, const Held& held, double press_m,
                         JointVec& q) const noexcept {
  const double sd = leg == 0 ? 1.0 : -1.0;
  const Eigen::Vector3d hip = pelvis * Eigen::Vector3d(0, sd * anthro_.hip_half_width, 0);
  Eigen::Vector3d ankle = held.ankle;
  ankle.z() = anthro_.ankle_height - press_m;
  const Eigen::Matrix3d r = pelvis.linear();
  const Eigen::Vector3d rpy = tilt(r);
  HumanLegAngles a;
  (void)human_leg_ik(anthro_, leg == 0 ? 1 : -1, r.transpose() * (ankle - hip), rpy.y(), rpy.x(),
                     a);
  set_leg(q, leg, a, sd * wrap(held.yaw - rpy.z()));
}

// A step beyond the swing leg's reach from the current pelvis height (the body rolls over the
// stance toes and the pelvis rises): the stance knee bends, with the hip and ankle by half as much
// each so that the shank and thigh keep their lean, until the swing target is within reach with
// the swing knee 15 degrees flexed; the bend grows over the first lunge_fraction of the swing.
void Human::lunge(double s) noexcept {
  const int swing = stepping_.swing_leg();
  const int st = 1 - swing;
  const Eigen::Vector2d target = stepping_.target();
  const Eigen::Vector3d a1(target.x() - 0.25 * anthro_.foot_length, target.y(),
                           anthro_.ankle_height);
  const Eigen::Isometry3d pp = body_.link_pose(pelvis_);
  const Eigen::Vector3d hip_sw =
      pp * Eigen::Vector3d(0, (swing == 0 ? 1.0 : -1.0) * anthro_.hip_half_width, 0);
  const double l1 = anthro_.thigh_length, l2 = anthro_.shank_length;
  const auto reach_at = [&](double knee) {
    return std::sqrt(l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * std::cos(knee));
  };
  const double reach = reach_at(15.0 * M_PI / 180.0);
  const double horiz = (a1.head<2>() - hip_sw.head<2>()).norm();
  const double z_ok =
      a1.z() + std::sqrt(std::max(reach * reach - horiz * horiz, 0.25 * reach * reach));
  const double dz = std::max(0.0, hip_sw.z() - z_ok);
  const double k0 = lunge_q0_[kKnee];
  const double d0 = reach_at(k0);
  const double d = std::max(d0 - dz, 0.7 * d0);
  const double c = std::clamp((d * d - l1 * l1 - l2 * l2) / (2.0 * l1 * l2), -1.0, 1.0);
  lunge_dk_ = std::max(lunge_dk_, std::max(0.0, std::acos(c) - k0));
  const double dk = lunge_dk_ * min_jerk(s / p_.lunge_fraction);
  for (int k = 0; k < kLegJoints; ++k) q_ref_[st * kLegJoints + k] = lunge_q0_[k];
  q_ref_[st * kLegJoints + kHipFlexExt] += 0.5 * dk;
  q_ref_[st * kLegJoints + kKnee] += dk;
  q_ref_[st * kLegJoints + kAnklePlantarDorsi] += 0.5 * dk;
}

// The leg the exo leads, or -1: a foot it has unloaded while the other carries the body, or a
// thigh whose cuff pulls it along the fall (in zero-torque the exo's inertia makes the cuffs pull
// against the fall instead)
int Human::exo_cue(const Senses& s, const Eigen::Vector2d& dcm) const noexcept {
  if (!s.exo) return -1;
  constexpr double kFollowCuffForceN = 20.0;
  const double weight = mass_ * kG;
  const std::array<double, 2>& load = load_delay_.delayed();
  const Eigen::Vector2d rel = dcm - 0.5 * (foot_centre(0) + foot_centre(1));
  const Eigen::Vector2d u =
      rel.norm() > 1e-9 ? Eigen::Vector2d(rel.normalized()) : Eigen::Vector2d::UnitX();
  int best = -1;
  double best_pull = kFollowCuffForceN;
  for (int leg = 0; leg < 2; ++leg) {
    if (load[leg] < 0.1 * weight && load[1 - leg] > 0.6 * weight) return leg;
    const double pull = s.thigh_cuff_force_n[leg].head<2>().dot(u);
    if (pull > best_pull) {
      best = leg;
      best_pull = pull;
    }
  }
  return best;
}

SensedBody Human::predicted(const SensedBody& delayed, double omega) const noexcept {
  SensedBody now = delayed;
  if (!p_.predict_over_delay) return now;
  Eigen::Vector2d c = delayed.com_m.head<2>(), v = delayed.com_velocity_mps.head<2>();
  const double w2 = omega * omega;
  cmp_history_.oldest_first([&](const Eigen::Vector2d& r) {
    v += dt_ * w2 * (c - r);  // semi-implicit Euler of c'' = omega^2 (c - r)
    c += dt_ * v;
  });
  now.com_m.head<2>() = c;
  now.com_velocity_mps.head<2>() = v;
  return now;
}

void Human::on_events(const StepEvents& ev, const Eigen::Vector2d& dcm) noexcept {
  if (ev.lift_off) {
    swing_contact_ = false;
    const int swing = stepping_.swing_leg();
    swing_ankle0_ = body_.link_pose(foot_link_[swing]).translation();
    for (int k = 0; k < kLegJoints; ++k) lunge_q0_[k] = q_ref_[(1 - swing) * kLegJoints + k];
    lunge_dk_ = 0.0;
  }
  if (ev.touchdown) {
    // B1: the new support, and the CoM reference inside it (3 cm in) nearest to the DCM
    const int landed = stepping_.landed_leg();
    held_[landed] = held_now(landed);
    // the landed leg's references start where it landed (no swing path pressing it against the
    // load), then move to the new posture at the posture rate; its load comes from the
    // distribution (B2)
    for (int k = 0; k < kLegJoints; ++k) {
      const int i = landed * kLegJoints + k;
      q_ref_[i] = body_.bullet().getJointPos(joint_link_[i]);
    }
    // the DCM now, as the CNS predicts it from its delayed view: run on from the stance CoP
    // over the delay (LIPM), as the step was planned
    const Eigen::Vector2d cop = balance_out_.cop;
    const Eigen::Vector2d now = cop + (dcm - cop) * std::exp(balance_out_.omega * p_.cns_delay_s);
    std::array<Sole, 2> soles{sole_at(held_[0]), sole_at(held_[1])};
    com_ref_ =
        SupportPolygon::of(soles.data(), 2, p_.sole_margin_m + p_.com_ref_margin_m).project(now);
  }
}

void Human::control(double time_s, const Senses& senses) noexcept {
  const double weight = mass_ * kG;
  // --- the delayed layers
  JointVec q{}, qd{};
  for (int i = 0; i < kJoints; ++i) {
    q[i] = body_.bullet().getJointPos(joint_link_[i]);
    qd[i] = body_.bullet().getJointVel(joint_link_[i]);
  }
  q_delay_.push(q);
  qd_delay_.push(qd);
  {
    SensedBody b;
    b.com_m = senses.com_m;
    b.com_velocity_mps = senses.com_velocity_mps;
    b.trunk_rpy_rad = tilt(body_.link_pose(pelvis_).linear());
    Eigen::Vector3d w, v;
    body_.link_velocity(pelvis_, w, v);
    b.trunk_rate_radps = w;
    cns_delay_.push(b);
  }
  load_delay_.push(senses.foot_load_n);
  const JointVec& qdel = q_delay_.delayed();
  const JointVec& qddel = qd_delay_.delayed();
  const SensedBody& cns = cns_delay_.delayed();
  const std::array<double, 2>& load = load_delay_.delayed();
  const double omega = std::sqrt(kG / std::max(cns.com_m.z(), 0.3));
  const Eigen::Vector2d dcm = cns.com_m.head<2>() + cns.com_velocity_mps.head<2>() / omega;

  // --- the feet: a loaded foot is held where it is (an unloaded one where it was last loaded)
  const Phase before = stepping_.phase();
  for (int f = 0; f < 2; ++f) {
    const bool swinging = before == Phase::kSwing && f == stepping_.swing_leg();
    if (!swinging && load[f] > 0.2 * weight) held_[f] = held_now(f);
  }

  // --- stepping (B5)
  StepInput in;
  in.time_s = time_s;
  in.dcm = dcm;
  in.com = cns.com_m.head<2>();
  in.com_velocity = cns.com_velocity_mps.head<2>();
  in.omega = omega;
  for (int f = 0; f < 2; ++f) {
    const bool swinging = before == Phase::kSwing && f == stepping_.swing_leg();
    in.soles[f] = sole_at(swinging ? held_now(f) : held_[f]);
  }
  in.load_n = load;
  in.weight_n = weight;
  in.cued_leg = exo_cue(senses, dcm);
  in.enabled = p_.stepping && !settling_;
  const StepEvents ev = stepping_.update(in);
  on_events(ev, dcm);
  const Phase phase = stepping_.phase();
  const int swing = stepping_.swing_leg();

  // --- B1: the CoM reference moves to the middle of the foot line while standing
  const std::array<Eigen::Vector2d, 2> anchors{anchor(held_[0]), anchor(held_[1])};
  if (phase == Phase::kStand) {
    // a commanded load share (T4's hook) is a deliberate weight shift, at kWeightShiftMps
    const bool shift = load_share_.has_value();
    const Eigen::Vector2d goal =
        shift ? Eigen::Vector2d(anchors[0] + *load_share_ * (anchors[1] - anchors[0]))
              : Eigen::Vector2d(0.5 * (anchors[0] + anchors[1]));
    const Eigen::Vector2d to = goal - com_ref_;
    const double step = (shift ? kWeightShiftMps : p_.com_ref_speed_mps) * dt_;
    com_ref_ += to.norm() > step ? Eigen::Vector2d(to * (step / to.norm())) : to;
  }

  // --- references: the posture of the planted legs from the targets, rate-limited; the swing
  // leg on its path from the pelvis as it is
  if (phase == Phase::kSwing) {
    const double s = stepping_.swing_progress(time_s);
    const Eigen::Vector2d target = stepping_.target();
    // reaching the ground with zero speed at the planned end, then pressing down slowly (10 cm/s)
    // until the foot takes load: a landing, not an impact
    const Eigen::Vector3d a1(target.x() - 0.25 * anthro_.foot_length, target.y(),
                             anthro_.ankle_height);
    Eigen::Vector3d path = swing_ankle0_ + (a1 - swing_ankle0_) * min_jerk(s);
    const double sc = std::clamp(s, 0.0, 1.0);
    path.z() += p_.swing_clearance_m * 16.0 * sc * sc * (1.0 - sc) * (1.0 - sc);
    if (s > 1.0) path.z() -= 0.1 * (s - 1.0) * p_.swing_duration_s;
    // once the foot has touched the ground it is not lifted again (a cutaneous reflex)
    if (s > 0.5 && senses.foot_load_n[swing] > 0.05 * weight) swing_contact_ = true;
    if (swing_contact_) path.z() = std::min(path.z(), anthro_.ankle_height);
    leg_to(swing, path, q_ref_);
    if (p_.lunge_fraction > 0.0) lunge(s);
  } else {
    JointVec target = q_ref_;
    pelvis_target_ = posture_target(target, kPressM).translation();
    const double step = p_.posture_rate_radps * dt_;
    for (int i = 0; i < kJoints; ++i) q_ref_[i] += std::clamp(target[i] - q_ref_[i], -step, step);
    // a planted foot the body has rolled off stays where it is: as its load falls, its leg's
    // references put it there (resting on the ground, not pressed) from the pelvis as it is, not
    // from the pelvis target (that would carry the foot along with the pelvis); its load comes
    // back through the -J^T w of B3 when the distribution gives it a share
    for (int f = 0; f < 2; ++f) {
      const double w_now = std::clamp(1.0 - load[f] / (kUnloadedFraction * weight), 0.0, 1.0);
      unloaded_[f] += (1.0 - std::exp(-dt_ / kUnloadedTimeS)) * (w_now - unloaded_[f]);
      if (unloaded_[f] <= 1e-3) continue;
      JointVec here = q_ref_;
      planted_from(body_.link_pose(pelvis_), f, held_[f], 0.0, here);
      for (int k = 0; k < kLegJoints; ++k) {
        const int i = f * kLegJoints + k;
        q_ref_[i] += unloaded_[f] * (here[i] - q_ref_[i]);
      }
    }
  }

  // --- B2/B4: the ground wrench, split over the feet that are down
  BalanceTask task;
  for (int f = 0; f < 2; ++f) {
    task.soles[f] = sole_at(held_[f]).shrunk(p_.sole_margin_m);
    task.anchors[f] = anchors[f];
  }
  task.dcm_ref = com_ref_;
  task.trunk_through_cop = p_.ablation.trunk_cop;
  switch (phase) {
    case Phase::kStand:
      if (load_share_ &&
          (com_ref_ - (anchors[0] + *load_share_ * (anchors[1] - anchors[0]))).norm() < 1e-9)
        task.max_share = {1.0 - *load_share_, *load_share_};
      break;
    case Phase::kPrepare:
      task.cmp = BalanceTask::Cmp::kHoldDcm;
      task.max_share[swing] = stepping_.unload_cap(time_s);
      task.hip_strategy_allowed = false;
      break;
    case Phase::kSwing: {
      task.cmp = BalanceTask::Cmp::kHoldDcm;
      task.support[swing] = false;
      task.hip_strategy_allowed = false;  // the step catches the DCM; the trunk stays upright
      // the swing hip's torque turns the pelvis too: the stance side makes up for it
      std::array<double, kLegJoints> swing_tau{};
      for (int k = 0; k < kLegJoints; ++k) swing_tau[k] = muscle_mean_[swing * kLegJoints + k];
      task.extra_trunk_moment_nm = hip_torque_vector(leg_frames(swing), swing_tau);
      break;
    }
    case Phase::kLoadAccept:
      break;
  }
  if (!p_.ablation.load_unload && task.support[0] && task.support[1]) task.max_share = {0.5, 0.5};
  // sway: motor noise on the CMP the CNS asks for (Ornstein-Uhlenbeck, seeded), so that quiet
  // standing sways as people do
  if (p_.sway_cmp_ap_m > 0.0 || p_.sway_cmp_ml_m > 0.0) {
    const double a = std::exp(-dt_ / p_.sway_time_s);
    const double b = std::sqrt(1.0 - a * a);
    sway_.x() = a * sway_.x() + b * p_.sway_cmp_ap_m * sway_normal_(sway_rng_);
    sway_.y() = a * sway_.y() + b * p_.sway_cmp_ml_m * sway_normal_(sway_rng_);
    const double heading = cns.trunk_rpy_rad.z();
    task.cmp_offset = Eigen::Rotation2Dd(heading) * sway_;
  }
  balance_.update(predicted(cns, omega), task, mass_, dt_, balance_out_);
  cmp_history_.push(balance_out_.cmp_effective);

  // --- B3: joint torques of each leg, -J^T w + g(q). A planted foot's ground force carries at
  // least its own leg (a foot the body has rolled off rests on the ground, it does not hover)
  std::array<LegFrames, 2> frames{leg_frames(0), leg_frames(1)};
  std::array<double, 2> leg_weight{};
  double planted_weight = 0.0;
  for (int leg = 0; leg < 2; ++leg) {
    for (double m : frames[leg].segment_mass_kg) leg_weight[leg] += m * kG;
    if (task.support[leg]) planted_weight += leg_weight[leg];
  }
  const double body_share =
      std::max(0.0, balance_out_.force_n.z() - planted_weight) / balance_out_.force_n.z();
  for (int leg = 0; leg < 2; ++leg) {
    const FootWrench& w = balance_out_.feet[leg];
    std::array<double, kLegJoints> tau{};
    if (p_.ablation.gravity_feedforward) {
      Eigen::Vector3d force = w.force_n;
      if (task.support[leg]) force.z() = body_share * force.z() + leg_weight[leg];
      leg_torques(frames[leg], force, w.cop_m, w.free_moment_nm, tau);
    }
    if (!p_.ablation.trunk_cop) {
      // version 1's trunk control through the stance hips, by load share
      for (int k = 0; k < 3; ++k)
        tau[k] -= w.share * frames[leg].axis[k].dot(balance_out_.trunk_moment_nm);
    }
    for (int k = 0; k < kLegJoints; ++k) u_cns_[leg * kLegJoints + k] = tau[k];
  }

  // --- activation of the delayed reflex and CNS layers
  for (int i = 0; i < kJoints; ++i) {
    const MuscleJoint& j = p_.joints[i % kLegJoints];
    const double e =
        body_scale_ * (-j.k_reflex * (qdel[i] - q_ref_[i]) - j.b_reflex * qddel[i]) + u_cns_[i];
    activation_[i] += (1.0 - std::exp(-dt_ / p_.activation_time_s)) * (e - activation_[i]);
  }
  // co-contraction: up as a step is prepared, down over cocontraction_ramp_s after touchdown
  const bool stepping_now = phase == Phase::kPrepare || phase == Phase::kSwing;
  const double span = std::max(p_.cocontraction_scale - 1.0, 0.0);
  if (stepping_now) {
    cocontraction_ = std::min(p_.cocontraction_scale, cocontraction_ + span * dt_ / p_.prepare_s);
  } else {
    cocontraction_ = std::max(1.0, cocontraction_ - span * dt_ / p_.cocontraction_ramp_s);
  }
  for (int i = 0; i < kJoints; ++i) {
    // clamped: a reference that jumps is not a velocity to follow
    qd_ref_[i] = first_tick_ ? 0.0 : std::clamp((q_ref_[i] - q_ref_prev_[i]) / dt_, -3.0, 3.0);
    q_ref_prev_[i] = q_ref_[i];
  }
  first_tick_ = false;
  muscle_mean_.fill(0.0);
}

void Human::apply_muscles(int substeps) noexcept {
  const double k = p_.strength_scale * body_scale_;
  for (int i = 0; i < kJoints; ++i) {
    const MuscleJoint& j = p_.joints[i % kLegJoints];
    const int link = joint_link_[i];
    const double qi = body_.bullet().getJointPos(link);
    const double vi = body_.bullet().getJointVel(link);
    // both legs co-contract during a step (hips and knee; the ankles stay compliant), stiffer
    // with the damping ratio kept
    // the swing leg further: it follows its path (HUMAN_MODEL.md B5)
    const bool stiff = i % kLegJoints <= kKnee;
    const bool swinging =
        stepping_.phase() == Phase::kSwing && i / kLegJoints == stepping_.swing_leg();
    const double scale = swinging ? p_.swing_stiffness_scale : cocontraction_;
    const double ks = stiff ? scale : 1.0;
    const double bs = stiff ? std::sqrt(scale) : 1.0;
    const double strength = k * j.tau_max_nm;
    const double b = k * bs * j.b_intrinsic;
    double tau = 0.0;
    if (JointDamper* d = damper_[i]; d && b > 0.0) {
      // the damping in the solver, and the strength's bound with it. The rest (stiffness and
      // activation) is applied within the strength, and what it has beyond goes into the row as
      // a shift of the velocity it damps toward; the row bounded to what the strength leaves. So
      // the sum is the explicit one's, clamp(raw + b (v_ref - v), +-strength), with v at the
      // step's end, and no torque beyond the strength is applied to be cancelled in the solver.
      const double raw = -k * ks * j.k_intrinsic * (qi - q_ref_[i]) + activation_[i];
      tau = std::clamp(raw, -strength, strength);
      d->set(b, qd_ref_[i] + (raw - tau) / b, -strength - tau, strength - tau);
    } else {
      if (d) d->set(0.0, 0.0, 0.0, 0.0);
      tau = std::clamp(
          -k * ks * j.k_intrinsic * (qi - q_ref_[i]) - b * (vi - qd_ref_[i]) + activation_[i],
          -strength, strength);
    }
    const bool implicit_limit = i % kLegJoints >= kAnklePlantarDorsi;  // constraints, see above
    if (!implicit_limit && qi > j.q_max_rad)
      tau -=
          p_.limit_stiffness_nm_per_rad * (qi - j.q_max_rad) + p_.limit_damping_nm_s_per_rad * vi;
    if (!implicit_limit && qi < j.q_min_rad)
      tau -=
          p_.limit_stiffness_nm_per_rad * (qi - j.q_min_rad) + p_.limit_damping_nm_s_per_rad * vi;
    body_.bullet().addJointTorque(link, tau);
    muscle_mean_[i] += tau / substeps;
  }
}

void Human::after_substep(int substeps) noexcept {
  for (int i = 0; i < kJoints; ++i)
    if (JointDamper* d = damper_[i]) muscle_mean_[i] += d->torque_nm() / substeps;
}

}  // namespace exo::sim::human
