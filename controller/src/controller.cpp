#include "exo/controller/controller.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "exo/controller/lipm.hpp"

namespace exo::controller {
namespace {

// Only the channels the controller uses: a back-end may report NaN for a sensor that is not there
// (the hip abd/add torque sensor, motor currents).
bool finite_frame(const SensorFrame& s, const ImpedanceParams& p) noexcept {
  bool ok = s.accel_mps2.allFinite() && s.gyro_radps.allFinite();
  for (int i = 0; i < kJoints; ++i) {
    ok = ok && std::isfinite(s.q_rad[i]) && std::isfinite(s.qdot_radps[i]);
    if (p.has_torque_sensor[i % kJointsPerLeg] && p.torque_loop_kp[i % kJointsPerLeg] != 0.0) {
      ok = ok && std::isfinite(s.tau_sensor_nm[i]);
    }
  }
  return ok && std::isfinite(s.foot_force_n[0]) && std::isfinite(s.foot_force_n[1]);
}

LegAngles leg_angles(const JointArray& q, Leg leg) noexcept {
  const std::size_t i = joint_index(leg, LegJoint::kHipAbdAdd);
  return {q[i], q[i + 1], q[i + 2]};
}

}  // namespace

const char* to_string(Mode mode) noexcept {
  switch (mode) {
    case Mode::kCalibrating:
      return "calibrating";
    case Mode::kZeroTorque:
      return "zero_torque";
    case Mode::kRecoveryStep:
      return "recovery_step";
  }
  return "unknown";
}

const char* to_string(Reason reason) noexcept {
  switch (reason) {
    case Reason::kStartup:
      return "startup";
    case Reason::kCalibrationDone:
      return "calibration_done";
    case Reason::kBalanceLoss:
      return "balance_loss";
    case Reason::kTouchdown:
      return "touchdown";
    case Reason::kStepTimeout:
      return "step_timeout";
    case Reason::kInvalidSensor:
      return "invalid_sensor";
    case Reason::kNoLiftOff:
      return "no_lift_off";
  }
  return "unknown";
}

Controller::Controller(const ControllerConfig& config)
    : config_(config),
      dt_(config.dt_s()),
      omega_(lipm_omega(config.gravity_m_per_s2, config.com_height_m)),
      attitude_(config.attitude),
      com_(ComEstimatorParams{config.com_height_m, config.com_velocity_cutoff_hz}),
      legs_com_(ComEstimatorParams{config.com_height_m, config.com_velocity_cutoff_hz}),
      detector_(config.balance),
      swing_(config.swing) {
  reset();
}

void Controller::reset() noexcept {
  attitude_ = AttitudeFilter(config_.attitude);
  com_.reset();
  legs_com_.reset();
  anchor_ = 0;
  detector_.reset();
  qp_.reset();
  mode_ = Mode::kCalibrating;
  reason_ = Reason::kStartup;
  transitions_ = 0;
  invalid_frames_ = 0;
  qp_invalid_ = 0;
  ik_clamped_ = 0;
  ankle_sum_m_ = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  calibration_count_ = 0;
  support_centre_m_.setZero();
  hold_off_s_ = 0.0;
  step_active_ = false;
  user_lifted_ = {false, false};
  plan_ = StepPlan{};
  q_des_.fill(0.0);
  qdot_des_.fill(0.0);
}

void Controller::transition(Mode mode, Reason reason, ControllerStatus& status) noexcept {
  mode_ = mode;
  reason_ = reason;
  ++transitions_;
  status.mode = mode;
  status.reason = reason;
}

TickResult Controller::tick(const SensorFrame& s, JointCommand& command,
                            ControllerStatus& status) noexcept {
  if (!finite_frame(s, config_.impedance)) {
    ++invalid_frames_;
    command.tau_desired_nm.fill(0.0);
    command.tau_command_nm.fill(0.0);
    command.current_command_a.fill(0.0);
    if (step_active_) end_step(Reason::kInvalidSensor, status);
    fill_status(ImpedanceStatus::kInvalidInput, status);
    return TickResult::kInvalidSensor;
  }

  // attitude and leg kinematics
  (void)attitude_.update(s.gyro_radps, s.accel_mps2, dt_);
  tilt_ = attitude_.tilt();
  for (int l = 0; l < kLegs; ++l) {
    const Leg leg = static_cast<Leg>(l);
    fk_trunk_m_[l] = leg_fk(config_.legs, leg, leg_angles(s.q_rad, leg));
    ankle_rel_m_[l] = tilt_ * fk_trunk_m_[l];
  }

  // feet in the world: during calibration relative to their midpoint (the origin); during a step
  // the swing foot follows the stance foot through the legs' kinematics; otherwise they stay put
  if (mode_ == Mode::kCalibrating) {
    const Eigen::Vector3d mid = 0.5 * (ankle_rel_m_[0] + ankle_rel_m_[1]);
    for (int l = 0; l < kLegs; ++l) {
      ankle_m_[l] = (ankle_rel_m_[l] - mid).head<2>();
      ankle_sum_m_[l] += ankle_m_[l];
    }
    ++calibration_count_;
    support_centre_m_ = Eigen::Vector2d(config_.foot_centre_forward_m, 0.0);
  } else {
    if (uses_legs()) update_anchor(s);
    if (step_active_ && !plan_.waiting) {
      const int sw = static_cast<int>(plan_.swing_leg);
      const int st = 1 - sw;
      ankle_m_[sw] = ankle_m_[st] + (ankle_rel_m_[sw] - ankle_rel_m_[st]).head<2>();
    } else {
      track_user_steps(s);
    }
  }
  // CoM (paper III-B: the rigid pendulum over the stance foot, or over the centre of both feet in
  // double support; or the pelvis through the legs' kinematics; or both), DCM (eq. 2)
  if (uses_legs()) legs_com_.update_point(pelvis_from_feet(), dt_);
  if (uses_pendulum()) com_.update(attitude_.roll(), attitude_.pitch(), pendulum_base(), dt_);
  dcm_m_ = dcm(plan_com().com(), plan_com().velocity(), omega_);
  // fused: the pendulum's DCM detects (it moves first), the legs' plans
  const Eigen::Vector2d detect_dcm =
      config_.com_model == ComModel::kFused ? dcm(com_.com(), com_.velocity(), omega_) : dcm_m_;
  const DetectorState detector = detector_.update(detect_dcm - support_centre_m_);

  // mode logic
  switch (mode_) {
    case Mode::kCalibrating:
      if (detector != DetectorState::kCalibrating) {
        for (int l = 0; l < kLegs; ++l) ankle_m_[l] = ankle_sum_m_[l] / calibration_count_;
        support_centre_m_ = feet_centre();
        transition(Mode::kZeroTorque, Reason::kCalibrationDone, status);
      }
      break;
    case Mode::kZeroTorque:
      if (hold_off_s_ > 0.0) {
        hold_off_s_ -= dt_;
      } else if (detector == DetectorState::kBalanceLost) {
        start_step(s, status);
      }
      break;
    case Mode::kRecoveryStep:
      if (plan_.waiting) {
        wait_for_lift_off(s, status);
        break;
      }
      plan_.elapsed_s += dt_;
      update_step();
      {
        const int sw = static_cast<int>(plan_.swing_leg);
        // touchdown is the swing foot loaded again after it has lifted. A foot the user has not
        // taken off the ground by then is a step the user does not take: the exo lets go rather
        // than drag a loaded leg
        if (s.foot_force_n[sw] < config_.step.liftoff_force_n) plan_.lifted = true;
        const bool contact = s.foot_force_n[sw] >= config_.step.touchdown_force_n;
        const bool late = plan_.elapsed_s >= config_.step.touchdown_min_fraction * plan_.duration_s;
        if (late && !plan_.lifted) {
          end_step(Reason::kNoLiftOff, status);
        } else if (contact && late) {
          end_step(Reason::kTouchdown, status);
        } else if (plan_.elapsed_s >= plan_.duration_s + config_.step.touchdown_timeout_s) {
          end_step(Reason::kStepTimeout, status);
        }
      }
      break;
  }

  // desired joint state: the swing leg follows the spline through the IK; everything else is
  // transparent (its desired state is the measured one, with stiffness 0)
  q_des_ = s.q_rad;
  qdot_des_ = s.qdot_radps;
  std::array<bool, kLegs> assisted{false, false};
  ik_status_ = IkStatus::kOk;
  if (step_active_ && !plan_.waiting) {
    const Leg sw = plan_.swing_leg;
    const int isw = static_cast<int>(sw);
    const int ist = 1 - isw;
    const FootState foot = swing_.eval(plan_.elapsed_s);
    swing_desired_m_ = foot.p;
    // target relative to the stance ankle in world axes, then into the trunk frame
    const Eigen::Vector3d rel(foot.p.x() - ankle_m_[ist].x(), foot.p.y() - ankle_m_[ist].y(),
                              foot.p.z());
    const Eigen::Vector3d target = fk_trunk_m_[ist] + tilt_.transpose() * rel;
    IkResult ik = leg_ik(config_.legs, sw, target);
    ik_status_ = ik.status;
    if (ik.status != IkStatus::kInvalidInput) {
      // the IK's reach is clamped; the range of motion is clamped here, and flagged the same way
      for (int k = 0; k < kJointsPerLeg; ++k) {
        const double q = std::clamp(ik.q[k], config_.impedance.min_position_rad[k],
                                    config_.impedance.max_position_rad[k]);
        if (q != ik.q[k]) ik_status_ = IkStatus::kClamped;
        ik.q[k] = q;
      }
      if (ik_status_ == IkStatus::kClamped) ++ik_clamped_;
      const Eigen::Matrix3d j = leg_jacobian(config_.legs, sw, ik.q);
      Eigen::Vector3d qdot = Eigen::Vector3d::Zero();
      if (std::abs(j.determinant()) > 1e-9) qdot = j.inverse() * (tilt_.transpose() * foot.v);
      const std::size_t i0 = joint_index(sw, LegJoint::kHipAbdAdd);
      for (int k = 0; k < kJointsPerLeg; ++k) {
        q_des_[i0 + k] = ik.q[k];
        qdot_des_[i0 + k] = qdot[k];
      }
      assisted[isw] = true;
    }
  }
  const ImpedanceStatus imp = impedance_control(config_.impedance, assisted, q_des_, qdot_des_,
                                                s.q_rad, s.qdot_radps, s.tau_sensor_nm, command);

  fill_status(imp, status);
  return TickResult::kOk;
}

void Controller::fill_status(ImpedanceStatus impedance, ControllerStatus& status) const noexcept {
  const Eigen::Vector2d centre_offset(config_.foot_centre_forward_m, 0.0);
  status.mode = mode_;
  status.reason = reason_;
  status.transitions = transitions_;
  status.roll_rad = attitude_.roll();
  status.pitch_rad = attitude_.pitch();
  status.com_m = plan_com().com();
  status.com_velocity_mps = plan_com().velocity();
  status.dcm_m = dcm_m_;
  status.support_centre_m = support_centre_m_;
  for (int l = 0; l < kLegs; ++l) status.foot_centre_m[l] = ankle_m_[l] + centre_offset;
  status.detector = detector_.state();
  status.balance_distance2 = detector_.distance2();
  status.balance_threshold = detector_.trigger_threshold();
  status.balance_mean_m = detector_.mean();
  const Eigen::Matrix2d& cov = detector_.covariance();
  status.balance_covariance_m2 = {cov(0, 0), cov(0, 1), cov(1, 1)};
  status.step_active = step_active_;
  status.plan = plan_;
  status.swing_foot_desired_m = step_active_ ? swing_desired_m_ : Eigen::Vector3d::Zero();
  status.q_desired_rad = q_des_;
  status.qdot_desired_radps = qdot_des_;
  status.ik_status = ik_status_;
  status.impedance_status = impedance;
  status.invalid_sensor_frames = invalid_frames_;
  status.qp_invalid_solves = qp_invalid_;
  status.ik_clamped_ticks = ik_clamped_;
}

void Controller::start_step(const SensorFrame& s, ControllerStatus& status) noexcept {
  const Leg sw = choose_swing_leg(config_.step, dcm_m_ - support_centre_m_, s.foot_force_n);
  plan_ = StepPlan{};
  plan_.swing_leg = sw;
  plan_.elapsed_s = 0.0;
  qp_.reset();
  step_active_ = true;
  transition(Mode::kRecoveryStep, Reason::kBalanceLoss, status);
  if (config_.step.start == StepConfig::Start::kLiftOff) {
    // armed: the person's own lift-off starts the step (a foot already up starts it now)
    plan_.waiting = true;
    wait_for_lift_off(s, status);
    return;
  }
  // from now on the body pivots over the stance foot
  rebase_com();
  update_step();
}

// start: lift_off. The step begins with the leg the person unloads (its foot below
// unloading_force_n, by default liftoff_force_n: it lifts, while the other carries the body), its
// clock and plan from that moment; the exo stays transparent until then. A person who has not
// begun lead_after_s after the detection gets the exo's lead (if below lift_off_wait_s); none by
// lift_off_wait_s lets the step go (no_lift_off).
void Controller::wait_for_lift_off(const SensorFrame& s, ControllerStatus& status) noexcept {
  // the less loaded foot (the preferred one on a tie), once it is being unloaded while the other
  // carries the body
  const std::array<double, kLegs>& f = s.foot_force_n;
  const int l = f[0] == f[1] ? static_cast<int>(config_.step.preferred_leg) : (f[0] < f[1] ? 0 : 1);
  if (s.foot_force_n[l] < config_.step.unloading_force_n &&
      s.foot_force_n[1 - l] >= config_.step.touchdown_force_n) {
    plan_.waiting = false;
    plan_.swing_leg = static_cast<Leg>(l);
    plan_.lifted = s.foot_force_n[l] < config_.step.liftoff_force_n;
    plan_.elapsed_s = 0.0;
    rebase_com();
    update_step();
    return;
  }
  plan_.waited_s += dt_;
  if (plan_.waited_s >= config_.step.lead_after_s &&
      config_.step.lead_after_s < config_.step.lift_off_wait_s) {
    // the person is late: the exo leads, as at a detection start, from the DCM of now
    plan_.waiting = false;
    plan_.swing_leg = choose_swing_leg(config_.step, dcm_m_ - support_centre_m_, s.foot_force_n);
    plan_.elapsed_s = 0.0;
    rebase_com();
    update_step();
    return;
  }
  if (plan_.waited_s > config_.step.lift_off_wait_s) end_step(Reason::kNoLiftOff, status);
}

void Controller::update_step() noexcept {
  const int sw = static_cast<int>(plan_.swing_leg);
  const int st = 1 - sw;
  const Eigen::Vector2d centre_offset(config_.foot_centre_forward_m, 0.0);
  const bool first = plan_.elapsed_s == 0.0;
  plan_.remaining_s = plan_.duration_s - plan_.elapsed_s;
  if (!first && (plan_.frozen || plan_.remaining_s <= config_.step.min_remaining_s)) {
    plan_.frozen = true;
    return;
  }
  // re-solve the QP with the current DCM and the remaining time (Sec. II-C)
  StepContext ctx;
  ctx.dcm_m = dcm_m_;
  ctx.support_centre_m = support_centre_m_;
  ctx.stance_centre_m = ankle_m_[st] + centre_offset;
  if (first) swing_start_ankle_m_ = ankle_m_[sw];
  ctx.swing_start_m = swing_start_ankle_m_ + centre_offset;
  ctx.swing_leg = plan_.swing_leg;
  ctx.elapsed_s = plan_.elapsed_s;
  const StepQpProblem problem = make_step_problem(config_.step, omega_, ctx);
  StepQpSolution solution;
  qp_.solve(problem, solution);
  if (solution.status != QpStatus::kOptimal) ++qp_invalid_;
  plan_.cop_target_m = solution.cop;
  plan_.offset_m = solution.offset;
  plan_.sigma = solution.sigma;
  plan_.duration_s = step_duration_from_sigma(omega_, solution.sigma, plan_.elapsed_s);
  plan_.remaining_s = plan_.duration_s - plan_.elapsed_s;
  plan_.qp_status = solution.status;
  plan_.overdue = problem.sigma_max <= problem.sigma_min && plan_.elapsed_s > 0.0;
  plan_.active = solution.active;
  plan_.equality_residual = solution.equality_residual;
  const Eigen::Vector2d target = solution.cop - centre_offset;
  if (first) {
    swing_.start(swing_start_ankle_m_, target, plan_.duration_s);
  } else if ((target - swing_target_ankle_m_).cwiseAbs().maxCoeff() > 1e-9 ||
             std::abs(plan_.duration_s - swing_.duration()) > 1e-9) {
    if (!swing_.replan(plan_.elapsed_s, target, plan_.duration_s)) {
      plan_.frozen = true;  // too close to touchdown for a new spline: keep the last one
    }
  }
  swing_target_ankle_m_ = target;
}

// A foot the user lifts outside a recovery step (its own step, in zero-torque) follows the loaded
// one through the legs' kinematics, as a swing foot does during a recovery step; when it is loaded
// again, the support is the new pair of feet.
void Controller::track_user_steps(const SensorFrame& s) noexcept {
  for (int l = 0; l < kLegs; ++l) {
    const int o = 1 - l;
    if (s.foot_force_n[l] < config_.step.liftoff_force_n &&
        s.foot_force_n[o] >= config_.step.touchdown_force_n) {
      ankle_m_[l] = ankle_m_[o] + (ankle_rel_m_[l] - ankle_rel_m_[o]).head<2>();
      user_lifted_[l] = true;
    } else if (user_lifted_[l] && s.foot_force_n[l] >= config_.step.touchdown_force_n) {
      user_lifted_[l] = false;
      // the pendulum's estimate moves with its base at the next update (ComEstimator::update)
      support_centre_m_ = feet_centre();
    }
  }
}

// The legs' estimate takes one foot as fixed on the ground, the anchor: the stance foot of a
// recovery step, otherwise the foot that carries most of the load (over 2/3 of both, so that the
// load's oscillation at an impact does not toggle it). The pelvis is reached from the anchor alone:
// averaging both feet by their loads turned any disagreement of the two (a foot that slid, the
// cuffs' give) into a velocity as the load swung between them (the DCM 1.33 m off within 0.1 s of
// a touchdown). On a change of anchor the new one is put where the old one's kinematics see it,
// so the estimate stays continuous.
void Controller::update_anchor(const SensorFrame& s) noexcept {
  constexpr double kAnchorShare = 2.0 / 3.0;
  int next = anchor_;
  if (step_active_ && !plan_.waiting) {
    next = 1 - static_cast<int>(plan_.swing_leg);
  } else {
    const double fa = std::max(s.foot_force_n[anchor_], 0.0);
    const double fo = std::max(s.foot_force_n[1 - anchor_], 0.0);
    if (fo >= config_.step.touchdown_force_n && fo > kAnchorShare * (fa + fo)) next = 1 - anchor_;
  }
  if (next != anchor_) {
    ankle_m_[next] = ankle_m_[anchor_] + (ankle_rel_m_[next] - ankle_rel_m_[anchor_]).head<2>();
    anchor_ = next;
  }
}

// The pelvis centre (the legs' kinematic origin, paper eq. IK) in the world, from the anchor ankle
// back up its leg.
Eigen::Vector2d Controller::pelvis_from_feet() const noexcept {
  return ankle_m_[anchor_] - ankle_rel_m_[anchor_].head<2>();
}

Eigen::Vector2d Controller::feet_centre() const noexcept {
  return 0.5 * (ankle_m_[0] + ankle_m_[1]) + Eigen::Vector2d(config_.foot_centre_forward_m, 0.0);
}

// The support changed (a step starts or ends): the rigid pendulum moves to its new base, keeping
// its velocity; the kinematic estimate does not depend on a base.
void Controller::rebase_com() noexcept {
  if (uses_pendulum()) com_.rebase(pendulum_base());
  dcm_m_ = dcm(plan_com().com(), plan_com().velocity(), omega_);
}

Eigen::Vector2d Controller::pendulum_base() const noexcept {
  if (!step_active_ || plan_.waiting) return support_centre_m_;
  const int st = 1 - static_cast<int>(plan_.swing_leg);
  return ankle_m_[st] + Eigen::Vector2d(config_.foot_centre_forward_m, 0.0);
}

void Controller::end_step(Reason reason, ControllerStatus& status) noexcept {
  step_active_ = false;
  // the swing foot is where the kinematics put it; the support is the new pair of feet
  support_centre_m_ = feet_centre();
  hold_off_s_ = config_.step.rearm_delay_s;
  rebase_com();
  transition(Mode::kZeroTorque, reason, status);
}

}  // namespace exo::controller
