// The sweep spec (apps/sweep.hpp): the spec files' helpers, the parameters a run varies, the grid
// and the random sample.
#include "exo/sim/sim_config.hpp"
#include "sweep.hpp"
#include "sweep_detail.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "exo/common/yaml_reader.hpp"

namespace exo::apps {

namespace fs = std::filesystem;
using common::ConfigError;
using nlohmann::json;

namespace detail {

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path.string() + ": cannot open the file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

/// splitmix64: a well-mixed 64-bit value of (seed, a, b), the same on every platform.
static std::uint64_t mix(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (a + 1) + 0xbf58476d1ce4e5b9ULL * (b + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

static double unit(std::uint64_t x) { return static_cast<double>(x >> 11) * 0x1.0p-53; }

/// The summary format and the model files every run loads: part of a sweep's identity.
std::string models_text() {
  return "\n--- summary v3 ---\n" + read_text(sim::default_sim_config_path()) +
         "\n--- controller ---\n" + read_text(controller::default_controller_config_path());
}

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

static double to_double(const std::string& where, const std::string& key, const std::string& v) {
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size() || !std::isfinite(d))
    throw ConfigError(where + ": key '" + key + "': value '" + v + "': expected a number");
  return d;
}

static double in_range(const std::string& where, const std::string& key, const std::string& v,
                       const Range& r) {
  const double d = to_double(where, key, v);
  if ((r.lo_open ? d <= r.lo : d < r.lo) || d > r.hi)
    throw ConfigError(where + ": key '" + key + "': value '" + v + "': expected a number in " +
                      (r.lo_open ? "(" : "[") + format_number(r.lo) + ", " + format_number(r.hi) +
                      "]");
  return d;
}

double in_range(const std::string& where, const std::string& key, const std::string& v, double lo,
                double hi) {
  return in_range(where, key, v, Range{lo, hi});
}

static std::string scalar_text(const std::string& where, const std::string& key,
                               const YAML::Node& n) {
  if (!n.IsScalar()) throw ConfigError(where + ": key '" + key + "': expected a number or a word");
  return n.Scalar();
}

YAML::Node load_yaml(const fs::path& path, const std::string& text) {
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsMap()) throw ConfigError(path.string() + ": expected a map at the top level");
    return root;
  } catch (const YAML::Exception& e) {
    throw ConfigError(path.string() + ": not valid YAML: " + e.what());
  }
}

void reject_unknown(const std::string& where, const YAML::Node& map,
                    const std::set<std::string>& known) {
  for (const auto& kv : map) {
    const std::string k = kv.first.as<std::string>();
    if (known.count(k) == 0) {
      std::string list;
      for (const auto& s : known) list.append(list.empty() ? "" : ", ").append(s);
      std::string m = where;
      m.append(": unknown key '").append(k).append("' (known: ").append(list).append(")");
      throw ConfigError(m);
    }
  }
}

/// key: value overrides of a map (a user, the fixed part of a sweep), checked on a scenario.
std::vector<std::pair<std::string, std::string>> overrides(const std::string& where,
                                                           const YAML::Node& map,
                                                           const Scenario& probe) {
  std::vector<std::pair<std::string, std::string>> out;
  if (!map) return out;
  if (!map.IsMap()) throw ConfigError(where + ": expected a map of parameter: value");
  for (const auto& kv : map) {
    const std::string k = kv.first.as<std::string>();
    const std::string v = scalar_text(where, k, kv.second);
    Scenario check = probe;
    apply_param(check, k, v, where);
    out.emplace_back(k, v);
  }
  return out;
}

/// name: {key: value} sets of overrides (a capture's users, a sweep's cases), each checked.
std::vector<std::pair<std::string, std::vector<std::pair<std::string, std::string>>>>
named_overrides(const std::string& where, const char* what, const YAML::Node& map,
                const Scenario& probe) {
  if (!map.IsMap() || map.size() == 0) {
    std::string m = where;
    m.append(": ").append(what).append(": expected a map of name: {parameter: value}");
    throw ConfigError(m);
  }
  std::vector<std::pair<std::string, std::vector<std::pair<std::string, std::string>>>> out;
  for (const auto& kv : map) {
    const std::string name = kv.first.as<std::string>();
    std::string at = where;
    at.append(": ").append(what).append(".").append(name);
    out.emplace_back(name, overrides(at, kv.second, probe));
  }
  return out;
}

/// calibration: it cannot detect that push.
void warn_calibration(const Scenario& sc, const std::string& what, double cal) {
  static bool said = false;
  if (said || sc.mode == ExoMode::kNone) return;
  for (const auto& p : sc.pushes) {
    if (p.start_s < cal) {
      std::fprintf(stderr,
                   "exo_scenario %s: warning: a push at %.2f s falls in the controller's %.1f s "
                   "calibration; the controller will not detect it\n",
                   what.c_str(), p.start_s, cal);
      said = true;
      return;
    }
  }
}

}  // namespace detail

using namespace detail;  // NOLINT(google-build-using-namespace): this file defines them

// --- parameters ---------------------------------------------------------------------------------

void apply_param(Scenario& sc, const std::string& key, const std::string& value,
                 const std::string& where) {
  const auto num = [&](const Range& r) { return in_range(where, key, value, r); };
  const auto each_push = [&](const std::function<void(sim::Push&)>& f) {
    if (sc.pushes.empty())
      throw ConfigError(where + ": key '" + key + "': the base scenario has no push to vary");
    for (auto& p : sc.pushes) f(p);
  };
  const auto choice = [&](const std::vector<std::string>& allowed) {
    if (std::find(allowed.begin(), allowed.end(), value) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list.append(list.empty() ? "" : ", ").append(a);
      throw ConfigError(where + ": key '" + key + "': value '" + value + "': expected one of " +
                        list);
    }
    return value;
  };
  if (key == "duration_s") {
    sc.duration_s = num(limits::kDurationS);
  } else if (key == "seed") {
    sc.seed = static_cast<std::uint64_t>(num(limits::kSeed));
    sc.sim.seed = sc.seed;
  } else if (key == "push.force_n") {
    const double f = num(limits::kPushForceN);
    each_push([f](sim::Push& p) { p.force_n = f; });
  } else if (key == "push.impulse_ns") {
    // the peak force of a push of this impulse: half-sine F T 2 / pi, ramp F T / 2, step F T
    const double j = num(Range{0.0, 2000.0});
    each_push([&](sim::Push& p) {
      const double shape = p.profile == sim::PushProfile::kHalfSine ? 2.0 / M_PI
                           : p.profile == sim::PushProfile::kRamp   ? 0.5
                                                                    : 1.0;
      p.force_n = j / (shape * p.duration_s);
      if (p.force_n > limits::kPushForceN.hi)
        throw ConfigError(where + ": key '" + key + "': value '" + value + "': " +
                          format_number(p.force_n) + " N over " + format_number(p.duration_s) +
                          " s is more than " + format_number(limits::kPushForceN.hi) + " N");
    });
  } else if (key == "push.direction_deg") {
    const double d = num(limits::kPushDirectionDeg);
    each_push([d](sim::Push& p) { p.direction_deg = d; });
  } else if (key == "push.duration_s") {
    const double d = num(limits::kPushDurationS);
    each_push([d](sim::Push& p) { p.duration_s = d; });
  } else if (key == "push.start_s") {
    const double t = num(Range{0.0, sc.duration_s});  // within the run, as in a scenario file
    each_push([t](sim::Push& p) { p.start_s = t; });
  } else if (key == "human.height_m") {
    sc.sim.subject.height_m = num(limits::kHeightM);
  } else if (key == "human.mass_kg") {
    sc.sim.subject.mass_kg = num(limits::kMassKg);
  } else if (key == "human.strength_scale") {
    sc.sim.human.strength_scale = num(limits::kStrengthScale);
  } else if (key == "human.reflex_delay_s") {
    sc.sim.human.reflex_delay_s = num(limits::kReflexDelayS);
  } else if (key == "human.cns_delay_s") {
    sc.sim.human.cns_delay_s = num(limits::kCnsDelayS);
  } else if (key == "human.step_reaction_delay_s") {
    sc.sim.human.step_reaction_delay_s = num(limits::kStepReactionDelayS);
  } else if (key == "human.stepping") {
    sc.sim.human.stepping = choice({"true", "false"}) == "true";
  } else if (key == "human.sway_scale") {
    // the balance layer's motor noise (models/sim.yaml human.balance.sway_*) times this: 0 none
    const double f = num(Range{0.0, 10.0});
    sc.sim.human.sway_cmp_ap_m *= f;
    sc.sim.human.sway_cmp_ml_m *= f;
  } else if (key == "human.swing_duration_s") {
    sc.sim.human.swing_duration_s = num(limits::kSwingDurationS);
  } else if (key == "human.step_length_gain") {
    sc.sim.human.step_length_gain = num(limits::kStepLengthGain);
  } else if (key == "human.max_steps") {
    sc.sim.human.max_steps = static_cast<int>(std::lround(num(limits::kMaxSteps)));
  } else if (key == "human.ankle_stiffness_mgh") {
    // both ankles' intrinsic plantar/dorsiflexion stiffness together as a fraction of the
    // reference subject's m g h (Loram & Lakie 2002 measured 91 +- 23 % in the sagittal plane);
    // scaled with the subject as all joint parameters are
    const double f = num(Range{0.0, 10.0, true});
    sc.sim.human.joints[sim::human::kAnklePlantarDorsi].k_intrinsic = f * kReferenceMghNm / 2.0;
  } else if (key == "stance.kind") {
    sc.stance_kind = choice(kStanceKinds);
    sc.sim.stance =
        stance_of(sc.stance_kind, sc.stance_length_m, sc.stance_width_m, sc.stance_left_leads);
  } else if (key == "stance.length_m") {
    sc.stance_length_m = num(limits::kStanceLengthM);
    sc.sim.stance =
        stance_of(sc.stance_kind, sc.stance_length_m, sc.stance_width_m, sc.stance_left_leads);
  } else if (key == "stance.width_m") {
    sc.stance_width_m = num(limits::kStanceWidthM);
    sc.sim.stance =
        stance_of(sc.stance_kind, sc.stance_length_m, sc.stance_width_m, sc.stance_left_leads);
  } else if (key == "stance.lead") {
    sc.stance_left_leads = choice({"left", "right"}) == "left";
    sc.sim.stance =
        stance_of(sc.stance_kind, sc.stance_length_m, sc.stance_width_m, sc.stance_left_leads);
  } else if (key == "push.torque_nm") {
    const double t = num(limits::kPushTorqueNm);
    each_push([t](sim::Push& p) { p.torque_nm = t; });
  } else if (key == "cuffs.stiffness_scale") {
    const double k = num(Range{0.0, 100.0, true});
    const auto defaults = sim::default_cuffs();
    for (std::size_t c = 0; c < sc.sim.cuffs.size(); ++c) {
      sc.sim.cuffs[c].k_translation_n_per_m = defaults[c].k_translation_n_per_m * k;
      sc.sim.cuffs[c].k_rotation_nm_per_rad = defaults[c].k_rotation_nm_per_rad * k;
      // damping with the square root: the same damping ratio
      sc.sim.cuffs[c].d_translation_n_s_per_m = defaults[c].d_translation_n_s_per_m * std::sqrt(k);
      sc.sim.cuffs[c].d_rotation_nm_s_per_rad = defaults[c].d_rotation_nm_s_per_rad * std::sqrt(k);
    }
  } else if (key == "exo.mode") {
    sc.mode = parse_exo_mode(choice(kExoModeNames));
    sc.sim.with_exo = sc.mode != ExoMode::kNone;
  } else if (key == "exo.preset") {
    sc.preset = choice(kPresetNames);
  } else if (key == "exo.com_model") {
    sc.com_model = choice(kComModelNames);
  } else if (key == "exo.controller") {
    try {
      (void)controller::load_controller_config(controller::default_controller_config_path(), value);
    } catch (const ConfigError& e) {
      throw ConfigError(where + ": key '" + key + "': value '" + value + "': " + e.what());
    }
    sc.controller = value;
  } else {
    throw ConfigError(
        where + ": unknown parameter '" + key +
        "' (known: duration_s, seed, push.force_n, push.impulse_ns, "
        "push.direction_deg, push.duration_s, push.start_s, human.height_m, "
        "human.mass_kg, human.strength_scale, human.reflex_delay_s, "
        "human.cns_delay_s, human.step_reaction_delay_s, human.stepping, "
        "human.sway_scale, human.swing_duration_s, human.step_length_gain, "
        "human.max_steps, human.ankle_stiffness_mgh, "
        "stance.kind, stance.length_m, stance.width_m, stance.lead, push.torque_nm, "
        "cuffs.stiffness_scale, exo.mode, exo.preset, exo.com_model, exo.controller)");
  }
}

// --- sweeps -------------------------------------------------------------------------------------

void apply_point(const SweepSpec& spec, Scenario& sc, const SweepPoint& point,
                 const std::string& where) {
  for (const auto& [k, v] : point.values) {
    if (k != "case") {
      apply_param(sc, k, v, where);
      continue;
    }
    const auto c = std::find_if(spec.cases.begin(), spec.cases.end(),
                                [&v = v](const auto& named) { return named.first == v; });
    std::string at = where;
    if (c == spec.cases.end()) throw ConfigError(at.append(": no case named '").append(v) + "'");
    at.append(": cases.").append(v);
    for (const auto& [ck, cv] : c->second) apply_param(sc, ck, cv, at);
  }
}

SweepSpec load_sweep(const fs::path& path) {
  const std::string text = read_text(path);
  const YAML::Node root = load_yaml(path, text);
  const std::string where = path.string();
  reject_unknown(
      where, root,
      {"name", "base", "sampling", "runs", "seed", "keep_logs", "fixed", "cases", "parameters"});
  SweepSpec spec;
  if (!root["name"] || !root["base"] || !root["parameters"])
    throw ConfigError(where + ": needs name, base (a scenario file) and parameters");
  spec.name = root["name"].as<std::string>();
  spec.base = path.parent_path() / root["base"].as<std::string>();
  spec.base_scenario = load_scenario(spec.base.string());
  const Scenario& base = spec.base_scenario;
  const std::string sampling = root["sampling"] ? root["sampling"].as<std::string>() : "grid";
  if (sampling != "grid" && sampling != "random")
    throw ConfigError(where + ": key 'sampling': value '" + sampling +
                      "': expected grid or random");
  spec.random = sampling == "random";
  if (spec.random) {
    if (!root["runs"]) throw ConfigError(where + ": sampling random needs runs: N");
    spec.runs = static_cast<int>(in_range(where, "runs", root["runs"].Scalar(), 1, 1e6));
    spec.seed = root["seed"] ? static_cast<std::uint64_t>(
                                   in_range(where, "seed", root["seed"].Scalar(), limits::kSeed))
                             : 1;
  } else if (root["runs"] || root["seed"]) {
    throw ConfigError(where + ": runs and seed are for sampling: random");
  }
  spec.keep_logs = root["keep_logs"] && root["keep_logs"].as<std::string>() == "true";
  spec.fixed = overrides(where + ": fixed", root["fixed"], base);
  Scenario probe = base;
  for (const auto& [k, v] : spec.fixed) apply_param(probe, k, v, where);
  const YAML::Node params = root["parameters"];
  if (!params.IsMap() || params.size() == 0)
    throw ConfigError(where + ": parameters: expected a map of parameter: values");
  for (const auto& kv : params) {
    SweepParam p;
    p.key = kv.first.as<std::string>();
    const std::string pw = where + ": parameters";
    const YAML::Node& n = kv.second;
    if (n.IsSequence()) {
      if (n.size() == 0) throw ConfigError(pw + ": key '" + p.key + "': an empty list");
      for (const auto& v : n) p.values.push_back(scalar_text(pw, p.key, v));
    } else if (n.IsMap()) {
      reject_unknown(pw + "." + p.key, n, {"min", "max", "count"});
      if (!n["min"] || !n["max"])
        throw ConfigError(pw + ": key '" + p.key + "': a range needs min and max");
      p.lo = to_double(pw, p.key + ".min", n["min"].Scalar());
      p.hi = to_double(pw, p.key + ".max", n["max"].Scalar());
      if (p.hi < p.lo) throw ConfigError(pw + ": key '" + p.key + "': max below min");
      if (spec.random) {
        if (n["count"]) throw ConfigError(pw + ": key '" + p.key + "': count is for grids");
        p.range = true;
        for (const double v : {p.lo, p.hi}) {
          Scenario check = probe;
          apply_param(check, p.key, format_number(v), pw);
        }
      } else {
        if (!n["count"]) throw ConfigError(pw + ": key '" + p.key + "': a grid range needs count");
        const int count =
            static_cast<int>(in_range(pw, p.key + ".count", n["count"].Scalar(), 1, 1000));
        for (int i = 0; i < count; ++i)
          p.values.push_back(format_number(
              count == 1 ? p.lo : p.lo + (p.hi - p.lo) * i / static_cast<double>(count - 1)));
      }
    } else {
      p.values.push_back(scalar_text(pw, p.key, n));
    }
    for (const auto& v : p.values) {
      Scenario check = probe;
      apply_param(check, p.key, v, pw);
    }
    spec.params.push_back(std::move(p));
  }
  if (const YAML::Node cases = root["cases"]) {
    spec.cases = named_overrides(where, "cases", cases, probe);
    SweepParam p;
    p.key = "case";
    for (const auto& [name, over] : spec.cases) {
      std::string at = where;
      at.append(": cases.").append(name);
      p.values.push_back(name);
      // a key in a case and among the parameters: which one wins would be a silent choice
      for (const auto& [k, v] : over) {
        for (const auto& q : spec.params) {
          if (q.key == k) {
            std::string m = at;
            m.append(": key '").append(k).append("' is also a parameter of the sweep");
            throw ConfigError(m);
          }
        }
      }
      // every grid value or range end with this case's values: a combination out of range (an
      // impulse too large for a short push, say) is found now, not in the middle of the sweep
      Scenario with_case = probe;
      for (const auto& [k, v] : over) apply_param(with_case, k, v, at);
      for (const auto& q : spec.params) {
        std::vector<std::string> vals = q.values;
        if (q.range) vals = {format_number(q.lo), format_number(q.hi)};
        for (const auto& v : vals) {
          Scenario check = with_case;
          apply_param(check, q.key, v, at + " with parameters");
        }
      }
    }
    spec.params.insert(spec.params.begin(), std::move(p));
  }
  if (!spec.random) {
    double n = 1;
    for (const auto& p : spec.params) n *= static_cast<double>(p.values.size());
    if (n > 1e6) throw ConfigError(where + ": the grid has more than 1000000 runs");
    spec.runs = static_cast<int>(n);
  }
  // the run directories' format and the models are part of the sweep: runs of an older exohil,
  // or of another sim.yaml or controller.yaml, are not resumed
  spec.hash = fnv1a(text + "\n--- base ---\n" + read_text(spec.base) + models_text());
  return spec;
}

std::vector<SweepPoint> expand(const SweepSpec& spec) {
  std::vector<SweepPoint> points;
  points.reserve(static_cast<std::size_t>(spec.runs));
  for (int i = 0; i < spec.runs; ++i) {
    SweepPoint pt;
    pt.index = i;
    std::size_t rest = static_cast<std::size_t>(i);
    std::vector<std::string> vals(spec.params.size());
    for (std::size_t j = spec.params.size(); j-- > 0;) {
      const SweepParam& p = spec.params[j];
      if (spec.random) {
        const double u = unit(mix(spec.seed, static_cast<std::uint64_t>(i), j));
        vals[j] = p.range
                      ? format_number(p.lo + (p.hi - p.lo) * u)
                      : p.values[std::min(
                            p.values.size() - 1,
                            static_cast<std::size_t>(u * static_cast<double>(p.values.size())))];
      } else {
        vals[j] = p.values[rest % p.values.size()];
        rest /= p.values.size();
      }
    }
    for (std::size_t j = 0; j < spec.params.size(); ++j)
      pt.values.emplace_back(spec.params[j].key, vals[j]);
    points.push_back(std::move(pt));
  }
  return points;
}

}  // namespace exo::apps
