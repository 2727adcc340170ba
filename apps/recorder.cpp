#include "recorder.hpp"

#include "step_metrics.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace exo::apps {
namespace {

using json = nlohmann::json;
namespace ctl = exo::controller;

/// A CSV log: numbers as std::ostream with setprecision(9) writes them (%.9g: std::to_chars with
/// precision 9 is specified to give printf's digits, several times faster), lines gathered and
/// written 64 kB at a time.
class Csv {
 public:
  Csv(const std::filesystem::path& path, const std::vector<std::string>& columns) : out_(path) {
    if (!out_) throw std::runtime_error("cannot write " + path.string());
    for (std::size_t i = 0; i < columns.size(); ++i) out_ << (i ? "," : "") << columns[i];
    out_ << '\n';
    lines_.reserve(kBuffer + 4096);
  }
  ~Csv() { flush(); }
  Csv(const Csv&) = delete;
  Csv& operator=(const Csv&) = delete;
  Csv& operator<<(double v) {
    if (!first_) lines_ += ',';
    char digits[32];
    const std::to_chars_result r =
        std::to_chars(digits, digits + sizeof digits, v, std::chars_format::general, 9);
    lines_.append(digits, r.ptr);
    first_ = false;
    return *this;
  }
  Csv& text(const std::string& v) {
    if (!first_) lines_ += ',';
    lines_ += v;
    first_ = false;
    return *this;
  }
  void end() {
    lines_ += '\n';
    first_ = true;
    if (lines_.size() >= kBuffer) write();
  }
  void flush() {
    write();
    out_.flush();
  }

 private:
  static constexpr std::size_t kBuffer = std::size_t{64} << 10;
  void write() {
    out_.write(lines_.data(), static_cast<std::streamsize>(lines_.size()));
    lines_.clear();
  }
  std::ofstream out_;
  std::string lines_;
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

}  // namespace

struct Recorder::Impl {
  Scenario sc;
  std::filesystem::path out_dir;
  std::optional<ctl::ComModel> com_model;
  double dt = 0.001;
  long ticks = 0;
  bool done = false;
  bool diverged = false;
  std::optional<double> diverged_at_s;  ///< the first tick whose state was no longer valid
  double last_time_s = 0.0;
  bool last_lifted = false;
  std::optional<Csv> truth_csv, human_csv, cuff_csv, exo_csv, ctl_csv;
  std::optional<std::ofstream> poses_csv;
  std::size_t human_links = 0, exo_links = 0;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  RunEnd end;
  std::optional<double> fall_time, balance_loss_time, error_at_detection;
  Eigen::Vector2d com0 = Eigen::Vector2d::Zero(), dcm0 = Eigen::Vector2d::Zero();
  double com_height0 = 0.0;
  double max_drift = 0.0, max_dcm = 0.0, effort = 0.0, exo_work = 0.0;
  std::array<double, sim::kCuffs> peak_force{}, peak_torque{};
  json steps = json::array();  // the controller's recovery-step episodes
  // landed steps: a foot off the ground (under kLiftedN) for at least kMinSwingS, then back on it
  // and carrying kLandedN: a resting foot whose load flickers about the contact threshold, or a
  // bounce, is no step (the shortest swing of a human step is ~0.25 s)
  static constexpr double kMinSwingS = 0.1;
  static constexpr double kLiftedN = 20.0;
  static constexpr double kLandedN = 100.0;
  json landed = json::array();
  std::vector<LandedStep> landed_steps;      // the same, for the step metrics
  std::array<Eigen::Vector2d, 2> feet0_m{};  // the feet at t = 0
  std::array<double, 2> off_since{-1.0, -1.0};
  std::array<double, 2> touch_at{-1.0, -1.0};
  std::array<Eigen::Vector2d, 2> xcom_at_touch{};  // the DCM (xCoM) at each foot's touchdown
  std::array<Eigen::Vector2d, 2> lift_position{};
  std::array<json, 2> plan_during{json(nullptr), json(nullptr)};
  std::array<json, 2> human_target_during{json(nullptr), json(nullptr)};
  bool in_step = false;
  json current_step;
  double step_push_end = 0.0;  // the end of the push the current recovery step answers
  double last_push_end = 0.0;
  std::optional<double> recovery_time;
  double still_since = -1.0;
  // the controller's DCM estimate against the true DCM, from the first push until 1 s after the
  // last one (or the fall); the two frames differ by a constant (the controller's origin is where
  // it calibrated), removed as their mean difference while it calibrates
  double error_from = 0.0, error_to = 0.0;
  Eigen::Vector2d estimate_offset = Eigen::Vector2d::Zero();
  long calibration_ticks = 0, error_ticks = 0;
  double error_sq = 0.0, error_max = 0.0;

  Impl(const Scenario& scenario, const std::filesystem::path& dir,
       std::optional<ctl::ComModel> model, bool csv_logs)
      : sc(scenario), out_dir(dir), com_model(model), dt(1.0 / scenario.sim.control_rate_hz) {
    std::filesystem::create_directories(out_dir);
    for (const auto& p : sc.pushes)
      last_push_end = std::max(last_push_end, p.start_s + p.duration_s);
    error_from = sc.pushes.empty() ? 0.0 : sc.duration_s;
    for (const auto& p : sc.pushes) error_from = std::min(error_from, p.start_s);
    error_to = sc.pushes.empty() ? sc.duration_s : std::min(sc.duration_s, last_push_end + 1.0);
    if (!csv_logs) return;
    const char* const axes[] = {"x", "y", "z"};
    truth_csv.emplace(out_dir / "truth.csv",
                      cat(cat(cat(cat({"time_s"}, names("com_", axes, 3, "_m")),
                                  names("com_velocity_", axes, 3, "_mps")),
                              {"dcm_x_m", "dcm_y_m", "cop_x_m", "cop_y_m", "pelvis_height_m",
                               "pelvis_roll_rad", "pelvis_pitch_rad", "pelvis_yaw_rad"}),
                          cat(names("push_force_", axes, 3, "_n"),
                              {"fell", "left_foot_x_m", "left_foot_y_m", "right_foot_x_m",
                               "right_foot_y_m", "left_foot_contact", "right_foot_contact",
                               "human_step_phase", "human_swing_leg", "human_step_target_x_m",
                               "human_step_target_y_m", "left_foot_force_n", "right_foot_force_n",
                               "left_foot_cop_x_m", "left_foot_cop_y_m", "right_foot_cop_x_m",
                               "right_foot_cop_y_m", "human_com_ref_x_m", "human_com_ref_y_m"})));
    human_csv.emplace(
        out_dir / "human.csv",
        cat(cat({"time_s"}, names("q_", sim::kHumanJointNames.data(), sim::kHumanJoints, "_rad")),
            names("muscle_torque_", sim::kHumanJointNames.data(), sim::kHumanJoints, "_nm")));
    std::vector<std::string> cuff_cols{"time_s"};
    for (const char* c : sim::kCuffNames) {
      for (const char* a : axes) cuff_cols.push_back(std::string(c) + "_force_" + a + "_n");
      for (const char* a : axes) cuff_cols.push_back(std::string(c) + "_torque_" + a + "_nm");
    }
    cuff_csv.emplace(out_dir / "cuffs.csv", cuff_cols);
    const auto* jn = sim::kExoJointNames.data();
    exo_csv.emplace(out_dir / "exo.csv", cat(cat(cat(cat({"time_s"}, names("q_", jn, 6, "_rad")),
                                                     names("q_desired_", jn, 6, "_rad")),
                                                 names("tau_command_", jn, 6, "_nm")),
                                             names("tau_applied_", jn, 6, "_nm")));
    open_poses();
    ctl_csv.emplace(out_dir / "controller.csv",
                    std::vector<std::string>{
                        "time_s", "mode", "reason", "dcm_x_m", "dcm_y_m", "com_x_m", "com_y_m",
                        "balance_distance2", "step_active", "swing_leg", "cop_target_x_m",
                        "cop_target_y_m", "step_duration_s", "step_elapsed_s", "qp_status"});
  }

  /// poses.csv, its header from the models' URDFs, written beside it for viewers.
  void open_poses() {
    const auto urdf_file = [&](const char* name, const std::string& text) {
      std::ofstream f(out_dir / name);
      f << text;
      if (!f) throw std::runtime_error("cannot write " + (out_dir / name).string());
    };
    const std::string human = sim::human_urdf(sc.sim.subject);
    std::vector<std::string> links = sim::urdf_link_names(human, "human model");
    human_links = links.size();
    urdf_file("human.urdf", human);
    if (sc.sim.with_exo) {
      const std::string exo = sim::exo_urdf(sc.sim.subject);
      const std::vector<std::string> exo_names = sim::urdf_link_names(exo, "exo model");
      exo_links = exo_names.size();
      links.insert(links.end(), exo_names.begin(), exo_names.end());
      urdf_file("exo.urdf", exo);
    }
    poses_csv.emplace(out_dir / "poses.csv");
    if (!*poses_csv) throw std::runtime_error("cannot write " + (out_dir / "poses.csv").string());
    std::ofstream& f = *poses_csv;
    f << "time_s";
    for (const std::string& l : links)
      for (const char* c : {".x", ".y", ".z", ".qx", ".qy", ".qz", ".qw"}) f << ',' << l << c;
    f << '\n';
  }

  void write_poses(const sim::BodyPoses& p) {
    if (!poses_csv) return;
    if (p.human.size() != human_links || p.exo.size() != exo_links)
      throw std::runtime_error("poses of " + std::to_string(p.human.size()) + " human and " +
                               std::to_string(p.exo.size()) + " exo links; the models have " +
                               std::to_string(human_links) + " and " + std::to_string(exo_links));
    // 0.1 mm and 1e-5 of a unit quaternion: plenty to look at, a fifth of the full precision's size
    // (std::to_chars in fixed notation: printf's %.4f and %.5f digits)
    // room for 7 values of up to 316 characters (a diverged body's 1e308 m in fixed notation)
    char line[7 * 320];
    std::ofstream& f = *poses_csv;
    char* at = std::to_chars(line, line + sizeof line, p.time_s, std::chars_format::fixed, 3).ptr;
    f.write(line, at - line);
    const auto put = [&](double v, int precision) {
      *at++ = ',';
      at = std::to_chars(at, line + sizeof line, v, std::chars_format::fixed, precision).ptr;
    };
    for (const auto* body : {&p.human, &p.exo}) {
      for (const sim::LinkPose& l : *body) {
        const Eigen::Quaterniond& q = l.orientation;
        at = line;
        for (int i = 0; i < 3; ++i) put(l.position_m[i], 4);
        for (const double c : {q.x(), q.y(), q.z(), q.w()}) put(c, 5);
        f.write(line, at - line);
      }
    }
    f << '\n';
  }

  /// One row of each CSV log.
  void write_logs(const sim::Truth& truth, const sim::ExoCommand& applied,
                  const ctl::ControllerStatus& status, bool controller) {
    (*truth_csv) << truth.time_s;
    for (int i = 0; i < 3; ++i) (*truth_csv) << truth.com_m[i];
    for (int i = 0; i < 3; ++i) (*truth_csv) << truth.com_velocity_mps[i];
    (*truth_csv) << truth.dcm_m.x() << truth.dcm_m.y() << truth.cop_m.x() << truth.cop_m.y()
                 << truth.pelvis_height_m << truth.pelvis_rpy_rad.x() << truth.pelvis_rpy_rad.y()
                 << truth.pelvis_rpy_rad.z();
    for (int i = 0; i < 3; ++i) (*truth_csv) << truth.push_force_n[i];
    (*truth_csv) << (truth.fell ? 1.0 : 0.0);
    for (const auto& c : truth.foot_centre_m) (*truth_csv) << c.x() << c.y();
    for (bool c : truth.foot_contact) (*truth_csv) << (c ? 1.0 : 0.0);
    (*truth_csv) << static_cast<double>(truth.human_step_phase)
                 << static_cast<double>(truth.human_swing_leg) << truth.human_step_target_m.x()
                 << truth.human_step_target_m.y();
    for (double f : truth.foot_force_n) (*truth_csv) << f;
    for (const auto& c : truth.foot_cop_m) (*truth_csv) << c.x() << c.y();
    (*truth_csv) << truth.human_com_ref_m.x() << truth.human_com_ref_m.y();
    (*truth_csv).end();
    (*human_csv) << truth.time_s;
    for (double q : truth.human_q_rad) (*human_csv) << q;
    for (double t : truth.muscle_torque_nm) (*human_csv) << t;
    (*human_csv).end();
    (*cuff_csv) << truth.time_s;
    for (const auto& w : truth.cuff_on_human) {
      for (int i = 0; i < 3; ++i) (*cuff_csv) << w.force_n[i];
      for (int i = 0; i < 3; ++i) (*cuff_csv) << w.torque_nm[i];
    }
    (*cuff_csv).end();
    (*exo_csv) << truth.time_s;
    for (double q : truth.exo_q_rad) (*exo_csv) << q;
    for (int i = 0; i < 6; ++i) (*exo_csv) << (controller ? status.q_desired_rad[i] : 0.0);
    for (double t : applied.torque_nm) (*exo_csv) << t;
    for (double t : truth.exo_torque_nm) (*exo_csv) << t;
    (*exo_csv).end();
    if (controller) {
      (*ctl_csv) << truth.time_s;
      (*ctl_csv).text(ctl::to_string(status.mode)).text(ctl::to_string(status.reason));
      (*ctl_csv) << status.dcm_m.x() << status.dcm_m.y() << status.com_m.x() << status.com_m.y()
                 << status.balance_distance2 << (status.step_active ? 1.0 : 0.0);
      (*ctl_csv).text(ctl::leg_name(status.plan.swing_leg));
      (*ctl_csv) << status.plan.cop_target_m.x() << status.plan.cop_target_m.y()
                 << status.plan.duration_s << status.plan.elapsed_s;
      (*ctl_csv).text(ctl::to_string(status.plan.qp_status));
      (*ctl_csv).end();
    }
  }

  void record(const sim::Truth& truth, const sim::ExoCommand& applied,
              const ctl::ControllerStatus& status) {
    const bool controller = com_model.has_value();
    if (controller) {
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
        if (!balance_loss_time) {
          balance_loss_time = truth.time_s;
          // what the swing-leg choice and the plan start from (calibration offset removed)
          if (calibration_ticks > 0) {
            error_at_detection =
                (d - estimate_offset / static_cast<double>(calibration_ticks)).norm();
          }
        }
        const int sw = status.plan.swing_leg == ctl::Leg::kLeft ? 0 : 1;
        // the swing foot where the step starts: the reference of the step's direction
        current_step =
            json{{"leg", ctl::leg_name(status.plan.swing_leg)},
                 {"lift_off_time_s", truth.time_s},
                 {"swing_from_m", {truth.foot_centre_m[sw].x(), truth.foot_centre_m[sw].y()}}};
        step_push_end = 0.0;
        for (const auto& p : sc.pushes)
          if (p.start_s <= truth.time_s)
            step_push_end = std::max(step_push_end, p.start_s + p.duration_s);
      }
      if (in_step) {
        // when the swing foot left the ground (the step began at the balance loss); with the
        // step begun at the person's lift-off (step.start: lift_off) its leg is known from then,
        // or from when the exo led it (step.lead_after_s): the leg only changes then
        if (status.plan.lifted && !current_step.contains("foot_off_time_s"))
          current_step["foot_off_time_s"] = truth.time_s;
        if (current_step["leg"] != ctl::leg_name(status.plan.swing_leg)) {
          const int sw = status.plan.swing_leg == ctl::Leg::kLeft ? 0 : 1;
          current_step["leg"] = ctl::leg_name(status.plan.swing_leg);
          current_step["swing_from_m"] = {truth.foot_centre_m[sw].x(), truth.foot_centre_m[sw].y()};
        }
        const json position = {status.plan.cop_target_m.x(), status.plan.cop_target_m.y()};
        current_step["planned_position_m"] = position;
        current_step["planned_duration_s"] = status.plan.duration_s;
        // the plan once the whole impulse is in (the DCM estimate moves most during the push)
        if (!current_step.contains("plan_after_push") && truth.time_s >= step_push_end) {
          current_step["plan_after_push"] = {{"time_s", truth.time_s},
                                             {"position_m", position},
                                             {"duration_s", status.plan.duration_s}};
        }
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
      if (truth.foot_force_n[f] < kLiftedN) {
        touch_at[f] = -1.0;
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
        if (touch_at[f] < 0.0) {  // first contact: the touchdown, and the xCoM then
          touch_at[f] = truth.time_s;
          xcom_at_touch[f] = truth.dcm_m - truth.origin_m;
        }
        if (truth.foot_force_n[f] < kLandedN) continue;  // not carrying load yet
        if (touch_at[f] - off_since[f] >= kMinSwingS && !truth.fell) {
          const Eigen::Vector2d p = truth.foot_centre_m[f];
          landed.push_back(
              json{{"leg", f == 0 ? "left" : "right"},
                   {"lift_off_time_s", off_since[f]},
                   {"touchdown_time_s", touch_at[f]},
                   {"lifted_from_m", {lift_position[f].x(), lift_position[f].y()}},
                   {"landed_position_m", {p.x(), p.y()}},
                   {"xcom_at_touchdown_m", {xcom_at_touch[f].x(), xcom_at_touch[f].y()}},
                   {"planned_position_m", plan_during[f]},
                   {"human_target_m", human_target_during[f]}});
          landed_steps.push_back(LandedStep{f, off_since[f], touch_at[f], p});
        }
        off_since[f] = -1.0;
        touch_at[f] = -1.0;
      }
    }
    if (ticks == 0) {
      com0 = truth.com_m.head<2>();
      com_height0 = truth.com_m.z();
      dcm0 = truth.dcm_m;
      feet0_m = truth.foot_centre_m;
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
    if (truth_csv) write_logs(truth, applied, status, controller);
    done = end.update(truth);
    fall_time = end.fall_time_s();
    diverged = truth.diverged;
    if (diverged && !diverged_at_s) diverged_at_s = truth.time_s;
    last_time_s = truth.time_s;
    origin = truth.origin_m;
    last_lifted = status.plan.lifted;
    ++ticks;
    // on disk every simulated second: a process that dies keeps its logs up to there
    if (ticks % 1000 == 0) {
      for (auto* c : {&truth_csv, &human_csv, &cuff_csv, &exo_csv, &ctl_csv})
        if (c->has_value()) (*c)->flush();
    }
  }

  RunOutcome finish(double wall) {
    if (in_step) {  // a step still running when the run stopped
      current_step["touchdown_time_s"] = nullptr;
      current_step["end_reason"] = "run_ended";
      current_step["landed_position_m"] = nullptr;
      current_step["foot_lifted"] = last_lifted;
      steps.push_back(current_step);
    }

    json summary;
    summary["scenario"] = sc.name;
    summary["description"] = sc.description;
    summary["exo_mode"] = to_string(sc.mode);
    summary["preset"] = sc.preset;
    summary["seed"] = sc.seed;
    // what was run, so that a run directory describes itself (a sweep's fixed values included)
    summary["subject"] = {{"height_m", sc.sim.subject.height_m},
                          {"mass_kg", sc.sim.subject.mass_kg},
                          {"strength_scale", sc.sim.human.strength_scale},
                          {"stepping", sc.sim.human.stepping},
                          {"step_reaction_delay_s", sc.sim.human.step_reaction_delay_s},
                          {"step_length_gain", sc.sim.human.step_length_gain},
                          {"max_steps", sc.sim.human.max_steps}};
    // the feet at t = 0: the sole centres relative to the point between them
    summary["stance"] = {{"kind", sc.sim.stance.given ? sc.stance_kind : "side_by_side"},
                         {"left_m", {sc.sim.stance.left_m.x(), sc.sim.stance.left_m.y()}},
                         {"right_m", {sc.sim.stance.right_m.x(), sc.sim.stance.right_m.y()}},
                         {"given", sc.sim.stance.given}};
    summary["pushes"] = json::array();
    for (const auto& p : sc.pushes) {
      summary["pushes"].push_back({{"start_s", p.start_s},
                                   {"duration_s", p.duration_s},
                                   {"force_n", p.force_n},
                                   {"direction_deg", p.direction_deg},
                                   {"height_m", p.height_m},
                                   {"torque_nm", p.torque_nm}});
    }
    // the support centre at t = 0, world: the origin of the logs' feet, CoP and plan positions
    // (poses.csv is in the world frame)
    summary["origin_m"] = {origin.x(), origin.y()};
    summary["simulated_s"] = static_cast<double>(ticks) * dt;
    summary["standing_com_height_m"] = com_height0;  // of person and exo together, at t = 0
    summary["fell"] = fall_time.has_value();
    // only the feet touch the ground: a body that has fallen sinks through it and may blow up
    // while lying there. Its outcome (the fall) was decided before that, so the run stands
    const bool after_fall = diverged && fall_time && diverged_at_s && *fall_time < *diverged_at_s;
    summary["diverged"] = diverged && !after_fall;
    summary["diverged_after_fall_s"] =
        after_fall ? json(*diverged_at_s - *fall_time) : json(nullptr);
    summary["fall_time_s"] = fall_time ? json(*fall_time) : json(nullptr);
    summary["steps"] = landed;
    summary["controller_steps"] = steps;
    // recovery steps the person did not take: the foot never lifted
    summary["controller_steps_no_lift_off"] = std::count_if(
        steps.begin(), steps.end(), [](const json& st) { return !st.value("foot_lifted", true); });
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
    summary["realtime_factor"] = (static_cast<double>(ticks) * dt) / wall;
    summary["controller_com_model"] = com_model ? json(ctl::to_string(*com_model)) : json(nullptr);
    summary["controller_preset"] = com_model ? json(sc.controller) : json(nullptr);
    summary["controller_dcm_error_m"] =
        error_ticks > 0
            ? json{{"rms", std::sqrt(error_sq / static_cast<double>(error_ticks))},
                   {"max", error_max},
                   {"at_detection", error_at_detection ? json(*error_at_detection) : json(nullptr)},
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
    // the Eurobench push-recovery indicators of the steps after the first push
    const StepMetrics metrics =
        step_metrics(landed_steps, feet0_m, sc.pushes.empty() ? 0.0 : error_from);
    summary["step_metrics"] = {{"after_s", metrics.after_s},
                               {"count", metrics.length_m.size()},
                               {"length_m", metrics.length_m},
                               {"width_m", metrics.width_m},
                               {"time_s", metrics.time_s}};
    write_eurobench(out_dir / "eurobench", metrics);
    summary["passed"] = failures.empty();
    summary["failures"] = failures;
    {
      std::ofstream out(out_dir / "summary.json");
      out << summary.dump(2) << '\n';
      if (!out) throw std::runtime_error("cannot write " + (out_dir / "summary.json").string());
    }
    if (diverged && !after_fall) {
      throw std::runtime_error(
          "the simulation diverged at t = " + std::to_string(last_time_s) +
          " s (non-finite or runaway state); the logs up to there are in " + out_dir.string() +
          "; check the damping and stiffness in models/sim.yaml against 2 I / dt (or set "
          "physics.muscle_damping: implicit)");
    }
    std::ostringstream report;
    char line[512];
    std::snprintf(line, sizeof line,
                  "%s: %s (%s, fell %s, max CoM drift %.3f m, max DCM excursion %.3f m, %d steps, "
                  "%d controller steps, %.1fx real time) -> %s\n",
                  sc.name.c_str(), failures.empty() ? "PASS" : "FAIL",
                  summary["exo_mode"].get<std::string>().c_str(), fall_time ? "yes" : "no",
                  max_drift, max_dcm, n_landed, n_steps, (static_cast<double>(ticks) * dt) / wall,
                  (out_dir / "summary.json").c_str());
    report << line;
    if (after_fall) {
      std::snprintf(line, sizeof line,
                    "  note: the simulation diverged %.3f s after the fall (the body lying on the "
                    "ground, where only the feet collide); the fall stands\n",
                    *diverged_at_s - *fall_time);
      report << line;
    }
    for (const auto& f : failures) report << "  failed: " << f.get<std::string>() << '\n';
    return RunOutcome{failures.empty(), report.str()};
  }
};

Recorder::Recorder(const Scenario& scenario, const std::filesystem::path& out_dir,
                   std::optional<controller::ComModel> com_model, bool csv_logs)
    : impl_(std::make_unique<Impl>(scenario, out_dir, com_model, csv_logs)) {}

Recorder::~Recorder() = default;

void Recorder::record(const sim::Truth& truth, const sim::ExoCommand& applied,
                      const controller::ControllerStatus* status) {
  static const controller::ControllerStatus no_controller{};
  impl_->record(truth, applied, status != nullptr ? *status : no_controller);
}

void Recorder::poses(const sim::BodyPoses& poses) { impl_->write_poses(poses); }

std::uint64_t pose_every(double control_rate_hz) noexcept {
  return static_cast<std::uint64_t>(std::max(1L, std::lround(control_rate_hz / kPoseRateHz)));
}

bool RunEnd::update(const sim::Truth& truth) noexcept {
  if (truth.fell && !fall_time_) fall_time_ = truth.time_s;
  // on the ground: the rest would only be lying there
  if (fall_time_ && truth.time_s > *fall_time_ + 0.5) done_ = true;
  return done_;
}

bool Recorder::done() const noexcept { return impl_->done; }

RunOutcome Recorder::finish(double wall_s) { return impl_->finish(wall_s); }

}  // namespace exo::apps
