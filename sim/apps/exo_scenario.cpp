// exo_scenario: the simulator and the ExoRecovery controller in one process, deterministic and
// faster than real time.
//   exo_scenario run models/scenarios/NAME.yaml --out DIR
// Exit 0 when the scenario's pass criteria hold, 1 when they do not, 2 on bad input.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "exo/common/yaml_reader.hpp"
#include "exo/controller/config.hpp"
#include "exo/controller/controller.hpp"
#include "exo/sim/sim_config.hpp"
#include "exo/sim/simulator.hpp"
#include "hardware_bridge.hpp"

namespace {

using exo::common::ConfigError;
using exo::common::kInf;
using exo::common::Section;
using json = nlohmann::json;
namespace ctl = exo::controller;
namespace sim = exo::sim;

enum class ExoMode { kNone, kZeroTorque, kAssist };

struct Criteria {
  std::optional<bool> fell;
  std::optional<double> max_com_drift_m;
  std::optional<double> max_dcm_excursion_m;
  std::optional<int> min_steps;  ///< landed steps of the person (feet leaving and regaining ground)
  std::optional<int> max_steps;
  std::optional<int> min_controller_steps;
  std::optional<int> max_controller_steps;
};

struct Scenario {
  std::string name;
  std::string description;
  double duration_s = 10.0;
  std::uint64_t seed = 1;
  sim::SimParams sim;
  ExoMode mode = ExoMode::kNone;
  std::string preset;
  std::optional<std::string> com_model;  ///< overrides the controller's estimator.com_model
  std::vector<sim::Push> pushes;
  Criteria criteria;
};

Scenario load_scenario(const std::string& path) {
  Scenario sc;
  sim::load_sim_params(sim::default_sim_config_path(), sc.sim);
  Section root = Section::load(path);
  sc.name = root.text("name");
  sc.description = root.text("description");
  sc.duration_s = root.number("duration_s", 0.0, 600.0, true);
  sc.seed = static_cast<std::uint64_t>(root.integer("seed", 0, 2147483647));
  {
    Section h = root.section("human");
    sc.sim.subject.height_m = h.number("height_m", 1.0, 2.3);
    sc.sim.subject.mass_kg = h.number("mass_kg", 25.0, 200.0);
    sc.sim.human.strength_scale = h.number("strength_scale", 0.0, 2.0, true);
    sc.sim.human.reflex_delay_s = h.number("reflex_delay_s", 0.0, 0.5);
    sc.sim.human.cns_delay_s = h.number("cns_delay_s", 0.0, 0.5);
    // the stepping reflex's knobs default to models/sim.yaml
    if (h.has("stepping")) sc.sim.human.stepping = h.boolean("stepping");
    sc.sim.human.step_reaction_delay_s =
        h.number_or("step_reaction_delay_s", sc.sim.human.step_reaction_delay_s, 0.0, 1.0);
    sc.sim.human.swing_duration_s =
        h.number_or("swing_duration_s", sc.sim.human.swing_duration_s, 0.1, 2.0);
    h.done();
  }
  {
    Section e = root.section("exo");
    const std::string mode = e.choice("mode", {"none", "zero_torque", "assist"});
    sc.mode = mode == "none" ? ExoMode::kNone
                             : (mode == "zero_torque" ? ExoMode::kZeroTorque : ExoMode::kAssist);
    sc.preset = e.choice("preset", {"w1", "w2", "w3"});
    if (e.has("com_model"))
      sc.com_model = e.choice("com_model", {"trunk_pendulum", "leg_kinematics"});
    e.done();
  }
  sc.sim.with_exo = sc.mode != ExoMode::kNone;
  sc.sim.seed = sc.seed;
  for (Section p : root.list("pushes")) {
    sim::Push push;
    push.start_s = p.number("start_s", 0.0, sc.duration_s);
    push.duration_s = p.number("duration_s", 0.0, 5.0, true);
    push.force_n = p.number("force_n", 0.0, 5000.0);
    push.direction_deg = p.number("direction_deg", -360.0, 360.0);
    push.height_m = p.number_or("height_m", 0.3, 0.0, 1.0);
    const std::string profile = p.choice("profile", {"step", "ramp", "half_sine"});
    push.profile = profile == "step" ? sim::PushProfile::kStep
                                     : (profile == "ramp" ? sim::PushProfile::kRamp
                                                          : sim::PushProfile::kHalfSine);
    p.done();
    sc.pushes.push_back(push);
  }
  {
    Section c = root.section("criteria");
    if (c.has("fell")) sc.criteria.fell = c.boolean("fell");
    if (c.has("max_com_drift_m"))
      sc.criteria.max_com_drift_m = c.number("max_com_drift_m", 0.0, kInf);
    if (c.has("max_dcm_excursion_m"))
      sc.criteria.max_dcm_excursion_m = c.number("max_dcm_excursion_m", 0.0, kInf);
    if (c.has("min_steps")) sc.criteria.min_steps = c.integer("min_steps", 0, 100);
    if (c.has("max_steps")) sc.criteria.max_steps = c.integer("max_steps", 0, 100);
    if (c.has("min_controller_steps"))
      sc.criteria.min_controller_steps = c.integer("min_controller_steps", 0, 100);
    if (c.has("max_controller_steps"))
      sc.criteria.max_controller_steps = c.integer("max_controller_steps", 0, 100);
    c.done();
  }
  root.done();
  return sc;
}

class Csv {
 public:
  Csv(const std::filesystem::path& path, const std::vector<std::string>& columns) : out_(path) {
    if (!out_) throw std::runtime_error("cannot write " + path.string());
    out_ << std::setprecision(9);
    for (std::size_t i = 0; i < columns.size(); ++i) out_ << (i ? "," : "") << columns[i];
    out_ << '\n';
  }
  Csv& operator<<(double v) {
    out_ << (first_ ? "" : ",") << v;
    first_ = false;
    return *this;
  }
  Csv& text(const std::string& v) {
    out_ << (first_ ? "" : ",") << v;
    first_ = false;
    return *this;
  }
  void end() {
    out_ << '\n';
    first_ = true;
  }

 private:
  std::ofstream out_;
  bool first_ = true;
};

std::vector<std::string> names(const std::string& prefix, const char* const* items, int n,
                               const std::string& suffix) {
  std::vector<std::string> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    std::string name = prefix;
    name += items[i];
    name += suffix;
    out.push_back(std::move(name));
  }
  return out;
}

std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

int run(const std::string& scenario_path, const std::filesystem::path& out_dir) {
  const Scenario sc = load_scenario(scenario_path);
  std::filesystem::create_directories(out_dir);
  ctl::ControllerConfig cc = ctl::load_controller_config(ctl::default_controller_config_path());
  cc.step.weights = ctl::find_weight_preset(cc.step, sc.preset);
  cc.step.weight_preset = sc.preset;
  if (sc.com_model) cc.com_model = ctl::parse_com_model(*sc.com_model);
  if (sc.mode == ExoMode::kZeroTorque) {
    // transparent: the controller still estimates, detects and plans, but renders no stiffness
    cc.impedance.stiffness_nm_per_rad.fill(0.0);
    cc.impedance.damping_nm_s_per_rad.fill(0.0);
  }
  sim::Simulator simulator(sc.sim);
  for (const auto& p : sc.pushes) simulator.add_push(p);
  std::optional<ctl::Controller> controller;
  if (sc.mode != ExoMode::kNone) controller.emplace(cc);

  const char* const axes[] = {"x", "y", "z"};
  Csv truth_csv(
      out_dir / "truth.csv",
      cat(cat(cat(cat({"time_s"}, names("com_", axes, 3, "_m")),
                  names("com_velocity_", axes, 3, "_mps")),
              {"dcm_x_m", "dcm_y_m", "cop_x_m", "cop_y_m", "pelvis_height_m", "pelvis_roll_rad",
               "pelvis_pitch_rad", "pelvis_yaw_rad"}),
          cat(names("push_force_", axes, 3, "_n"),
              {"fell", "left_foot_x_m", "left_foot_y_m", "right_foot_x_m", "right_foot_y_m",
               "left_foot_contact", "right_foot_contact", "human_step_phase", "human_swing_leg",
               "human_step_target_x_m", "human_step_target_y_m"})));
  Csv human_csv(
      out_dir / "human.csv",
      cat(cat({"time_s"}, names("q_", sim::kHumanJointNames.data(), sim::kHumanJoints, "_rad")),
          names("muscle_torque_", sim::kHumanJointNames.data(), sim::kHumanJoints, "_nm")));
  std::vector<std::string> cuff_cols{"time_s"};
  for (const char* c : sim::kCuffNames) {
    for (const char* a : axes) cuff_cols.push_back(std::string(c) + "_force_" + a + "_n");
    for (const char* a : axes) cuff_cols.push_back(std::string(c) + "_torque_" + a + "_nm");
  }
  Csv cuff_csv(out_dir / "cuffs.csv", cuff_cols);
  const auto* jn = sim::kExoJointNames.data();
  Csv exo_csv(
      out_dir / "exo.csv",
      cat(cat(cat(cat({"time_s"}, names("q_", jn, 6, "_rad")), names("q_desired_", jn, 6, "_rad")),
              names("tau_command_", jn, 6, "_nm")),
          names("tau_applied_", jn, 6, "_nm")));
  Csv ctl_csv(out_dir / "controller.csv",
              {"time_s", "mode", "reason", "dcm_x_m", "dcm_y_m", "com_x_m", "com_y_m",
               "balance_distance2", "step_active", "swing_leg", "cop_target_x_m", "cop_target_y_m",
               "step_duration_s", "step_elapsed_s", "qp_status"});

  sim::ExoCommand command;
  sim::ExoSensors sensors;
  sim::Truth truth;
  ctl::SensorFrame frame;
  ctl::JointCommand joint_command;
  ctl::ControllerStatus status;

  const double dt = 1.0 / sc.sim.control_rate_hz;
  const long ticks = std::lround(sc.duration_s / dt);
  std::optional<double> fall_time, balance_loss_time;
  Eigen::Vector2d com0 = Eigen::Vector2d::Zero(), dcm0 = Eigen::Vector2d::Zero();
  double max_drift = 0.0, max_dcm = 0.0, effort = 0.0, exo_work = 0.0;
  std::array<double, sim::kCuffs> peak_force{}, peak_torque{};
  json steps = json::array();  // the controller's recovery-step episodes
  // landed steps: a foot off the ground for at least kMinSwingS, then back on it
  constexpr double kMinSwingS = 0.03;
  json landed = json::array();
  std::array<double, 2> off_since{-1.0, -1.0};
  std::array<Eigen::Vector2d, 2> lift_position{};
  std::array<json, 2> plan_during{json(nullptr), json(nullptr)};
  std::array<json, 2> human_target_during{json(nullptr), json(nullptr)};
  bool in_step = false;
  json current_step;
  double last_push_end = 0.0;
  for (const auto& p : sc.pushes) last_push_end = std::max(last_push_end, p.start_s + p.duration_s);
  std::optional<double> recovery_time;
  double still_since = -1.0;
  // the controller's DCM estimate against the true DCM, from the first push until 1 s after the
  // last one (or the fall); the two frames differ by a constant (the controller's origin is where
  // it calibrated), removed as their mean difference while it calibrates
  double error_from = sc.pushes.empty() ? 0.0 : sc.duration_s;
  for (const auto& p : sc.pushes) error_from = std::min(error_from, p.start_s);
  const double error_to =
      sc.pushes.empty() ? sc.duration_s : std::min(sc.duration_s, last_push_end + 1.0);
  Eigen::Vector2d estimate_offset = Eigen::Vector2d::Zero();
  long calibration_ticks = 0, error_ticks = 0;
  double error_sq = 0.0, error_max = 0.0;
  const auto wall0 = std::chrono::steady_clock::now();
  long k = 0;
  for (; k < ticks; ++k) {
    simulator.step(command, sensors, truth);
    const sim::ExoCommand applied = command;  // what the actuators were given during this tick
    if (controller) {
      exo::apps::to_frame(sensors, frame);
      (void)controller->tick(frame, joint_command, status);
      exo::apps::to_command(joint_command, command);
      const Eigen::Vector2d d = status.dcm_m - truth.dcm_m;
      if (status.mode == ctl::Mode::kCalibrating) {
        estimate_offset += d;
        ++calibration_ticks;
      } else if (calibration_ticks > 0 && !truth.fell && truth.time_s >= error_from &&
                 truth.time_s <= error_to) {
        const double e = (d - estimate_offset / static_cast<double>(calibration_ticks)).norm();
        error_sq += e * e;
        error_max = std::max(error_max, e);
        ++error_ticks;
      }
      if (status.mode == ctl::Mode::kRecoveryStep && !in_step) {
        in_step = true;
        if (!balance_loss_time) balance_loss_time = truth.time_s;
        current_step =
            json{{"leg", ctl::leg_name(status.plan.swing_leg)}, {"lift_off_time_s", truth.time_s}};
      }
      if (in_step) {
        current_step["planned_position_m"] = {status.plan.cop_target_m.x(),
                                              status.plan.cop_target_m.y()};
        current_step["planned_duration_s"] = status.plan.duration_s;
      }
      if (in_step && status.mode != ctl::Mode::kRecoveryStep) {
        in_step = false;
        current_step["touchdown_time_s"] = truth.time_s;
        current_step["end_reason"] = ctl::to_string(status.reason);
        const int sw = current_step["leg"] == "left" ? 0 : 1;
        // where the swing foot is (the frame of the plans: origin at the support centre at t = 0)
        current_step["landed_position_m"] = {truth.foot_centre_m[sw].x(),
                                             truth.foot_centre_m[sw].y()};
        current_step["foot_lifted"] = status.plan.lifted;
        steps.push_back(current_step);
      }
    }
    for (int f = 0; f < 2; ++f) {
      if (!truth.foot_contact[f]) {
        if (off_since[f] < 0.0) {
          off_since[f] = truth.time_s;
          lift_position[f] = truth.foot_centre_m[f];
          plan_during[f] = nullptr;
          human_target_during[f] = nullptr;
        }
        if (controller && status.step_active &&
            status.plan.swing_leg == (f == 0 ? ctl::Leg::kLeft : ctl::Leg::kRight)) {
          plan_during[f] = {status.plan.cop_target_m.x(), status.plan.cop_target_m.y()};
        }
        if (truth.human_swing_leg == f) {
          human_target_during[f] = {truth.human_step_target_m.x(), truth.human_step_target_m.y()};
        }
      } else if (off_since[f] >= 0.0) {
        if (truth.time_s - off_since[f] >= kMinSwingS && !truth.fell) {
          const Eigen::Vector2d p = truth.foot_centre_m[f];
          landed.push_back(json{{"leg", f == 0 ? "left" : "right"},
                                {"lift_off_time_s", off_since[f]},
                                {"touchdown_time_s", truth.time_s},
                                {"lifted_from_m", {lift_position[f].x(), lift_position[f].y()}},
                                {"landed_position_m", {p.x(), p.y()}},
                                {"planned_position_m", plan_during[f]},
                                {"human_target_m", human_target_during[f]}});
        }
        off_since[f] = -1.0;
      }
    }
    if (k == 0) {
      com0 = truth.com_m.head<2>();
      dcm0 = truth.dcm_m;
    }
    if (!truth.fell) {
      max_drift = std::max(max_drift, (truth.com_m.head<2>() - com0).norm());
      max_dcm = std::max(max_dcm, (truth.dcm_m - dcm0).norm());
    }
    for (int c = 0; c < sim::kCuffs; ++c) {
      peak_force[c] = std::max(peak_force[c], truth.cuff_on_human[c].force_n.norm());
      peak_torque[c] = std::max(peak_torque[c], truth.cuff_on_human[c].torque_nm.norm());
    }
    for (double t : truth.muscle_torque_nm) effort += std::abs(t) * dt;
    exo_work = truth.exo_positive_work_j;
    if (truth.time_s > last_push_end && !sc.pushes.empty() && !recovery_time && !truth.fell) {
      if (truth.com_velocity_mps.head<2>().norm() < 0.02) {
        if (still_since < 0) still_since = truth.time_s;
        if (truth.time_s - still_since >= 0.5) recovery_time = still_since - last_push_end;
      } else {
        still_since = -1.0;
      }
    }
    // logs
    truth_csv << truth.time_s;
    for (int i = 0; i < 3; ++i) truth_csv << truth.com_m[i];
    for (int i = 0; i < 3; ++i) truth_csv << truth.com_velocity_mps[i];
    truth_csv << truth.dcm_m.x() << truth.dcm_m.y() << truth.cop_m.x() << truth.cop_m.y()
              << truth.pelvis_height_m << truth.pelvis_rpy_rad.x() << truth.pelvis_rpy_rad.y()
              << truth.pelvis_rpy_rad.z();
    for (int i = 0; i < 3; ++i) truth_csv << truth.push_force_n[i];
    truth_csv << (truth.fell ? 1.0 : 0.0);
    for (const auto& c : truth.foot_centre_m) truth_csv << c.x() << c.y();
    for (bool c : truth.foot_contact) truth_csv << (c ? 1.0 : 0.0);
    truth_csv << static_cast<double>(truth.human_step_phase)
              << static_cast<double>(truth.human_swing_leg) << truth.human_step_target_m.x()
              << truth.human_step_target_m.y();
    truth_csv.end();
    human_csv << truth.time_s;
    for (double q : truth.human_q_rad) human_csv << q;
    for (double t : truth.muscle_torque_nm) human_csv << t;
    human_csv.end();
    cuff_csv << truth.time_s;
    for (const auto& w : truth.cuff_on_human) {
      for (int i = 0; i < 3; ++i) cuff_csv << w.force_n[i];
      for (int i = 0; i < 3; ++i) cuff_csv << w.torque_nm[i];
    }
    cuff_csv.end();
    exo_csv << truth.time_s;
    for (double q : truth.exo_q_rad) exo_csv << q;
    for (int i = 0; i < 6; ++i) exo_csv << (controller ? status.q_desired_rad[i] : 0.0);
    for (double t : applied.torque_nm) exo_csv << t;
    for (double t : truth.exo_torque_nm) exo_csv << t;
    exo_csv.end();
    if (controller) {
      ctl_csv << truth.time_s;
      ctl_csv.text(ctl::to_string(status.mode)).text(ctl::to_string(status.reason));
      ctl_csv << status.dcm_m.x() << status.dcm_m.y() << status.com_m.x() << status.com_m.y()
              << status.balance_distance2 << (status.step_active ? 1.0 : 0.0);
      ctl_csv.text(ctl::leg_name(status.plan.swing_leg));
      ctl_csv << status.plan.cop_target_m.x() << status.plan.cop_target_m.y()
              << status.plan.duration_s << status.plan.elapsed_s;
      ctl_csv.text(ctl::to_string(status.plan.qp_status));
      ctl_csv.end();
    }
    if (truth.fell && !fall_time) fall_time = truth.time_s;
    if (fall_time && truth.time_s > *fall_time + 0.5) {
      ++k;
      break;  // on the ground: the rest would only be lying there
    }
    if ((k + 1) % static_cast<long>(sc.sim.control_rate_hz * 5) == 0 && isatty(2)) {
      std::fprintf(stderr, "\r%s: %.0f / %.0f s simulated", sc.name.c_str(), truth.time_s,
                   sc.duration_s);
    }
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (in_step) {  // a step still running when the run stopped
    current_step["touchdown_time_s"] = nullptr;
    current_step["end_reason"] = "run_ended";
    current_step["landed_position_m"] = nullptr;
    current_step["foot_lifted"] = status.plan.lifted;
    steps.push_back(current_step);
  }

  json summary;
  summary["scenario"] = sc.name;
  summary["description"] = sc.description;
  summary["exo_mode"] = sc.mode == ExoMode::kNone
                            ? "none"
                            : (sc.mode == ExoMode::kZeroTorque ? "zero_torque" : "assist");
  summary["preset"] = sc.preset;
  summary["seed"] = sc.seed;
  summary["simulated_s"] = static_cast<double>(k) * dt;
  summary["fell"] = fall_time.has_value();
  summary["diverged"] = truth.diverged;
  summary["fall_time_s"] = fall_time ? json(*fall_time) : json(nullptr);
  summary["steps"] = landed;
  summary["controller_steps"] = steps;
  summary["balance_loss_time_s"] = balance_loss_time ? json(*balance_loss_time) : json(nullptr);
  summary["settle_s"] = sc.sim.settle_s;
  summary["max_com_drift_m"] = max_drift;
  summary["max_dcm_excursion_m"] = max_dcm;
  summary["recovery_time_s"] = recovery_time ? json(*recovery_time) : json(nullptr);
  json peak = json::object();
  for (int c = 0; c < sim::kCuffs; ++c) {
    peak[sim::kCuffNames[c]] = {{"force_n", peak_force[c]}, {"torque_nm", peak_torque[c]}};
  }
  summary["peak_interaction"] = sc.mode == ExoMode::kNone ? json::object() : peak;
  summary["human_effort_nm_s"] = effort;
  summary["exo_positive_work_j"] = exo_work;
  summary["realtime_factor"] = (static_cast<double>(k) * dt) / wall;
  summary["controller_com_model"] = controller ? json(ctl::to_string(cc.com_model)) : json(nullptr);
  summary["controller_dcm_error_m"] =
      error_ticks > 0 ? json{{"rms", std::sqrt(error_sq / static_cast<double>(error_ticks))},
                             {"max", error_max},
                             {"from_s", error_from},
                             {"to_s", std::min(error_to, fall_time.value_or(error_to))}}
                      : json(nullptr);

  // pass criteria
  json failures = json::array();
  const Criteria& cr = sc.criteria;
  if (cr.fell && *cr.fell != fall_time.has_value()) {
    failures.push_back(std::string("fell: expected ") + (*cr.fell ? "true" : "false"));
  }
  if (cr.max_com_drift_m && max_drift > *cr.max_com_drift_m) {
    failures.push_back("max_com_drift_m: " + std::to_string(max_drift) + " > " +
                       std::to_string(*cr.max_com_drift_m));
  }
  if (cr.max_dcm_excursion_m && max_dcm > *cr.max_dcm_excursion_m) {
    failures.push_back("max_dcm_excursion_m: " + std::to_string(max_dcm) + " > " +
                       std::to_string(*cr.max_dcm_excursion_m));
  }
  // counts of steps between their optional bounds
  const auto count = [&failures](const char* what, int n, const std::optional<int>& lo,
                                 const std::optional<int>& hi) {
    if (lo && n < *lo)
      failures.push_back(std::string(what) + ": " + std::to_string(n) + " < " +
                         std::to_string(*lo));
    if (hi && n > *hi)
      failures.push_back(std::string(what) + ": " + std::to_string(n) + " > " +
                         std::to_string(*hi));
  };
  const int n_landed = static_cast<int>(landed.size());
  const int n_steps = static_cast<int>(steps.size());
  count("steps", n_landed, cr.min_steps, cr.max_steps);
  count("controller steps", n_steps, cr.min_controller_steps, cr.max_controller_steps);
  summary["passed"] = failures.empty();
  summary["failures"] = failures;
  {
    std::ofstream out(out_dir / "summary.json");
    out << summary.dump(2) << '\n';
    if (!out) throw std::runtime_error("cannot write " + (out_dir / "summary.json").string());
  }
  if (truth.diverged) {
    throw std::runtime_error(
        "the simulation diverged at t = " + std::to_string(truth.time_s) +
        " s (non-finite or runaway state); the logs up to there are in " + out_dir.string() +
        "; check the damping and stiffness in models/sim.yaml against 2 I / dt");
  }
  if (isatty(2)) std::fprintf(stderr, "\r");
  std::printf(
      "%s: %s (%s, fell %s, max CoM drift %.3f m, max DCM excursion %.3f m, %d steps, %d "
      "controller steps, %.1fx real time) -> %s\n",
      sc.name.c_str(), failures.empty() ? "PASS" : "FAIL",
      summary["exo_mode"].get<std::string>().c_str(), fall_time ? "yes" : "no", max_drift, max_dcm,
      n_landed, n_steps, (static_cast<double>(k) * dt) / wall, (out_dir / "summary.json").c_str());
  for (const auto& f : failures) std::printf("  failed: %s\n", f.get<std::string>().c_str());
  return failures.empty() ? 0 : 1;
}

constexpr const char* kUsage =
    "usage: exo_scenario run SCENARIO.yaml --out DIR\n"
    "  Runs the simulator and the controller in one process (deterministic, faster than real\n"
    "  time) and writes DIR/summary.json and CSV logs (truth, human, cuffs, exo, controller).\n"
    "  Exit 0 when the scenario's criteria hold, 1 when they do not, 2 on bad input.\n";

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::cout << kUsage;
    return 0;
  }
  if (argc != 5 || std::string(argv[1]) != "run" || std::string(argv[3]) != "--out") {
    std::cerr << kUsage;
    return 2;
  }
  try {
    return run(argv[2], argv[4]);
  } catch (const std::exception& e) {
    std::cerr << "exo_scenario: " << e.what() << '\n';
    return 2;
  }
}
