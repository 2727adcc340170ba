#include "exo/sim/human/statics.hpp"

#include <Eigen/Geometry>

namespace exo::sim::human {

void leg_torques(const LegFrames& leg, const Eigen::Vector3d& force_n, const Eigen::Vector3d& cop,
                 double free_moment_z_nm, std::array<double, kLegJoints>& tau_nm) noexcept {
  const Eigen::Vector3d gravity(0.0, 0.0, -9.81);
  const Eigen::Vector3d free(0.0, 0.0, free_moment_z_nm);
  for (int k = 0; k < kLegJoints; ++k) {
    const Eigen::Vector3d& o = leg.origin[k];
    Eigen::Vector3d moment = (cop - o).cross(force_n) + free;
    for (int s = kFirstSegmentBelow[k]; s < kLegSegments; ++s) {
      moment += (leg.segment_com[s] - o).cross(leg.segment_mass_kg[s] * gravity);
    }
    tau_nm[k] = -leg.axis[k].dot(moment);
  }
}

Eigen::Vector3d hip_torque_vector(const LegFrames& leg,
                                  const std::array<double, kLegJoints>& tau_nm) noexcept {
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) t += tau_nm[k] * leg.axis[k];
  return t;
}

}  // namespace exo::sim::human
