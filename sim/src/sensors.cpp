// The exoskeleton's sensors at the end of a control tick: the foot insoles, the back module's IMU
// (bias and noise), the joint encoders (quantised), speeds and torques (noise), the motor currents.
#include <cmath>

#include "simulator_impl.hpp"

namespace exo::sim {

void Simulator::Impl::read_sensors(const SimParams& p, double dt_ctrl, double time_s,
                                   ExoSensors& sensors, Truth& truth) {
  // --- the exoskeleton's sensors
  sensors.tick += 1;
  sensors.time_s = time_s;
  for (int f = 0; f < 2; ++f) {
    sensors.foot_force_n[f] = foot_force[f];
    sensors.foot_cop_m[f] = foot_force[f] > 1.0 ? Eigen::Vector2d(foot_moment[f] / foot_force[f])
                                                : Eigen::Vector2d::Zero();
  }
  if (exo) {
    const MultiBody& body = *exo;
    const SensorParams& sp = p.sensors;
    const Eigen::Isometry3d back = body.link_pose(-1);
    const Eigen::Vector3d imu = back * imu_local;
    const Eigen::Vector3d v = body.point_velocity(-1, imu);
    Eigen::Vector3d w, vc;
    body.link_velocity(-1, w, vc);
    const Eigen::Vector3d acc = (v - imu_velocity_prev) / dt_ctrl;
    imu_velocity_prev = v;
    const Eigen::Matrix3d rt = back.linear().transpose();
    sensors.accel_mps2 = rt * (acc + Eigen::Vector3d(0, 0, 9.81)) + sp.accel_bias_mps2;
    sensors.gyro_radps = rt * w + sp.gyro_bias_radps;
    for (int k = 0; k < 3; ++k) {
      sensors.accel_mps2[k] += sp.accel_noise_mps2 * normal(rng);
      sensors.gyro_radps[k] += sp.gyro_noise_radps * normal(rng);
    }
    const double res = 2.0 * M_PI / sp.encoder_counts_per_rev;
    for (int i = 0; i < kExoJoints; ++i) {
      const ActuatorParams& ap = p.actuators[i % 3];
      const double qi = body.bullet().getJointPos(exo_joint[i]);
      const double vi = body.bullet().getJointVel(exo_joint[i]);
      truth.exo_q_rad[i] = qi;
      truth.exo_qdot_radps[i] = vi;
      sensors.q_rad[i] = std::round(qi / res) * res;
      sensors.qdot_radps[i] = vi + sp.velocity_noise_radps * normal(rng);
      const double motor = measured[i] ? exo_torque_sum[i] : actuator[i].motor_nm();
      sensors.motor_current_a[i] = motor / ap.torque_per_amp_nm_per_a;
      // flex/ext: a torque sensor at the output; abd/add: the torque the current implies
      sensors.tau_sensor_nm[i] =
          (i % 3 == 0) ? motor : exo_torque_sum[i] + ap.torque_sensor_noise_nm * normal(rng);
    }
  }
}

}  // namespace exo::sim
