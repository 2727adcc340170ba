#include "exo/controller/impedance.hpp"

#include <algorithm>
#include <cmath>

namespace exo::controller {
namespace {

// Saturation and range of motion, applied last.
double limit(double tau, double q, double max_tau, double q_min, double q_max, bool& limited) {
  double out = std::clamp(tau, -max_tau, max_tau);
  if ((q >= q_max && out > 0.0) || (q <= q_min && out < 0.0)) out = 0.0;
  if (out != tau) limited = true;
  return out;
}

}  // namespace

ImpedanceStatus impedance_control(const ImpedanceParams& p, const std::array<bool, kLegs>& assisted,
                                  const JointArray& q_des, const JointArray& qdot_des,
                                  const JointArray& q, const JointArray& qdot,
                                  const JointArray& tau_meas, JointCommand& out) noexcept {
  bool finite = true;
  for (int i = 0; i < kJoints; ++i) {
    finite = finite && std::isfinite(q[i]) && std::isfinite(qdot[i]) && std::isfinite(q_des[i]) &&
             std::isfinite(qdot_des[i]) && std::isfinite(tau_meas[i]);
  }
  if (!finite) {
    out.tau_desired_nm.fill(0.0);
    out.tau_command_nm.fill(0.0);
    out.current_command_a.fill(0.0);
    return ImpedanceStatus::kInvalidInput;
  }
  bool limited = false;
  // virtual spring (and damper) around the desired angle; zero-torque mode renders K = 0
  JointArray spring{};
  for (int leg = 0; leg < kLegs; ++leg) {
    for (int j = 0; j < kJointsPerLeg && assisted[leg]; ++j) {
      const int i = leg * kJointsPerLeg + j;
      spring[i] = p.stiffness_nm_per_rad[j] * (q_des[i] - q[i]) +
                  p.damping_nm_s_per_rad[j] * (qdot_des[i] - qdot[i]);
      spring[i] = limit(spring[i], q[i], p.max_torque_nm[j], p.min_position_rad[j],
                        p.max_position_rad[j], limited);
    }
  }
  if (p.stance_hip_reaction && assisted[0] != assisted[1]) {
    // the hip abd/add axes are mirrored (left +x, right -x), the flex/ext axes the same (-y)
    const int sw = assisted[0] ? 0 : 1, st = 1 - sw;
    spring[st * kJointsPerLeg + 0] = spring[sw * kJointsPerLeg + 0];
    spring[st * kJointsPerLeg + 1] = -spring[sw * kJointsPerLeg + 1];
  }
  for (int leg = 0; leg < kLegs; ++leg) {
    for (int j = 0; j < kJointsPerLeg; ++j) {
      const int i = leg * kJointsPerLeg + j;
      const double tau_des = limit(spring[i], q[i], p.max_torque_nm[j], p.min_position_rad[j],
                                   p.max_position_rad[j], limited);
      // inner P torque loop where a torque sensor exists; otherwise open loop through the current
      double tau_cmd = tau_des;
      if (p.has_torque_sensor[j]) tau_cmd += p.torque_loop_kp[j] * (tau_des - tau_meas[i]);
      tau_cmd = limit(tau_cmd, q[i], p.max_torque_nm[j], p.min_position_rad[j],
                      p.max_position_rad[j], limited);
      out.tau_desired_nm[i] = tau_des;
      out.tau_command_nm[i] = tau_cmd;
      out.current_command_a[i] = tau_cmd / p.torque_per_amp_nm[j];
    }
  }
  return limited ? ImpedanceStatus::kLimited : ImpedanceStatus::kOk;
}

}  // namespace exo::controller
