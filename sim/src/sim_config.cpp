#include "exo/sim/sim_config.hpp"

#include <cmath>
#include <cstdlib>

#include "exo/common/yaml_reader.hpp"

#ifndef EXO_MODELS_DIR
#define EXO_MODELS_DIR "models"
#endif

namespace exo::sim {
namespace {

using common::kInf;
using common::Section;
constexpr double kDeg = M_PI / 180.0;

MuscleJoint read_muscle(Section s) {
  MuscleJoint j;
  j.tau_max_nm = s.number("tau_max_nm", 0.0, 1000.0, true);
  j.k_intrinsic = s.number("k_intrinsic", 0.0, 10000.0);
  j.b_intrinsic = s.number("b_intrinsic", 0.0, 200.0);
  j.k_reflex = s.number("k_reflex", 0.0, 10000.0);
  j.b_reflex = s.number("b_reflex", 0.0, 200.0);
  j.q_min_rad = s.number("min_deg", -180.0, 180.0) * kDeg;
  j.q_max_rad = s.number("max_deg", j.q_min_rad / kDeg, 180.0, true) * kDeg;
  s.done();
  return j;
}

CuffParams read_cuff(Section s) {
  CuffParams c;
  c.k_translation_n_per_m = s.number("k_translation_n_per_m", 0.0, 1e6, true);
  c.d_translation_n_s_per_m = s.number("d_translation_n_s_per_m", 0.0, 1e5);
  c.k_rotation_nm_per_rad = s.number("k_rotation_nm_per_rad", 0.0, 1e5, true);
  c.d_rotation_nm_s_per_rad = s.number("d_rotation_nm_s_per_rad", 0.0, 1e4);
  s.done();
  return c;
}

ActuatorParams read_actuator(Section s) {
  ActuatorParams a;
  a.max_torque_nm = s.number("max_torque_nm", 0.0, 1000.0, true);
  a.max_speed_rad_s = s.number("max_speed_rad_s", 0.0, 100.0, true);
  a.current_lag_s = s.number("current_lag_s", 0.0, 1.0);
  a.coulomb_nm = s.number("coulomb_nm", 0.0, 100.0);
  a.viscous_nm_s_per_rad = s.number("viscous_nm_s_per_rad", 0.0, 100.0);
  a.torque_per_amp_nm_per_a = s.number("torque_per_amp_nm_per_a", 0.0, kInf, true);
  a.torque_sensor_noise_nm = s.number("torque_sensor_noise_nm", 0.0, 100.0);
  a.reflected_inertia_kg_m2 = s.number("reflected_inertia_kg_m2", 0.0, 10.0);
  s.done();
  return a;
}

}  // namespace

void load_sim_params(const std::string& path, SimParams& p) {
  Section root = Section::load(path);
  {
    Section s = root.section("physics");
    p.physics_rate_hz = s.number("physics_rate_hz", 100.0, 100000.0);
    p.control_rate_hz = s.number("control_rate_hz", 10.0, p.physics_rate_hz);
    const double ratio = p.physics_rate_hz / p.control_rate_hz;
    if (std::abs(ratio - std::round(ratio)) > 1e-9) {
      s.fail("physics_rate_hz", YAML::Node(p.physics_rate_hz),
             "a whole multiple of control_rate_hz");
    }
    p.solver_iterations = s.integer("solver_iterations", 1, 1000);
    p.ground_friction = s.number("ground_friction", 0.0, 5.0);
    p.friction_anchors = s.boolean("friction_anchors");
    p.human.implicit_damping = s.choice("muscle_damping", {"explicit", "implicit"}) == "implicit";
    p.implicit_coulomb = s.choice("actuator_coulomb", {"explicit", "implicit"}) == "implicit";
    {
      Section e = s.section("exo_end_stops");
      p.exo_end_stops.soft = e.choice("model", {"hard", "soft"}) == "soft";
      p.exo_end_stops.stiffness_nm_per_rad = e.number("stiffness_nm_per_rad", 0.0, 1e9, true);
      p.exo_end_stops.damping_ratio = e.number("damping_ratio", 0.05, 10.0);
      e.done();
    }
    p.settle_s = s.number("settle_s", 0.0, 60.0);
    p.fall_height_fraction = s.number("fall_height_fraction", 0.0, 1.0, true);
    s.done();
  }
  {
    Section s = root.section("human");
    Section j = s.section("joints");
    const char* names[6] = {"hip_abd_add",   "hip_flex_ext",        "hip_rotation",
                            "knee_flex_ext", "ankle_plantar_dorsi", "ankle_inv_ev"};
    for (int i = 0; i < 6; ++i) p.human.joints[i] = read_muscle(j.section(names[i]));
    j.done();
    HumanParams& h = p.human;
    h.strength_scale = s.number("strength_scale", 0.0, 2.0, true);
    h.reflex_delay_s = s.number("reflex_delay_s", 0.0, 0.5);
    h.cns_delay_s = s.number("cns_delay_s", 0.0, 0.5);
    h.load_delay_s = s.number("load_delay_s", 0.0, 0.5);
    h.activation_time_s = s.number("activation_time_s", 0.001, 1.0);
    h.limit_stiffness_nm_per_rad = s.number("limit_stiffness_nm_per_rad", 0.0, 1e4);
    h.limit_damping_nm_s_per_rad = s.number("limit_damping_nm_s_per_rad", 0.0, 1e3);
    {
      Section st = s.section("posture");
      h.stand_knee_rad = st.number("stand_knee_deg", 0.0, 30.0) * kDeg;
      h.stand_cop_ahead_of_ankle_m = st.number("cop_ahead_of_ankle_m", -0.05, 0.15);
      h.posture_rate_radps = st.number("rate_rad_per_s", 0.01, 100.0);
      h.cocontraction_scale = st.number("cocontraction_scale", 1.0, 10.0);
      h.cocontraction_ramp_s = st.number("cocontraction_ramp_s", 0.001, 10.0);
      h.swing_stiffness_scale = st.number("swing_stiffness_scale", 1.0, 20.0);
      st.done();
    }
    {
      Section st = s.section("balance");
      h.predict_over_delay = st.boolean("predict_over_delay");
      h.dcm_gain_across = st.number("dcm_gain_across", 0.0, 10.0);
      h.dcm_gain_along = st.number("dcm_gain_along", 0.0, 10.0);
      h.sole_margin_m = st.number("sole_margin_m", 0.0, 0.05);
      h.sway_cmp_ap_m = st.number("sway_cmp_ap_m", 0.0, 0.05);
      h.sway_cmp_ml_m = st.number("sway_cmp_ml_m", 0.0, 0.05);
      h.sway_time_s = st.number("sway_time_s", 0.01, 10.0);
      h.com_ref_margin_m = st.number("com_ref_margin_m", 0.0, 0.1);
      h.com_ref_speed_mps = st.number("com_ref_speed_mps", 0.0, 2.0);
      h.trunk_kp_nm_per_rad = st.number("trunk_kp_nm_per_rad", 0.0, 1e4);
      h.trunk_kd_nm_s_per_rad = st.number("trunk_kd_nm_s_per_rad", 0.0, 1e3);
      h.trunk_yaw_scale = st.number("trunk_yaw_scale", 0.0, 1.0);
      h.hip_strategy_fraction = st.number("hip_strategy_fraction_of_strength", 0.0, 1.0);
      h.hip_strategy_max_trunk_rad = st.number("hip_strategy_max_trunk_deg", 0.0, 90.0) * kDeg;
      h.hip_strategy_max_s = st.number("hip_strategy_max_s", 0.0, 5.0);
      st.done();
    }
    {
      Section st = s.section("stepping");
      h.stepping = st.boolean("enabled");
      h.step_reaction_delay_s = st.number("reaction_delay_s", 0.0, 1.0);
      h.prepare_s = st.number("prepare_s", 0.001, 1.0);
      h.prepare_max_s = st.number("prepare_max_s", h.prepare_s, 2.0);
      h.swing_duration_s = st.number("swing_duration_s", 0.1, 2.0);
      h.load_accept_s = st.number("load_accept_s", 0.001, 1.0);
      h.step_margin_m = st.number("margin_m", -0.2, 0.5);
      h.capture_horizon_s = st.number("capture_horizon_s", 0.0, 1.0);
      h.capture_margin_on_m = st.number("capture_margin_on_m", 0.0, 0.1);
      h.capture_margin_off_m = st.number("capture_margin_off_m", 0.0, 0.1);
      h.capture_hold_s = st.number("capture_hold_s", 0.0, 5.0);
      h.capture_speed_mps = st.number("capture_speed_mps", 0.0, 2.0);
      h.swing_clearance_m = st.number("clearance_m", 0.0, 0.3);
      h.max_step_length_m = st.number("max_step_length_m", 0.05, 1.5);
      h.step_length_gain = st.number("step_length_gain", 0.1, 2.0);
      h.max_steps = st.integer("max_steps", 0, 100);
      h.lunge_fraction = st.number("lunge_fraction", 0.0, 1.0);
      st.done();
    }
    s.done();
  }
  {
    Section s = root.section("cuffs");
    const CuffParams trunk = read_cuff(s.section("trunk"));
    const CuffParams thigh = read_cuff(s.section("thigh"));
    const CuffParams shank = read_cuff(s.section("shank"));
    const CuffParams foot = read_cuff(s.section("foot"));
    s.done();
    p.cuffs = {trunk, thigh, shank, foot, thigh, shank, foot};
  }
  {
    Section s = root.section("actuators");
    p.actuators[0] = read_actuator(s.section("hip_abd_add"));
    p.actuators[1] = read_actuator(s.section("hip_flex_ext"));
    p.actuators[2] = read_actuator(s.section("knee_flex_ext"));
    s.done();
  }
  {
    Section s = root.section("sensors");
    p.sensors.accel_noise_mps2 = s.number("accel_noise_mps2", 0.0, 100.0);
    const std::vector<double> ab = s.numbers("accel_bias_mps2", 3, -10.0, 10.0);
    p.sensors.accel_bias_mps2 = Eigen::Vector3d(ab[0], ab[1], ab[2]);
    p.sensors.gyro_noise_radps = s.number("gyro_noise_radps", 0.0, 10.0);
    const std::vector<double> b = s.numbers("gyro_bias_radps", 3, -1.0, 1.0);
    p.sensors.gyro_bias_radps = Eigen::Vector3d(b[0], b[1], b[2]);
    p.sensors.encoder_counts_per_rev = s.number("encoder_counts_per_rev", 16.0, 1e9);
    p.sensors.velocity_noise_radps = s.number("velocity_noise_radps", 0.0, 10.0);
    s.done();
  }
  root.done();
}

std::string default_sim_config_path() {
  if (const char* env = std::getenv("EXO_SIM_CONFIG"); env && *env) return env;
  return std::string(EXO_MODELS_DIR) + "/sim.yaml";
}

}  // namespace exo::sim
