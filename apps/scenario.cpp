#include "scenario.hpp"

#include "exo/common/yaml_reader.hpp"
#include "exo/sim/sim_config.hpp"

namespace exo::apps {
namespace {
using common::kInf;
using common::Section;

double num(Section& s, const std::string& key, const Range& r) {
  return s.number(key, r.lo, r.hi, r.lo_open);
}
}  // namespace

sim::Stance stance_of(const std::string& kind, double length_m, double width_m, bool left_leads) {
  sim::Stance st;
  st.given = true;
  const double lead = left_leads ? 1.0 : -1.0;
  if (kind == "tandem") width_m = 0.0;
  if (kind == "side_by_side") length_m = 0.0;
  st.left_m = Eigen::Vector2d(0.5 * lead * length_m, 0.5 * width_m);
  st.right_m = Eigen::Vector2d(-0.5 * lead * length_m, -0.5 * width_m);
  return st;
}

sim::Stance load_stance(common::Section s, Scenario& sc) {
  const std::string kind = s.choice("kind", kStanceKinds);
  double length = 0.0, width = 0.0;
  if (kind == "side_by_side") {
    width = num(s, "width_m", limits::kStanceWidthM);
  } else if (kind == "staggered") {
    length = num(s, "length_m", limits::kStanceLengthM);
    width = num(s, "width_m", limits::kStanceWidthM);
  } else if (kind == "tandem") {
    length = num(s, "length_m", limits::kStanceLengthM);
  } else {  // angled: the line between the feet at angle_deg from side by side
    const double angle = num(s, "angle_deg", limits::kStanceAngleDeg) * M_PI / 180.0;
    const double distance = num(s, "distance_m", limits::kStanceLengthM);
    length = distance * std::sin(angle);
    width = distance * std::cos(angle);
  }
  const bool left_leads = kind == "side_by_side" || s.choice("lead", {"left", "right"}) == "left";
  s.done();
  sc.stance_kind = kind;
  sc.stance_length_m = length;
  sc.stance_width_m = width;
  sc.stance_left_leads = left_leads;
  return stance_of(kind, length, width, left_leads);
}

ExoMode parse_exo_mode(const std::string& name) {
  return name == "none" ? ExoMode::kNone
                        : (name == "zero_torque" ? ExoMode::kZeroTorque : ExoMode::kAssist);
}

Scenario load_scenario(const std::string& path) {
  Scenario sc;
  sim::load_sim_params(sim::default_sim_config_path(), sc.sim);
  Section root = Section::load(path);
  sc.name = root.text("name");
  sc.description = root.text("description");
  sc.duration_s = num(root, "duration_s", limits::kDurationS);
  sc.seed = static_cast<std::uint64_t>(root.integer("seed", 0, static_cast<int>(limits::kSeed.hi)));
  {
    Section h = root.section("human");
    sc.sim.subject.height_m = num(h, "height_m", limits::kHeightM);
    sc.sim.subject.mass_kg = num(h, "mass_kg", limits::kMassKg);
    sc.sim.human.strength_scale = num(h, "strength_scale", limits::kStrengthScale);
    sc.sim.human.reflex_delay_s = num(h, "reflex_delay_s", limits::kReflexDelayS);
    sc.sim.human.cns_delay_s = num(h, "cns_delay_s", limits::kCnsDelayS);
    // the stepping reflex's knobs default to models/sim.yaml
    if (h.has("stepping")) sc.sim.human.stepping = h.boolean("stepping");
    sc.sim.human.step_reaction_delay_s =
        h.number_or("step_reaction_delay_s", sc.sim.human.step_reaction_delay_s,
                    limits::kStepReactionDelayS.lo, limits::kStepReactionDelayS.hi);
    sc.sim.human.swing_duration_s =
        h.number_or("swing_duration_s", sc.sim.human.swing_duration_s, limits::kSwingDurationS.lo,
                    limits::kSwingDurationS.hi);
    sc.sim.human.step_length_gain =
        h.number_or("step_length_gain", sc.sim.human.step_length_gain, limits::kStepLengthGain.lo,
                    limits::kStepLengthGain.hi);
    if (h.has("max_steps")) {
      sc.sim.human.max_steps = h.integer("max_steps", static_cast<int>(limits::kMaxSteps.lo),
                                         static_cast<int>(limits::kMaxSteps.hi));
    }
    h.done();
  }
  if (root.has("stance")) sc.sim.stance = load_stance(root.section("stance"), sc);
  {
    Section e = root.section("exo");
    sc.mode = parse_exo_mode(e.choice("mode", kExoModeNames));
    sc.preset = e.choice("preset", kPresetNames);
    if (e.has("com_model")) sc.com_model = e.choice("com_model", kComModelNames);
    if (e.has("controller")) {
      sc.controller = e.text("controller");
      try {
        (void)controller::load_controller_config(controller::default_controller_config_path(),
                                                 sc.controller);
      } catch (const common::ConfigError& err) {
        e.fail("controller", YAML::Node(sc.controller),
               std::string("a preset of the controller configuration (") + err.what() + ")");
      }
    }
    e.done();
  }
  sc.sim.with_exo = sc.mode != ExoMode::kNone;
  sc.sim.seed = sc.seed;
  for (Section p : root.list("pushes")) {
    sim::Push push;
    push.start_s = p.number("start_s", 0.0, sc.duration_s);
    push.duration_s = num(p, "duration_s", limits::kPushDurationS);
    push.force_n = num(p, "force_n", limits::kPushForceN);
    push.direction_deg = num(p, "direction_deg", limits::kPushDirectionDeg);
    push.height_m = p.number_or("height_m", 0.3, 0.0, 1.0);
    push.torque_nm =
        p.number_or("torque_nm", 0.0, -limits::kPushTorqueNm.hi, limits::kPushTorqueNm.hi);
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

controller::ControllerConfig controller_config(const std::string& path, ExoMode mode,
                                               const std::string& preset,
                                               const std::optional<std::string>& com_model,
                                               const std::string& controller) {
  controller::ControllerConfig cc = controller::load_controller_config(path, controller);
  cc.step.weights = controller::find_weight_preset(cc.step, preset);
  cc.step.weight_preset = preset;
  if (com_model) cc.com_model = controller::parse_com_model(*com_model);
  if (mode == ExoMode::kZeroTorque) {
    // transparent: the controller still estimates, detects and plans, but renders no stiffness
    cc.impedance.stiffness_nm_per_rad.fill(0.0);
    cc.impedance.damping_nm_s_per_rad.fill(0.0);
  }
  return cc;
}

controller::ControllerConfig controller_config_for(const Scenario& sc) {
  return controller_config(controller::default_controller_config_path(), sc.mode, sc.preset,
                           sc.com_model, sc.controller);
}

const char* to_string(ExoMode mode) noexcept {
  return mode == ExoMode::kNone ? "none"
                                : (mode == ExoMode::kZeroTorque ? "zero_torque" : "assist");
}

}  // namespace exo::apps
