#include "exo/controller/config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

namespace exo::controller {
namespace {

const std::string kPath = std::string(EXO_MODELS_DIR) + "/controller.yaml";

std::string shipped_text() {
  std::ifstream in(kPath);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Replaces the first match of a regular expression in the shipped file.
std::string edit(const std::string& pattern, const std::string& replacement) {
  const std::string text = shipped_text();
  std::string out = std::regex_replace(text, std::regex(pattern), replacement,
                                       std::regex_constants::format_first_only);
  EXPECT_TRUE(out != text) << "pattern not found: " << pattern;
  return out;
}

std::string error_of(const std::string& text) {
  try {
    (void)parse_controller_config(text, "test.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, ShippedFileLoadsWithThePapersValues) {
  const ControllerConfig c = load_controller_config(kPath);
  EXPECT_EQ(c.rate_hz, 1000.0);
  EXPECT_NEAR(c.impedance.stiffness_nm_per_rad[0], 1.5 * 180.0 / M_PI, 1e-9);
  EXPECT_NEAR(c.impedance.stiffness_nm_per_rad[1], 0.4 * 180.0 / M_PI, 1e-9);
  EXPECT_NEAR(c.impedance.stiffness_nm_per_rad[2], 0.4 * 180.0 / M_PI, 1e-9);
  EXPECT_EQ(c.swing.apex_height_m, 0.07);
  EXPECT_EQ(c.swing.apex_fraction, 0.4);
  EXPECT_EQ(c.step.weight_preset, "w3");
  ASSERT_EQ(c.step.weight_presets.size(), 3u);
  const StepWeights w3 = find_weight_preset(c.step, "w3");
  EXPECT_EQ(c.step.weights.cop, w3.cop);
  EXPECT_EQ(c.balance.calibration_samples, 2000);
  EXPECT_FALSE(c.impedance.has_torque_sensor[0]);
  EXPECT_TRUE(c.impedance.has_torque_sensor[1]);
  EXPECT_EQ(c.com_model, ComModel::kTrunkPendulum);  // the paper's estimate by default
}

TEST(Config, ComModelIsOneOfThree) {
  EXPECT_EQ(parse_controller_config(edit("com_model: trunk_pendulum", "com_model: leg_kinematics"),
                                    "test.yaml")
                .com_model,
            ComModel::kLegKinematics);
  EXPECT_EQ(
      parse_controller_config(edit("com_model: trunk_pendulum", "com_model: fused"), "test.yaml")
          .com_model,
      ComModel::kFused);
  const std::string e = error_of(edit("com_model: trunk_pendulum", "com_model: imu"));
  EXPECT_EQ(e,
            "test.yaml: key 'estimator.com_model': value 'imu': expected one of trunk_pendulum, "
            "leg_kinematics, fused");
  EXPECT_EQ(parse_com_model("leg_kinematics"), ComModel::kLegKinematics);
  EXPECT_EQ(parse_com_model("fused"), ComModel::kFused);
  EXPECT_STREQ(to_string(ComModel::kFused), "fused");
  EXPECT_THROW((void)parse_com_model("pendulum"), ConfigError);
}

TEST(Config, UnknownKeyIsRejectedWithItsPath) {
  const std::string e =
      error_of(edit("  apex_height_m: 0.07", "  apex_height_m: 0.07\n  apex_hieght_m: 0.08"));
  EXPECT_NE(e.find("test.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("swing.apex_hieght_m"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  const std::string top = error_of(shipped_text() + "\nextra_section: {a: 1}\n");
  EXPECT_NE(top.find("extra_section"), std::string::npos) << top;
}

TEST(Config, BadValueNamesFileKeyValueAndExpectation) {
  const std::string e = error_of(
      edit("stiffness_nm_per_deg: \\[1.5, 0.4, 0.4\\]", "stiffness_nm_per_deg: [1.5, -0.4, 0.4]"));
  EXPECT_EQ(e,
            "test.yaml: key 'impedance.stiffness_nm_per_deg[1]': value '-0.4': expected a number "
            "in [0, 100]");
  const std::string t = error_of(edit("rate_hz: 1000", "rate_hz: fast"));
  EXPECT_EQ(t, "test.yaml: key 'control.rate_hz': value 'fast': expected a number in [1, 100000]");
  const std::string n = error_of(edit("trigger_cycles: 10", "trigger_cycles: 2.5"));
  EXPECT_NE(n.find("balance_loss.trigger_cycles': value '2.5': expected an integer"),
            std::string::npos)
      << n;
  const std::string l = error_of(
      edit("stiffness_nm_per_deg: \\[1.5, 0.4, 0.4\\]", "stiffness_nm_per_deg: [1.5, 0.4]"));
  EXPECT_NE(l.find("a list of 3 numbers"), std::string::npos) << l;
}

TEST(Config, MissingKeyIsNamed) {
  const std::string e = error_of(edit("  l3_m: 0.41[^\\n]*\\n", ""));
  EXPECT_NE(e.find("'legs.l3_m': missing"), std::string::npos) << e;
}

TEST(Config, CrossKeyChecks) {
  const std::string d = error_of(edit("duration_max_s: 0.80", "duration_max_s: 0.20"));
  EXPECT_NE(d.find("step.duration_max_s"), std::string::npos) << d;
  const std::string nom = error_of(edit("nominal_duration_s: 0.45", "nominal_duration_s: 0.9"));
  EXPECT_NE(nom.find("step.nominal_duration_s"), std::string::npos) << nom;
  const std::string rom = error_of(
      edit("max_position_deg: \\[30.0, 110.0, 110.0\\]", "max_position_deg: [30.0, -40.0, 110.0]"));
  EXPECT_NE(rom.find("max_position_deg[1]"), std::string::npos) << rom;
  const std::string chi = error_of(edit("chi_square_95: 5.991", "chi_square_95: 9.21"));
  EXPECT_NE(chi.find("5.991"), std::string::npos) << chi;
  const std::string lead = error_of(edit("lead_after_s: 1.0", "lead_after_s: 1.5"));
  EXPECT_NE(lead.find("'step.lead_after_s'"), std::string::npos) << lead;
  EXPECT_NE(lead.find("step.lift_off_wait_s"), std::string::npos) << lead;
  const std::string unl = error_of(edit("unloading_force_n: 50.0", "unloading_force_n: 20.0"));
  EXPECT_NE(unl.find("'step.unloading_force_n'"), std::string::npos) << unl;
  EXPECT_NE(unl.find("step.liftoff_force_n"), std::string::npos) << unl;
}

TEST(Config, PresetsAreNamedAndChecked) {
  const std::string e = error_of(edit("weight_preset: w3", "weight_preset: w9"));
  EXPECT_NE(e.find("step.weight_preset': value 'w9': expected one of w1, w2, w3"),
            std::string::npos)
      << e;
  const std::string w = error_of(edit("w2: \\{cop: 2.0", "w2: {cop: 0.0"));
  EXPECT_NE(w.find("step.weight_presets.w2.cop"), std::string::npos) << w;
  const ControllerConfig c = load_controller_config(kPath);
  EXPECT_THROW((void)find_weight_preset(c.step, "w4"), ConfigError);
}

// The paper's controller stays reachable as it was published; the file's defaults differ from it
// only in the keys its `paper` preset sets back.
TEST(Config, ThePaperPresetSetsThePublishedRulesBack) {
  const ControllerConfig d = load_controller_config(kPath);
  const ControllerConfig p = load_controller_config(kPath, "paper");
  EXPECT_EQ(d.preset, "default");
  EXPECT_EQ(p.preset, "paper");
  EXPECT_EQ(p.balance.tracking_cycles, 0) << "the paper's ellipse is fixed at calibration";
  EXPECT_GT(d.balance.tracking_cycles, 0);
  EXPECT_EQ(p.com_model, ComModel::kTrunkPendulum);
  EXPECT_EQ(p.rate_hz, d.rate_hz);
  EXPECT_EQ(p.step.weight_preset, d.step.weight_preset);
  const std::string unknown = [] {
    try {
      (void)load_controller_config(kPath, "papr");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  }();
  EXPECT_NE(unknown.find("unknown controller preset 'papr': expected one of default, paper"),
            std::string::npos)
      << unknown;
  const std::string bad = error_of(edit("\n  paper:\n", "\n  paper:\n    step.no_such_key: 1\n"));
  EXPECT_NE(bad.find("presets.paper.step.no_such_key: not a key of the file"), std::string::npos)
      << bad;
}

TEST(Config, NotYamlAndMissingFile) {
  EXPECT_NE(error_of("a: [1, 2").find("not valid YAML"), std::string::npos);
  EXPECT_NE(error_of("- 1\n- 2\n").find("expected a map"), std::string::npos);
  try {
    (void)load_controller_config("/nonexistent/controller.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/controller.yaml: cannot open"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace exo::controller
