// apps/hardware_bridge.hpp: the in-process hardware back-end. The exoskeleton's sensor
// readings become the controller's sensor frame, the controller's joint commands become the
// actuators' setpoints: the same shape the DDS and CAN back-ends have. Lives with the apps, not in
// sim/, so the simulator never depends on the controller.
#pragma once
#include "exo/controller/controller.hpp"
#include "exo/sim/simulator.hpp"

namespace exo::apps {

inline void to_frame(const sim::ExoSensors& s, controller::SensorFrame& f) {
  f.sequence = s.tick;
  f.time_s = s.time_s;
  f.accel_mps2 = s.accel_mps2;
  f.gyro_radps = s.gyro_radps;
  for (int i = 0; i < sim::kExoJoints; ++i) {
    f.q_rad[i] = s.q_rad[i];
    f.qdot_radps[i] = s.qdot_radps[i];
    f.tau_sensor_nm[i] = s.tau_sensor_nm[i];
    f.motor_current_a[i] = s.motor_current_a[i];
  }
  f.foot_force_n = s.foot_force_n;
}

inline void to_command(const controller::JointCommand& c, sim::ExoCommand& out) {
  for (int i = 0; i < sim::kExoJoints; ++i) out.torque_nm[i] = c.tau_command_nm[i];
}

}  // namespace exo::apps
