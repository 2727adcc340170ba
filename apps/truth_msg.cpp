#include "truth_msg.hpp"

#include <algorithm>
#include <cmath>

#include "exo/dds/convert.hpp"
#include "hardware_bridge.hpp"

namespace exo::apps {
void to_msg(const sim::Truth& t, const sim::ExoCommand& applied, const msg::TickHeader& header,
            msg::SimTruth& out) noexcept {
  out.header(header);
  out.header().sim_time_s(t.time_s);
  dds::to_array(t.com_m, out.com_m());
  dds::to_array(t.com_velocity_mps, out.com_velocity_mps());
  dds::to_array(t.dcm_m, out.dcm_m());
  dds::to_array(t.cop_m, out.cop_m());
  out.human_q_rad(t.human_q_rad);
  out.muscle_torque_nm(t.muscle_torque_nm);
  for (int c = 0; c < sim::kCuffs; ++c) {
    for (int i = 0; i < 3; ++i) {
      out.cuff_force_n()[3 * static_cast<std::size_t>(c) + static_cast<std::size_t>(i)] =
          t.cuff_on_human[c].force_n[i];
      out.cuff_torque_nm()[3 * static_cast<std::size_t>(c) + static_cast<std::size_t>(i)] =
          t.cuff_on_human[c].torque_nm[i];
    }
  }
  out.exo_torque_nm(t.exo_torque_nm);
  out.exo_q_rad(t.exo_q_rad);
  out.exo_qdot_radps(t.exo_qdot_radps);
  out.exo_command_nm(applied.torque_nm);
  dds::to_array(t.push_force_n, out.push_force_n());
  out.pelvis_height_m(t.pelvis_height_m);
  dds::to_array(t.pelvis_rpy_rad, out.pelvis_rpy_rad());
  out.foot_contact({t.foot_contact[0], t.foot_contact[1]});
  out.foot_centre_x_m({t.foot_centre_m[0].x(), t.foot_centre_m[1].x()});
  out.foot_centre_y_m({t.foot_centre_m[0].y(), t.foot_centre_m[1].y()});
  out.origin_m({t.origin_m.x(), t.origin_m.y()});
  out.exo_positive_work_j(t.exo_positive_work_j);
  out.foot_force_n({t.foot_force_n[0], t.foot_force_n[1]});
  out.foot_cop_x_m({t.foot_cop_m[0].x(), t.foot_cop_m[1].x()});
  out.foot_cop_y_m({t.foot_cop_m[0].y(), t.foot_cop_m[1].y()});
  dds::to_array(t.human_com_ref_m, out.human_com_ref_m());
  out.human_step_phase(t.human_step_phase);
  out.human_swing_leg(t.human_swing_leg);
  dds::to_array(t.human_step_target_m, out.human_step_target_m());
  out.fell(t.fell);
  out.diverged(t.diverged);
}

void from_msg(const msg::SimTruth& in, sim::Truth& t, sim::ExoCommand& applied) noexcept {
  t.time_s = in.header().sim_time_s();
  t.com_m = Eigen::Vector3d(in.com_m()[0], in.com_m()[1], in.com_m()[2]);
  t.com_velocity_mps =
      Eigen::Vector3d(in.com_velocity_mps()[0], in.com_velocity_mps()[1], in.com_velocity_mps()[2]);
  t.dcm_m = Eigen::Vector2d(in.dcm_m()[0], in.dcm_m()[1]);
  t.cop_m = Eigen::Vector2d(in.cop_m()[0], in.cop_m()[1]);
  t.human_q_rad = in.human_q_rad();
  t.muscle_torque_nm = in.muscle_torque_nm();
  for (int c = 0; c < sim::kCuffs; ++c) {
    for (int i = 0; i < 3; ++i) {
      t.cuff_on_human[c].force_n[i] =
          in.cuff_force_n()[3 * static_cast<std::size_t>(c) + static_cast<std::size_t>(i)];
      t.cuff_on_human[c].torque_nm[i] =
          in.cuff_torque_nm()[3 * static_cast<std::size_t>(c) + static_cast<std::size_t>(i)];
    }
  }
  t.exo_torque_nm = in.exo_torque_nm();
  t.exo_q_rad = in.exo_q_rad();
  t.exo_qdot_radps = in.exo_qdot_radps();
  applied.torque_nm = in.exo_command_nm();
  t.push_force_n =
      Eigen::Vector3d(in.push_force_n()[0], in.push_force_n()[1], in.push_force_n()[2]);
  t.pelvis_height_m = in.pelvis_height_m();
  t.pelvis_rpy_rad =
      Eigen::Vector3d(in.pelvis_rpy_rad()[0], in.pelvis_rpy_rad()[1], in.pelvis_rpy_rad()[2]);
  t.foot_contact = {in.foot_contact()[0], in.foot_contact()[1]};
  for (std::size_t f = 0; f < 2; ++f) {
    t.foot_centre_m[f] = Eigen::Vector2d(in.foot_centre_x_m()[f], in.foot_centre_y_m()[f]);
  }
  t.origin_m = Eigen::Vector2d(in.origin_m()[0], in.origin_m()[1]);
  t.exo_positive_work_j = in.exo_positive_work_j();
  for (int f = 0; f < 2; ++f) {
    t.foot_force_n[f] = in.foot_force_n()[f];
    t.foot_cop_m[f] = Eigen::Vector2d(in.foot_cop_x_m()[f], in.foot_cop_y_m()[f]);
  }
  t.human_com_ref_m = Eigen::Vector2d(in.human_com_ref_m()[0], in.human_com_ref_m()[1]);
  t.human_step_phase = in.human_step_phase();
  t.human_swing_leg = in.human_swing_leg();
  t.human_step_target_m = Eigen::Vector2d(in.human_step_target_m()[0], in.human_step_target_m()[1]);
  t.fell = in.fell();
  t.diverged = in.diverged();
}

void to_msg(const sim::ExoSensors& sensors, msg::SensorFrame& out) noexcept {
  controller::SensorFrame frame;
  to_frame(sensors, frame);
  dds::to_msg(frame, out);
  out.header().publish_time_ns(dds::steady_now_ns());
  for (std::size_t leg = 0; leg < 2; ++leg) {
    out.foot_cop_x_m()[leg] = sensors.foot_cop_m[leg].x();
    out.foot_cop_y_m()[leg] = sensors.foot_cop_m[leg].y();
  }
}

bool from_msg(const msg::MotorCommand& in, sim::ExoCommand& out) noexcept {
  for (std::size_t i = 0; i < sim::kExoJoints; ++i) {
    const msg::JointMode m = in.mode()[i];
    const bool ok = ((m == msg::JOINT_TORQUE || m == msg::JOINT_MEASURED) &&
                     std::isfinite(in.torque_nm()[i])) ||
                    m == msg::JOINT_OFF;
    if (!ok) {
      out.torque_nm.fill(0.0);
      out.measured.fill(false);
      return false;
    }
    out.torque_nm[i] = m == msg::JOINT_OFF ? 0.0 : in.torque_nm()[i];
    out.measured[i] = m == msg::JOINT_MEASURED;
  }
  return true;
}

namespace {

template <class Links>
void to_links(const std::vector<sim::LinkPose>& in, Links& out, std::uint8_t& n) noexcept {
  n = static_cast<std::uint8_t>(std::min(in.size(), out.size()));
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Quaterniond& q = in[i].orientation;
    out[i].position_m({in[i].position_m.x(), in[i].position_m.y(), in[i].position_m.z()});
    out[i].orientation_xyzw({q.x(), q.y(), q.z(), q.w()});
  }
}

template <class Links>
bool from_links(const Links& in, std::uint8_t n, std::vector<sim::LinkPose>& out) {
  if (n > in.size()) return false;
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = in[i].position_m();
    const auto& q = in[i].orientation_xyzw();
    for (double v : p)
      if (!std::isfinite(v)) return false;
    for (double v : q)
      if (!std::isfinite(v)) return false;
    out[i].position_m = {p[0], p[1], p[2]};
    out[i].orientation = Eigen::Quaterniond(q[3], q[0], q[1], q[2]);
    if (std::abs(out[i].orientation.norm() - 1.0) > 1e-3) return false;
  }
  return true;
}

}  // namespace

void to_msg(const sim::BodyPoses& poses, const msg::TickHeader& header,
            msg::BodyPoses& out) noexcept {
  out.header(header);
  out.header().tick(poses.tick);
  out.header().sim_time_s(poses.time_s);
  to_links(poses.human, out.human(), out.human_links());
  to_links(poses.exo, out.exo(), out.exo_links());
}

bool from_msg(const msg::BodyPoses& in, sim::BodyPoses& out) {
  out.tick = in.header().tick();
  out.time_s = in.header().sim_time_s();
  return std::isfinite(out.time_s) && from_links(in.human(), in.human_links(), out.human) &&
         from_links(in.exo(), in.exo_links(), out.exo);
}

}  // namespace exo::apps
