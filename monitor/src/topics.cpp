#include "exo/monitor/topics.hpp"

#include "exo/controller/types.hpp"
#include "exo/dds/participant.hpp"
#include "exo/sim/simulator.hpp"

namespace exo::monitor {
namespace {

constexpr std::array<const char*, 3> kXyz = {"x", "y", "z"};
constexpr std::array<const char*, 2> kFeet = {"left", "right"};
constexpr std::array<const char*, 3> kRpy = {"roll", "pitch", "yaw"};
constexpr std::array<const char*, 3> kCovariance = {"xx", "xy", "yy"};

/// Visits each numeric field of a sample with its signal name: the one description both the names
/// and the values come from. V: (const std::string& name, double value) (names) or a writer that
/// ignores the name (values).
template <class V>
void visit_header(const msg::TickHeader& h, V& v) {
  v("tick", static_cast<double>(h.tick()));
  v("sim_time_s", h.sim_time_s());
}

template <class V, class A, class N>
void visit_array(V& v, const char* field, const A& a, const N& names) {
  for (std::size_t i = 0; i < a.size(); ++i) v(field, names[i], static_cast<double>(a[i]));
}

template <class V>
void visit(const msg::SensorFrame& m, V& v) {
  visit_header(m.header(), v);
  visit_array(v, "accel_mps2", m.accel_mps2(), kXyz);
  visit_array(v, "gyro_radps", m.gyro_radps(), kXyz);
  visit_array(v, "q_rad", m.q_rad(), controller::kJointNames);
  visit_array(v, "qdot_radps", m.qdot_radps(), controller::kJointNames);
  visit_array(v, "tau_sensor_nm", m.tau_sensor_nm(), controller::kJointNames);
  visit_array(v, "motor_current_a", m.motor_current_a(), controller::kJointNames);
  visit_array(v, "foot_force_n", m.foot_force_n(), kFeet);
  visit_array(v, "foot_cop_x_m", m.foot_cop_x_m(), kFeet);
  visit_array(v, "foot_cop_y_m", m.foot_cop_y_m(), kFeet);
}

template <class V>
void visit(const msg::MotorCommand& m, V& v) {
  visit_header(m.header(), v);
  visit_array(v, "mode", m.mode(), controller::kJointNames);
  visit_array(v, "torque_nm", m.torque_nm(), controller::kJointNames);
  visit_array(v, "current_a", m.current_a(), controller::kJointNames);
}

template <class V>
void visit(const msg::ControllerStatus& m, V& v) {
  const auto& j = controller::kJointNames;
  visit_header(m.header(), v);
  v("mode", m.mode());
  v("reason", m.reason());
  v("transitions", m.transitions());
  v("roll_rad", m.roll_rad());
  v("pitch_rad", m.pitch_rad());
  visit_array(v, "com_m", m.com_m(), kXyz);
  visit_array(v, "com_velocity_mps", m.com_velocity_mps(), kXyz);
  visit_array(v, "dcm_m", m.dcm_m(), kXyz);
  visit_array(v, "support_centre_m", m.support_centre_m(), kXyz);
  v("balance_distance2", m.balance_distance2());
  v("balance_threshold", m.balance_threshold());
  visit_array(v, "balance_mean_m", m.balance_mean_m(), kXyz);
  visit_array(v, "balance_covariance_m2", m.balance_covariance_m2(), kCovariance);
  v("step_active", m.step_active() ? 1.0 : 0.0);
  v("swing_leg", m.swing_leg());
  visit_array(v, "cop_target_m", m.cop_target_m(), kXyz);
  v("step_duration_s", m.step_duration_s());
  v("step_elapsed_s", m.step_elapsed_s());
  v("qp_status", m.qp_status());
  v("foot_lifted", m.foot_lifted() ? 1.0 : 0.0);
  visit_array(v, "q_desired_rad", m.q_desired_rad(), j);
  visit_array(v, "tau_desired_nm", m.tau_desired_nm(), j);
  v("tick_compute_us", m.tick_compute_us());
  v("sensor_timeout", m.sensor_timeout() ? 1.0 : 0.0);
  visit_array(v, "drive_state", m.drive_state(), j);
  visit_array(v, "drive_fault", m.drive_fault(), j);
  visit_array(v, "drive_torque_command_nm", m.drive_torque_command_nm(), j);
  visit_array(v, "drive_torque_measured_nm", m.drive_torque_measured_nm(), j);
}

template <class V>
void visit(const msg::SimTruth& m, V& v) {
  visit_header(m.header(), v);
  visit_array(v, "com_m", m.com_m(), kXyz);
  visit_array(v, "com_velocity_mps", m.com_velocity_mps(), kXyz);
  visit_array(v, "dcm_m", m.dcm_m(), kXyz);
  visit_array(v, "cop_m", m.cop_m(), kXyz);
  visit_array(v, "human_q_rad", m.human_q_rad(), sim::kHumanJointNames);
  visit_array(v, "muscle_torque_nm", m.muscle_torque_nm(), sim::kHumanJointNames);
  for (std::size_t c = 0; c < sim::kCuffNames.size(); ++c)
    for (std::size_t a = 0; a < 3; ++a)
      v("cuff_force_n", std::string(sim::kCuffNames[c]) + "/" + kXyz[a],
        m.cuff_force_n()[3 * c + a]);
  for (std::size_t c = 0; c < sim::kCuffNames.size(); ++c)
    for (std::size_t a = 0; a < 3; ++a)
      v("cuff_torque_nm", std::string(sim::kCuffNames[c]) + "/" + kXyz[a],
        m.cuff_torque_nm()[3 * c + a]);
  visit_array(v, "exo_torque_nm", m.exo_torque_nm(), controller::kJointNames);
  visit_array(v, "exo_q_rad", m.exo_q_rad(), controller::kJointNames);
  visit_array(v, "exo_qdot_radps", m.exo_qdot_radps(), controller::kJointNames);
  visit_array(v, "exo_command_nm", m.exo_command_nm(), controller::kJointNames);
  visit_array(v, "push_force_n", m.push_force_n(), kXyz);
  v("pelvis_height_m", m.pelvis_height_m());
  visit_array(v, "pelvis_rpy_rad", m.pelvis_rpy_rad(), kRpy);
  visit_array(v, "foot_contact", m.foot_contact(), kFeet);
  visit_array(v, "foot_centre_x_m", m.foot_centre_x_m(), kFeet);
  visit_array(v, "foot_centre_y_m", m.foot_centre_y_m(), kFeet);
  visit_array(v, "origin_m", m.origin_m(), kXyz);
  v("exo_positive_work_j", m.exo_positive_work_j());
  visit_array(v, "foot_force_n", m.foot_force_n(), kFeet);
  visit_array(v, "foot_cop_x_m", m.foot_cop_x_m(), kFeet);
  visit_array(v, "foot_cop_y_m", m.foot_cop_y_m(), kFeet);
  visit_array(v, "human_com_ref_m", m.human_com_ref_m(), kXyz);
  v("human_step_phase", m.human_step_phase());
  v("human_swing_leg", m.human_swing_leg());
  visit_array(v, "human_step_target_m", m.human_step_target_m(), kXyz);
  v("fell", m.fell() ? 1.0 : 0.0);
  v("diverged", m.diverged() ? 1.0 : 0.0);
}

template <class V>
void visit(const msg::LoopTiming& m, V& v) {
  visit_header(m.header(), v);
  v("period_us", m.period_us());
  v("jitter_us", m.jitter_us());
  v("compute_us", m.compute_us());
  v("overruns", m.overruns());
  v("input_tick", m.input_tick());
  v("inputs_missed", m.inputs_missed());
  v("inputs_lost", m.inputs_lost());
  v("inputs_stale", m.inputs_stale());
  v("inputs_invalid", m.inputs_invalid());
  v("watchdog_active", m.watchdog_active() ? 1.0 : 0.0);
  v("watchdog_trips", m.watchdog_trips());
  v("publish_us", m.publish_us());
}

template <class V>
void visit(const msg::PushRequest& m, V& v) {
  v("id", m.id());
  v("delay_s", m.delay_s());
  v("duration_s", m.duration_s());
  v("force_n", m.force_n());
  v("direction_deg", m.direction_deg());
  v("height_m", m.height_m());
  v("profile", m.profile());
}

/// The poses of 16 links per body (the message's arrays, used or not: human_links and exo_links
/// say how many are links).
template <class V, class L>
void visit_links(V& v, const char* body, const L& links) {
  static const std::array<std::string, 16 * 7> names = [] {
    std::array<std::string, 16 * 7> n;
    constexpr std::array<const char*, 7> kParts = {"x", "y", "z", "qx", "qy", "qz", "qw"};
    for (std::size_t i = 0; i < 16; ++i)
      for (std::size_t k = 0; k < 7; ++k) n[7 * i + k] = std::to_string(i) + "/" + kParts[k];
    return n;
  }();
  for (std::size_t i = 0; i < links.size() && i < 16; ++i) {
    const auto& p = links[i].position_m();
    const auto& q = links[i].orientation_xyzw();
    for (std::size_t k = 0; k < 3; ++k) v(body, names[7 * i + k], p[k]);
    for (std::size_t k = 0; k < 4; ++k) v(body, names[7 * i + 3 + k], q[k]);
  }
}

template <class V>
void visit(const msg::BodyPoses& m, V& v) {
  visit_header(m.header(), v);
  v("human_links", m.human_links());
  v("exo_links", m.exo_links());
  visit_links(v, "human", m.human());
  visit_links(v, "exo", m.exo());
}

/// Collects the names: "prefix/field" or "prefix/field/element".
struct Names {
  std::string prefix;
  std::vector<std::string> out;
  template <class T>
  void operator()(const char* field, T) {
    out.push_back(prefix + "/" + field);
  }
  template <class E, class T>
  void operator()(const char* field, const E& element, T) {
    out.push_back(prefix + "/" + field + "/" + std::string(element));
  }
};

/// Writes the values in order.
struct Values {
  double* out;
  template <class T>
  void operator()(const char*, T value) noexcept {
    *out++ = static_cast<double>(value);
  }
  template <class E, class T>
  void operator()(const char*, const E&, T value) noexcept {
    *out++ = static_cast<double>(value);
  }
};

template <class M>
std::vector<std::string> names_of(Topic t) {
  Names n{topic_name(t), {}};
  visit(M{}, n);
  return n.out;
}

}  // namespace

const char* topic_name(Topic t) noexcept {
  switch (t) {
    case Topic::kSensors:
      return dds::kSensorsTopic;
    case Topic::kCommand:
      return dds::kCommandTopic;
    case Topic::kStatus:
      return dds::kStatusTopic;
    case Topic::kTruth:
      return dds::kTruthTopic;
    case Topic::kSimTiming:
      return dds::kSimTimingTopic;
    case Topic::kControllerTiming:
      return dds::kControllerTimingTopic;
    case Topic::kPush:
      return dds::kPushTopic;
    case Topic::kPoses:
      return dds::kPosesTopic;
  }
  return "";
}

const char* type_name(Topic t) noexcept {
  switch (t) {
    case Topic::kSensors:
      return "exo::msg::SensorFrame";
    case Topic::kCommand:
      return "exo::msg::MotorCommand";
    case Topic::kStatus:
      return "exo::msg::ControllerStatus";
    case Topic::kTruth:
      return "exo::msg::SimTruth";
    case Topic::kSimTiming:
    case Topic::kControllerTiming:
      return "exo::msg::LoopTiming";
    case Topic::kPush:
      return "exo::msg::PushRequest";
    case Topic::kPoses:
      return "exo::msg::BodyPoses";
  }
  return "";
}

const std::vector<std::string>& signal_names(Topic t) {
  static const std::array<std::vector<std::string>, kTopics> names = {
      names_of<msg::SensorFrame>(Topic::kSensors),
      names_of<msg::MotorCommand>(Topic::kCommand),
      names_of<msg::ControllerStatus>(Topic::kStatus),
      names_of<msg::SimTruth>(Topic::kTruth),
      names_of<msg::LoopTiming>(Topic::kSimTiming),
      names_of<msg::LoopTiming>(Topic::kControllerTiming),
      names_of<msg::PushRequest>(Topic::kPush),
      names_of<msg::BodyPoses>(Topic::kPoses)};
  return names[static_cast<std::size_t>(t)];
}

template <class M>
void flatten(const M& m, double* out) noexcept {
  Values v{out};
  visit(m, v);
}
template void flatten(const msg::SensorFrame&, double*) noexcept;
template void flatten(const msg::MotorCommand&, double*) noexcept;
template void flatten(const msg::ControllerStatus&, double*) noexcept;
template void flatten(const msg::SimTruth&, double*) noexcept;
template void flatten(const msg::LoopTiming&, double*) noexcept;
template void flatten(const msg::PushRequest&, double*) noexcept;
template void flatten(const msg::BodyPoses&, double*) noexcept;

}  // namespace exo::monitor
