#include "exo/controller/config.hpp"

#include <yaml-cpp/yaml.h>

#include "exo/common/yaml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#ifndef EXO_MODELS_DIR
#define EXO_MODELS_DIR "models"
#endif

namespace exo::controller {
namespace {

using common::kInf;
using common::Section;

constexpr double kDegToRad = M_PI / 180.0;

LegArray deg_to_rad(const LegArray& a) {
  return {a[0] * kDegToRad, a[1] * kDegToRad, a[2] * kDegToRad};
}

StepWeights read_weights(Section s) {
  StepWeights w;
  w.cop = s.number("cop", 0.0, kInf, true);
  w.offset = s.number("offset", 0.0, kInf, true);
  w.sigma = s.number("sigma", 0.0, kInf, true);
  s.done();
  return w;
}

ControllerConfig parse(Section root) {
  ControllerConfig c;

  {
    Section s = root.section("control");
    c.rate_hz = s.number("rate_hz", 1.0, 100000.0);
    s.done();
  }
  {
    Section s = root.section("lipm");
    c.gravity_m_per_s2 = s.number("gravity_m_per_s2", 0.0, kInf, true);
    c.com_height_m = s.number("com_height_m", 0.1, 3.0);
    s.done();
  }
  {
    Section s = root.section("estimator");
    c.attitude.kp = s.number("mahony_kp", 0.0, kInf);
    c.attitude.ki = s.number("mahony_ki", 0.0, kInf);
    c.attitude.max_accel_error_g = s.number("accel_gate_g", 0.0, kInf, true);
    c.com_velocity_cutoff_hz = s.number("com_velocity_cutoff_hz", 0.0, c.rate_hz / 2.0, true);
    c.com_model =
        parse_com_model(s.choice("com_model", {"trunk_pendulum", "leg_kinematics", "fused"}));
    s.done();
  }
  {
    Section s = root.section("balance_loss");
    c.calibration_s = s.number("calibration_s", 0.0, 600.0, true);
    const double chi2 = s.number("chi_square_95", 0.0, kInf, true);
    if (std::abs(chi2 - kChiSquare95TwoDof) > 1e-3) {
      s.fail("chi_square_95", YAML::Node(chi2),
             "5.991 (the 95 % quantile for 2 DoF; scale it with threshold_scale)");
    }
    c.balance.threshold_scale = s.number("threshold_scale", 0.0, kInf, true);
    c.balance.trigger_cycles = s.integer("trigger_cycles", 1, 100000);
    c.balance.release_scale = s.number("release_scale", 0.0, 1.0, true);
    c.balance.release_cycles = s.integer("release_cycles", 1, 1000000);
    c.balance.min_std_m = s.number("min_std_m", 0.0, kInf, true);
    c.balance.tracking_cycles =
        static_cast<int>(std::lround(s.number("tracking_s", 0.0, 3600.0) * c.rate_hz));
    c.balance.calibration_samples = static_cast<int>(std::lround(c.calibration_s * c.rate_hz));
    if (c.balance.calibration_samples < 2) {
      s.fail("calibration_s", YAML::Node(c.calibration_s), "at least two control cycles");
    }
    s.done();
  }
  {
    Section s = root.section("step");
    StepConfig& st = c.step;
    {
      Section p = s.section("weight_presets");
      for (const auto& name : p.keys())
        st.weight_presets.emplace_back(name, read_weights(p.section(name)));
      p.done();
      if (st.weight_presets.empty()) p.fail("w3", YAML::Node(), "at least one named preset");
    }
    std::vector<std::string> names;
    for (const auto& [name, w] : st.weight_presets) names.push_back(name);
    st.weight_preset = s.choice("weight_preset", names);
    st.weights = find_weight_preset(st, st.weight_preset);
    st.nominal_length_m = s.number("nominal_length_m", 0.0, 2.0);
    st.duration_min_s = s.number("duration_min_s", 0.0, 5.0, true);
    st.duration_max_s = s.number("duration_max_s", 0.0, 5.0, true);
    if (st.duration_max_s <= st.duration_min_s) {
      s.fail("duration_max_s", YAML::Node(st.duration_max_s),
             "a number > step.duration_min_s (" + std::to_string(st.duration_min_s) + ")");
    }
    st.nominal_duration_s = s.number("nominal_duration_s", st.duration_min_s, st.duration_max_s);
    st.nominal_offset_m = s.number("nominal_offset_m", 0.0, 1.0);
    st.min_remaining_s =
        s.number("min_remaining_s", SwingTrajectory::kMinSegmentS, st.duration_min_s);
    st.max_forward_m = s.number("max_forward_m", 0.0, 2.0, true);
    st.max_backward_m = s.number("max_backward_m", 0.0, 2.0);
    st.min_width_m = s.number("min_width_m", 0.0, 2.0);
    st.max_width_m = s.number("max_width_m", st.min_width_m, 2.0, true);
    st.lateral_deadband_m = s.number("lateral_deadband_m", 0.0, 1.0);
    st.preferred_leg =
        s.choice("preferred_leg", {"left", "right"}) == "left" ? Leg::kLeft : Leg::kRight;
    st.touchdown_min_fraction = s.number("touchdown_min_fraction", 0.0, 1.0);
    st.touchdown_force_n = s.number("touchdown_force_n", 0.0, kInf, true);
    st.liftoff_force_n = s.number("liftoff_force_n", 0.0, st.touchdown_force_n, true);
    st.touchdown_timeout_s = s.number("touchdown_timeout_s", 0.0, 5.0);
    st.rearm_delay_s = s.number("rearm_delay_s", 0.0, 10.0);
    st.start = s.choice("start", {"detection", "lift_off"}) == "lift_off"
                   ? StepConfig::Start::kLiftOff
                   : StepConfig::Start::kDetection;
    st.lift_off_wait_s = s.number("lift_off_wait_s", 0.0, 5.0, true);
    st.unloading_force_n = s.number("unloading_force_n", 0.0, kInf);
    if (st.unloading_force_n < st.liftoff_force_n) {
      s.fail("unloading_force_n", YAML::Node(st.unloading_force_n),
             "a number >= step.liftoff_force_n (" + std::to_string(st.liftoff_force_n) + ")");
    }
    st.lead_after_s = s.number("lead_after_s", 0.0, 5.0);
    if (st.lead_after_s > st.lift_off_wait_s) {
      s.fail("lead_after_s", YAML::Node(st.lead_after_s),
             "a number <= step.lift_off_wait_s (" + std::to_string(st.lift_off_wait_s) +
                 "; equal to it: never lead)");
    }
    st.crossover = s.boolean("crossover");
    st.crossover_ahead_m = s.number("crossover_ahead_m", 0.0, 1.0);
    s.done();
  }
  {
    Section s = root.section("swing");
    c.swing.apex_height_m = s.number("apex_height_m", 0.0, 0.5, true);
    c.swing.apex_fraction = s.number("apex_fraction", 0.0, 1.0, true);
    if (c.swing.apex_fraction >= 1.0) {
      s.fail("apex_fraction", YAML::Node(c.swing.apex_fraction), "a number in (0, 1)");
    }
    s.done();
  }
  {
    Section s = root.section("legs");
    c.legs.l0_m = s.number("l0_m", 0.0, 1.0);
    c.legs.l1_m = s.number("l1_m", 0.0, 1.0);
    c.legs.l2_m = s.number("l2_m", 0.0, 1.5, true);
    c.legs.l3_m = s.number("l3_m", 0.0, 1.5, true);
    c.legs.min_knee_rad = s.number("min_knee_deg", 0.0, 90.0) * kDegToRad;
    c.legs.max_knee_rad =
        s.number("max_knee_deg", c.legs.min_knee_rad / kDegToRad, 170.0, true) * kDegToRad;
    c.foot_centre_forward_m = s.number("foot_centre_forward_m", -0.3, 0.3);
    s.done();
  }
  {
    Section s = root.section("impedance");
    const LegArray k = s.array3("stiffness_nm_per_deg", 0.0, 100.0);
    const LegArray b = s.array3("damping_nm_s_per_deg", 0.0, 10.0);
    c.impedance.torque_loop_kp = s.array3("torque_loop_kp", 0.0, 20.0);
    c.impedance.stance_hip_reaction = s.boolean("stance_hip_reaction");
    for (int j = 0; j < kJointsPerLeg; ++j) {
      c.impedance.stiffness_nm_per_rad[j] = k[j] / kDegToRad;
      c.impedance.damping_nm_s_per_rad[j] = b[j] / kDegToRad;
    }
    s.done();
  }
  {
    Section s = root.section("actuators");
    c.impedance.torque_per_amp_nm = s.array3("torque_per_amp_nm_per_a", 0.0, kInf, true);
    c.impedance.has_torque_sensor = s.bools3("has_torque_sensor");
    s.done();
  }
  {
    Section s = root.section("limits");
    c.impedance.max_torque_nm = s.array3("max_torque_nm", 0.0, 1000.0, true);
    c.impedance.min_position_rad = deg_to_rad(s.array3("min_position_deg", -180.0, 180.0));
    c.impedance.max_position_rad = deg_to_rad(s.array3("max_position_deg", -180.0, 180.0));
    for (int j = 0; j < kJointsPerLeg; ++j) {
      if (c.impedance.max_position_rad[j] <= c.impedance.min_position_rad[j]) {
        s.fail("max_position_deg[" + std::to_string(j) + "]",
               YAML::Node(c.impedance.max_position_rad[j] / kDegToRad),
               "a number > min_position_deg[" + std::to_string(j) + "]");
      }
    }
    s.done();
  }
  root.done();
  return c;
}

}  // namespace

const char* to_string(ComModel model) noexcept {
  switch (model) {
    case ComModel::kTrunkPendulum:
      return "trunk_pendulum";
    case ComModel::kLegKinematics:
      return "leg_kinematics";
    case ComModel::kFused:
      return "fused";
  }
  return "unknown";
}

ComModel parse_com_model(const std::string& name) {
  if (name == "trunk_pendulum") return ComModel::kTrunkPendulum;
  if (name == "leg_kinematics") return ComModel::kLegKinematics;
  if (name == "fused") return ComModel::kFused;
  throw ConfigError("unknown CoM model '" + name +
                    "': expected trunk_pendulum, leg_kinematics or fused");
}

StepWeights find_weight_preset(const StepConfig& step, const std::string& name) {
  std::string known;
  for (const auto& [n, w] : step.weight_presets) {
    if (n == name) return w;
    known += (known.empty() ? "" : ", ") + n;
  }
  throw ConfigError("unknown weight preset '" + name + "': expected one of " + known);
}

ControllerConfig parse_controller_config(const std::string& yaml_text, const std::string& source,
                                         const std::string& preset) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) throw ConfigError(source + ": expected a map of sections");
  // a preset: the file with some of its keys set otherwise (section.key: value)
  YAML::Node presets = root["presets"];
  std::vector<std::string> names{"default"};
  if (presets) {
    if (!presets.IsMap()) throw ConfigError(source + ": presets: expected a map of named presets");
    for (const auto& kv : presets) names.push_back(kv.first.as<std::string>());
  }
  auto list = [&] {
    std::string known;
    for (const auto& n : names) known.append(known.empty() ? "" : ", ").append(n);
    return known;
  };
  // the path of a preset's entry in messages: SOURCE: presets.NAME[.KEY]
  auto where = [&](const std::string& name, const std::string& key) {
    std::string w = source;
    w.append(": presets.").append(name);
    if (!key.empty()) w.append(".").append(key);
    return w;
  };
  for (const auto& kv : presets) {
    const std::string name = kv.first.as<std::string>();
    if (!kv.second.IsMap())
      throw ConfigError(where(name, "") + ": expected a map of section.key: value");
    for (const auto& set : kv.second) {
      const std::string key = set.first.as<std::string>();
      const auto dot = key.find('.');
      const std::string sec = dot == std::string::npos ? "" : key.substr(0, dot);
      const std::string leaf = dot == std::string::npos ? "" : key.substr(dot + 1);
      if (sec.empty() || leaf.empty() || sec == "presets" || !root[sec] || !root[sec].IsMap() ||
          !root[sec][leaf]) {
        throw ConfigError(where(name, key) +
                          ": not a key of the file (a preset sets keys the file has, as "
                          "section.key)");
      }
      if (name == preset) root[sec][leaf] = set.second;
    }
  }
  if (std::find(names.begin(), names.end(), preset) == names.end()) {
    throw ConfigError(source + ": unknown controller preset '" + preset + "': expected one of " +
                      list());
  }
  root.remove("presets");
  ControllerConfig c = parse(Section(source, "", root));
  c.preset = preset;
  return c;
}

ControllerConfig load_controller_config(const std::string& path, const std::string& preset) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the controller configuration file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_controller_config(text.str(), path, preset);
}

std::string default_controller_config_path() {
  if (const char* env = std::getenv("EXO_CONTROLLER_CONFIG"); env && *env) return env;
  return std::string(EXO_MODELS_DIR) + "/controller.yaml";
}

}  // namespace exo::controller
