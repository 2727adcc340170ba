#include "exo/dds/convert.hpp"

#include <chrono>

namespace exo::dds {

std::uint64_t steady_now_ns() noexcept {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::steady_clock::now().time_since_epoch())
                                        .count());
}

void to_msg(const controller::SensorFrame& in, msg::SensorFrame& out) noexcept {
  out.header().tick(in.sequence);
  out.header().sim_time_s(in.time_s);
  to_array(in.accel_mps2, out.accel_mps2());
  to_array(in.gyro_radps, out.gyro_radps());
  out.q_rad(in.q_rad);
  out.qdot_radps(in.qdot_radps);
  out.tau_sensor_nm(in.tau_sensor_nm);
  out.motor_current_a(in.motor_current_a);
  out.foot_force_n(in.foot_force_n);
}

void from_msg(const msg::SensorFrame& in, controller::SensorFrame& out) noexcept {
  out.sequence = in.header().tick();
  out.time_s = in.header().sim_time_s();
  out.accel_mps2 = Eigen::Vector3d(in.accel_mps2()[0], in.accel_mps2()[1], in.accel_mps2()[2]);
  out.gyro_radps = Eigen::Vector3d(in.gyro_radps()[0], in.gyro_radps()[1], in.gyro_radps()[2]);
  out.q_rad = in.q_rad();
  out.qdot_radps = in.qdot_radps();
  out.tau_sensor_nm = in.tau_sensor_nm();
  out.motor_current_a = in.motor_current_a();
  out.foot_force_n = in.foot_force_n();
}

void to_msg(const controller::JointCommand& in, const msg::TickHeader& header,
            msg::MotorCommand& out) noexcept {
  out.header(header);
  out.mode().fill(msg::JOINT_TORQUE);
  out.torque_nm(in.tau_command_nm);
  out.current_a(in.current_command_a);
}

void to_msg(const controller::ControllerStatus& in, const controller::JointCommand& command,
            const msg::TickHeader& header, double tick_compute_us,
            msg::ControllerStatus& out) noexcept {
  out.header(header);
  out.mode(static_cast<std::uint8_t>(in.mode));
  out.reason(static_cast<std::uint8_t>(in.reason));
  out.transitions(static_cast<std::uint32_t>(in.transitions));
  out.roll_rad(in.roll_rad);
  out.pitch_rad(in.pitch_rad);
  to_array(in.com_m, out.com_m());
  to_array(in.com_velocity_mps, out.com_velocity_mps());
  to_array(in.dcm_m, out.dcm_m());
  to_array(in.support_centre_m, out.support_centre_m());
  out.balance_distance2(in.balance_distance2);
  out.balance_threshold(in.balance_threshold);
  to_array(in.balance_mean_m, out.balance_mean_m());
  to_array(in.balance_covariance_m2, out.balance_covariance_m2());
  out.step_active(in.step_active);
  out.swing_leg(static_cast<std::uint8_t>(in.plan.swing_leg));
  to_array(in.plan.cop_target_m, out.cop_target_m());
  out.step_duration_s(in.plan.duration_s);
  out.step_elapsed_s(in.plan.elapsed_s);
  out.qp_status(static_cast<std::uint8_t>(in.plan.qp_status));
  out.foot_lifted(in.plan.lifted);
  out.q_desired_rad(in.q_desired_rad);
  out.tau_desired_nm(command.tau_desired_nm);
  out.tick_compute_us(tick_compute_us);
}

void from_msg(const msg::ControllerStatus& in, controller::ControllerStatus& out) noexcept {
  out.mode = static_cast<controller::Mode>(in.mode());
  out.reason = static_cast<controller::Reason>(in.reason());
  out.transitions = in.transitions();
  out.roll_rad = in.roll_rad();
  out.pitch_rad = in.pitch_rad();
  out.com_m = Eigen::Vector2d(in.com_m()[0], in.com_m()[1]);
  out.com_velocity_mps = Eigen::Vector2d(in.com_velocity_mps()[0], in.com_velocity_mps()[1]);
  out.dcm_m = Eigen::Vector2d(in.dcm_m()[0], in.dcm_m()[1]);
  out.support_centre_m = Eigen::Vector2d(in.support_centre_m()[0], in.support_centre_m()[1]);
  out.balance_distance2 = in.balance_distance2();
  out.balance_threshold = in.balance_threshold();
  out.balance_mean_m = Eigen::Vector2d(in.balance_mean_m()[0], in.balance_mean_m()[1]);
  out.balance_covariance_m2 = Eigen::Vector3d(
      in.balance_covariance_m2()[0], in.balance_covariance_m2()[1], in.balance_covariance_m2()[2]);
  out.step_active = in.step_active();
  out.plan.swing_leg = static_cast<controller::Leg>(in.swing_leg());
  out.plan.cop_target_m = Eigen::Vector2d(in.cop_target_m()[0], in.cop_target_m()[1]);
  out.plan.duration_s = in.step_duration_s();
  out.plan.elapsed_s = in.step_elapsed_s();
  out.plan.qp_status = static_cast<controller::QpStatus>(in.qp_status());
  out.plan.lifted = in.foot_lifted();
  out.q_desired_rad = in.q_desired_rad();
}

void to_msg(const LoopFigures& loop, const SequenceGate& inputs, std::uint64_t missed,
            std::uint64_t extra_invalid, bool watchdog_active, std::uint64_t watchdog_trips,
            const msg::TickHeader& header, msg::LoopTiming& out) noexcept {
  out.header(header);
  out.period_us(loop.period_us);
  out.jitter_us(loop.jitter_us);
  out.compute_us(loop.compute_us);
  out.overruns(loop.overruns);
  out.input_tick(inputs.last());
  out.inputs_missed(missed);
  out.inputs_lost(inputs.lost());
  out.inputs_stale(inputs.stale());
  out.inputs_invalid(inputs.invalid() + extra_invalid);
  out.watchdog_active(watchdog_active);
  out.watchdog_trips(watchdog_trips);
  out.publish_us(loop.publish_us);
}

}  // namespace exo::dds
