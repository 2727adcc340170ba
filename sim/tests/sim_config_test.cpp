#include "exo/sim/sim_config.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <utility>

#include "exo/common/yaml_reader.hpp"

namespace exo::sim {
namespace {

const std::string kPath = std::string(EXO_MODELS_DIR) + "/sim.yaml";

TEST(SimConfig, ShippedFileMatchesTheSimulatorsDefaults) {
  SimParams loaded;
  loaded.human.strength_scale = 0.3;  // overwritten by the file
  load_sim_params(kPath, loaded);
  const SimParams d;
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(loaded.human.joints[i].tau_max_nm, d.human.joints[i].tau_max_nm, 1e-12) << i;
    EXPECT_NEAR(loaded.human.joints[i].k_intrinsic, d.human.joints[i].k_intrinsic, 1e-12) << i;
    EXPECT_NEAR(loaded.human.joints[i].b_intrinsic, d.human.joints[i].b_intrinsic, 1e-12) << i;
    EXPECT_NEAR(loaded.human.joints[i].k_reflex, d.human.joints[i].k_reflex, 1e-12) << i;
    EXPECT_NEAR(loaded.human.joints[i].b_reflex, d.human.joints[i].b_reflex, 1e-12) << i;
    EXPECT_NEAR(loaded.human.joints[i].q_min_rad, d.human.joints[i].q_min_rad, 1e-12) << i;
    EXPECT_NEAR(loaded.human.joints[i].q_max_rad, d.human.joints[i].q_max_rad, 1e-12) << i;
  }
  EXPECT_EQ(loaded.human.strength_scale, 1.0);
  EXPECT_NEAR(loaded.human.stand_knee_rad, d.human.stand_knee_rad, 1e-12);
  EXPECT_NEAR(loaded.human.hip_strategy_max_trunk_rad, d.human.hip_strategy_max_trunk_rad, 1e-12);
  for (int c = 0; c < kCuffs; ++c) {
    EXPECT_EQ(loaded.cuffs[c].k_translation_n_per_m, d.cuffs[c].k_translation_n_per_m) << c;
    EXPECT_EQ(loaded.cuffs[c].k_rotation_nm_per_rad, d.cuffs[c].k_rotation_nm_per_rad) << c;
  }
  EXPECT_EQ(loaded.human.reflex_delay_s, d.human.reflex_delay_s) << "reflex_delay_s";
  EXPECT_EQ(loaded.human.swing_stiffness_scale, d.human.swing_stiffness_scale) << "swing";
  EXPECT_EQ(loaded.human.sway_cmp_ap_m, d.human.sway_cmp_ap_m) << "sway_cmp_ap_m";
  EXPECT_EQ(loaded.human.sway_cmp_ml_m, d.human.sway_cmp_ml_m) << "sway_cmp_ml_m";
  EXPECT_EQ(loaded.human.sway_time_s, d.human.sway_time_s) << "sway_time_s";
  EXPECT_EQ(loaded.human.predict_over_delay, d.human.predict_over_delay) << "predict";
  EXPECT_EQ(loaded.human.cns_delay_s, d.human.cns_delay_s) << "cns_delay_s";
  EXPECT_EQ(loaded.human.load_delay_s, d.human.load_delay_s) << "load_delay_s";
  EXPECT_EQ(loaded.human.activation_time_s, d.human.activation_time_s) << "activation_time_s";
  EXPECT_EQ(loaded.human.stand_cop_ahead_of_ankle_m, d.human.stand_cop_ahead_of_ankle_m)
      << "stand_cop_ahead_of_ankle_m";
  EXPECT_EQ(loaded.human.posture_rate_radps, d.human.posture_rate_radps) << "posture_rate_radps";
  EXPECT_EQ(loaded.human.cocontraction_scale, d.human.cocontraction_scale) << "cocontraction_scale";
  EXPECT_EQ(loaded.human.cocontraction_ramp_s, d.human.cocontraction_ramp_s)
      << "cocontraction_ramp_s";
  EXPECT_EQ(loaded.human.dcm_gain_across, d.human.dcm_gain_across) << "dcm_gain_across";
  EXPECT_EQ(loaded.human.dcm_gain_along, d.human.dcm_gain_along) << "dcm_gain_along";
  EXPECT_EQ(loaded.human.sole_margin_m, d.human.sole_margin_m) << "sole_margin_m";
  EXPECT_EQ(loaded.human.com_ref_margin_m, d.human.com_ref_margin_m) << "com_ref_margin_m";
  EXPECT_EQ(loaded.human.com_ref_speed_mps, d.human.com_ref_speed_mps) << "com_ref_speed_mps";
  EXPECT_EQ(loaded.human.trunk_kp_nm_per_rad, d.human.trunk_kp_nm_per_rad) << "trunk_kp_nm_per_rad";
  EXPECT_EQ(loaded.human.trunk_kd_nm_s_per_rad, d.human.trunk_kd_nm_s_per_rad)
      << "trunk_kd_nm_s_per_rad";
  EXPECT_EQ(loaded.human.trunk_yaw_scale, d.human.trunk_yaw_scale) << "trunk_yaw_scale";
  EXPECT_EQ(loaded.human.hip_strategy_fraction, d.human.hip_strategy_fraction)
      << "hip_strategy_fraction";
  EXPECT_EQ(loaded.human.hip_strategy_max_s, d.human.hip_strategy_max_s) << "hip_strategy_max_s";
  EXPECT_EQ(loaded.human.stepping, d.human.stepping) << "stepping";
  EXPECT_EQ(loaded.human.step_reaction_delay_s, d.human.step_reaction_delay_s)
      << "step_reaction_delay_s";
  EXPECT_EQ(loaded.human.prepare_s, d.human.prepare_s) << "prepare_s";
  EXPECT_EQ(loaded.human.prepare_max_s, d.human.prepare_max_s) << "prepare_max_s";
  EXPECT_EQ(loaded.human.swing_duration_s, d.human.swing_duration_s) << "swing_duration_s";
  EXPECT_EQ(loaded.human.load_accept_s, d.human.load_accept_s) << "load_accept_s";
  EXPECT_EQ(loaded.human.step_margin_m, d.human.step_margin_m) << "step_margin_m";
  EXPECT_EQ(loaded.human.capture_horizon_s, d.human.capture_horizon_s) << "capture_horizon_s";
  EXPECT_EQ(loaded.human.capture_margin_on_m, d.human.capture_margin_on_m) << "capture_margin_on_m";
  EXPECT_EQ(loaded.human.capture_margin_off_m, d.human.capture_margin_off_m)
      << "capture_margin_off_m";
  EXPECT_EQ(loaded.human.capture_hold_s, d.human.capture_hold_s) << "capture_hold_s";
  EXPECT_EQ(loaded.human.capture_speed_mps, d.human.capture_speed_mps) << "capture_speed_mps";
  EXPECT_EQ(loaded.human.swing_clearance_m, d.human.swing_clearance_m) << "swing_clearance_m";
  EXPECT_EQ(loaded.human.max_step_length_m, d.human.max_step_length_m) << "max_step_length_m";
  EXPECT_EQ(loaded.human.step_length_gain, d.human.step_length_gain) << "step_length_gain";
  EXPECT_EQ(loaded.human.max_steps, d.human.max_steps) << "max_steps";
  EXPECT_EQ(loaded.human.lunge_fraction, d.human.lunge_fraction) << "lunge_fraction";
  EXPECT_EQ(loaded.physics_rate_hz, 2000.0);
  EXPECT_EQ(loaded.friction_anchors, d.friction_anchors) << "friction_anchors";
  EXPECT_TRUE(loaded.friction_anchors) << "static friction holds the feet (docs/human_model.md)";
  EXPECT_EQ(loaded.human.implicit_damping, d.human.implicit_damping) << "muscle_damping";
  EXPECT_EQ(loaded.implicit_coulomb, d.implicit_coulomb) << "actuator_coulomb";
  EXPECT_EQ(loaded.exo_end_stops.soft, d.exo_end_stops.soft) << "exo_end_stops.model";
  EXPECT_EQ(loaded.exo_end_stops.stiffness_nm_per_rad, d.exo_end_stops.stiffness_nm_per_rad);
  EXPECT_EQ(loaded.exo_end_stops.damping_ratio, d.exo_end_stops.damping_ratio);
  EXPECT_EQ(loaded.actuators[1].torque_per_amp_nm_per_a, 5.05);
}

/// The shipped sim.yaml's text.
std::string shipped_text() {
  std::ifstream in(kPath);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string error_with(const std::string& pattern, const std::string& replacement) {
  const std::string text = std::regex_replace(shipped_text(), std::regex(pattern), replacement,
                                              std::regex_constants::format_first_only);
  const std::string path = ::testing::TempDir() + "/sim_bad.yaml";
  std::ofstream(path) << text;
  try {
    SimParams p;
    load_sim_params(path, p);
  } catch (const common::ConfigError& e) {
    return e.what();
  }
  return "";
}

// The physics' choices load as written (the shipped file has the defaults)
TEST(SimConfig, TheImplicitChoicesLoad) {
  std::string text = shipped_text();
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"muscle_damping: explicit", "muscle_damping: implicit"},
        {"actuator_coulomb: explicit", "actuator_coulomb: implicit"},
        {"{model: hard, stiffness_nm_per_rad: 10000, damping_ratio: 1.0}",
         "{model: soft, stiffness_nm_per_rad: 3000, damping_ratio: 0.7}"}}) {
    const size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  }
  const std::string path =
      ::testing::TempDir() + "/sim_implicit_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path) << text;
  SimParams p;
  load_sim_params(path, p);
  EXPECT_TRUE(p.human.implicit_damping);
  EXPECT_TRUE(p.implicit_coulomb);
  EXPECT_TRUE(p.exo_end_stops.soft);
  EXPECT_EQ(p.exo_end_stops.stiffness_nm_per_rad, 3000.0);
  EXPECT_EQ(p.exo_end_stops.damping_ratio, 0.7);
}

TEST(SimConfig, BadValuesAreNamed) {
  EXPECT_NE(error_with("k_translation_n_per_m: 20000", "k_translation_n_per_m: -5")
                .find("key 'cuffs.trunk.k_translation_n_per_m': value '-5'"),
            std::string::npos);
  EXPECT_NE(error_with("physics_rate_hz: 2000", "physics_rate_hz: 2500")
                .find("a whole multiple of control_rate_hz"),
            std::string::npos);
  EXPECT_NE(error_with("  strength_scale: 1.0", "  strength_scale: 1.0\n  strenght: 2")
                .find("key 'human.strenght': unknown key"),
            std::string::npos);
  EXPECT_NE(error_with("friction_anchors: true", "friction_anchors: maybe")
                .find("key 'physics.friction_anchors': value 'maybe': expected true or false"),
            std::string::npos);
  EXPECT_NE(error_with("muscle_damping: explicit", "muscle_damping: semi")
                .find("key 'physics.muscle_damping': value 'semi': expected one of explicit, "
                      "implicit"),
            std::string::npos);
  EXPECT_NE(error_with("actuator_coulomb: explicit", "actuator_coulomb: tanh")
                .find("key 'physics.actuator_coulomb': value 'tanh': expected one of explicit, "
                      "implicit"),
            std::string::npos);
  EXPECT_NE(error_with("model: hard", "model: rubber")
                .find("key 'physics.exo_end_stops.model': value 'rubber': expected one of hard, "
                      "soft"),
            std::string::npos);
  EXPECT_NE(error_with("stiffness_nm_per_rad: 10000", "stiffness_nm_per_rad: 0")
                .find("key 'physics.exo_end_stops.stiffness_nm_per_rad': value '0'"),
            std::string::npos);
  EXPECT_NE(error_with("damping_ratio: 1.0", "damping_ratio: 0")
                .find("key 'physics.exo_end_stops.damping_ratio': value '0'"),
            std::string::npos);
  EXPECT_NE(error_with("  friction_anchors: true\n", "").find("physics.friction_anchors"),
            std::string::npos)
      << "a missing key is named";
  EXPECT_NE(error_with("tau_max_nm: 150, k_intrinsic: 700", "tau_max_nm: strong, k_intrinsic: 700")
                .find("human.joints.ankle_plantar_dorsi.tau_max_nm"),
            std::string::npos);
}

}  // namespace
}  // namespace exo::sim
