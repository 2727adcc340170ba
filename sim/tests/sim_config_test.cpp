#include "exo/sim/sim_config.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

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
  EXPECT_NEAR(loaded.human.stand_lean_rad, d.human.stand_lean_rad, 1e-3);
  EXPECT_NEAR(loaded.human.stand_hip_flex_rad, d.human.stand_hip_flex_rad, 1e-3);
  for (int c = 0; c < kCuffs; ++c) {
    EXPECT_EQ(loaded.cuffs[c].k_translation_n_per_m, d.cuffs[c].k_translation_n_per_m) << c;
    EXPECT_EQ(loaded.cuffs[c].k_rotation_nm_per_rad, d.cuffs[c].k_rotation_nm_per_rad) << c;
  }
  EXPECT_EQ(loaded.human.stepping, d.human.stepping);
  EXPECT_EQ(loaded.human.step_reaction_delay_s, d.human.step_reaction_delay_s);
  EXPECT_EQ(loaded.human.swing_duration_s, d.human.swing_duration_s);
  EXPECT_EQ(loaded.human.step_margin_m, d.human.step_margin_m);
  EXPECT_EQ(loaded.human.stability_margin_m, d.human.stability_margin_m);
  EXPECT_EQ(loaded.human.swing_clearance_m, d.human.swing_clearance_m);
  EXPECT_EQ(loaded.human.max_step_length_m, d.human.max_step_length_m);
  EXPECT_EQ(loaded.human.swing_stiffness_scale, d.human.swing_stiffness_scale);
  EXPECT_EQ(loaded.human.max_steps, d.human.max_steps);
  EXPECT_EQ(loaded.human.lunge_fraction, d.human.lunge_fraction);
  EXPECT_EQ(loaded.human.post_step_ankle_gain_scale, d.human.post_step_ankle_gain_scale);
  EXPECT_EQ(loaded.physics_rate_hz, 2000.0);
  EXPECT_EQ(loaded.actuators[1].torque_per_amp_nm_per_a, 5.05);
}

std::string error_with(const std::string& pattern, const std::string& replacement) {
  std::ifstream in(kPath);
  std::stringstream s;
  s << in.rdbuf();
  const std::string text = std::regex_replace(s.str(), std::regex(pattern), replacement,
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
  EXPECT_NE(error_with("tau_max_nm: 150, k_intrinsic: 700", "tau_max_nm: strong, k_intrinsic: 700")
                .find("human.joints.ankle_plantar_dorsi.tau_max_nm"),
            std::string::npos);
}

}  // namespace
}  // namespace exo::sim
