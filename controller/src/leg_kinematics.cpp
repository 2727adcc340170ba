#include "exo/controller/leg_kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace exo::controller {

// Chain: hip abd/add about x at A = (0, s l0, 0) by phi = s theta1; lateral offset s l1 to the
// flex/ext joint; in the leg plane the ankle is at forward x_p and downward h:
//   x_p = l2 sin(theta2) + l3 sin(theta2 - theta3),  h = l2 cos(theta2) + l3 cos(theta2 - theta3)
// and the ankle is A + Rx(phi) (x_p, s l1, -h).

Eigen::Vector3d leg_fk(const LegGeometry& g, Leg leg, const LegAngles& q) noexcept {
  const double s = side_sign(leg);
  const double phi = s * q[0];
  const double xp = g.l2_m * std::sin(q[1]) + g.l3_m * std::sin(q[1] - q[2]);
  const double h = g.l2_m * std::cos(q[1]) + g.l3_m * std::cos(q[1] - q[2]);
  const double c = std::cos(phi);
  const double sn = std::sin(phi);
  return {xp, s * g.l0_m + s * g.l1_m * c + h * sn, s * g.l1_m * sn - h * c};
}

Eigen::Matrix3d leg_jacobian(const LegGeometry& g, Leg leg, const LegAngles& q) noexcept {
  const double s = side_sign(leg);
  const double phi = s * q[0];
  const double c = std::cos(phi);
  const double sn = std::sin(phi);
  const double h = g.l2_m * std::cos(q[1]) + g.l3_m * std::cos(q[1] - q[2]);
  // d(x_p, h) / d(theta2, theta3)
  const double dxp_d2 = g.l2_m * std::cos(q[1]) + g.l3_m * std::cos(q[1] - q[2]);
  const double dxp_d3 = -g.l3_m * std::cos(q[1] - q[2]);
  const double dh_d2 = -g.l2_m * std::sin(q[1]) - g.l3_m * std::sin(q[1] - q[2]);
  const double dh_d3 = g.l3_m * std::sin(q[1] - q[2]);
  Eigen::Matrix3d j;
  // column theta1 (dphi/dtheta1 = s)
  j(0, 0) = 0.0;
  j(1, 0) = s * (-s * g.l1_m * sn + h * c);
  j(2, 0) = s * (s * g.l1_m * c + h * sn);
  j(0, 1) = dxp_d2;
  j(1, 1) = dh_d2 * sn;
  j(2, 1) = -dh_d2 * c;
  j(0, 2) = dxp_d3;
  j(1, 2) = dh_d3 * sn;
  j(2, 2) = -dh_d3 * c;
  return j;
}

IkResult leg_ik(const LegGeometry& g, Leg leg, const Eigen::Vector3d& target) noexcept {
  IkResult out;
  if (!target.allFinite()) {
    out.status = IkStatus::kInvalidInput;
    return out;
  }
  const double s = side_sign(leg);
  double x = target.x();
  const double y = target.y() - s * g.l0_m;
  const double z = target.z();
  bool clamped = false;

  // eq. IK: r^2 = y^2 + z^2, the leg-plane height is sqrt(r^2 - d^2) with d = l1
  const double r2 = y * y + z * z;
  double h = 0.0;
  if (r2 > g.l1_m * g.l1_m) {
    h = std::sqrt(r2 - g.l1_m * g.l1_m);
  } else {
    clamped = true;  // inside the offset cylinder: put the ankle on its surface
  }
  // theta1 from the angle of (y, z) relative to the unrotated (s l1, -h)
  const double phi = std::atan2(z, y) - std::atan2(-h, s * g.l1_m);
  double theta1 = s * std::remainder(phi, 2.0 * M_PI);

  // reach in the leg plane, limited by the knee range
  const double l2 = g.l2_m;
  const double l3 = g.l3_m;
  const double reach_max = std::sqrt(l2 * l2 + l3 * l3 + 2.0 * l2 * l3 * std::cos(g.min_knee_rad));
  const double reach_min = std::sqrt(l2 * l2 + l3 * l3 + 2.0 * l2 * l3 * std::cos(g.max_knee_rad));
  double reach = std::hypot(x, h);
  if (reach > reach_max || reach < reach_min) {
    const double r = std::clamp(reach, reach_min, reach_max);
    if (reach > 0.0) {
      x *= r / reach;
      h *= r / reach;
    } else {
      h = r;
    }
    reach = r;
    clamped = true;
  }
  // D = cos(theta3), eq. IK
  const double D = std::clamp((reach * reach - l2 * l2 - l3 * l3) / (2.0 * l2 * l3), -1.0, 1.0);
  const double theta3 = std::atan2(std::sqrt(1.0 - D * D), D);
  const double theta2 =
      std::atan2(x, h) + std::atan2(l3 * std::sin(theta3), l2 + l3 * std::cos(theta3));

  out.q = LegAngles(theta1, theta2, theta3);
  out.reached_m = leg_fk(g, leg, out.q);
  out.status = clamped ? IkStatus::kClamped : IkStatus::kOk;
  return out;
}

}  // namespace exo::controller
