#include "sweep.hpp"

#include "exo/sim/sim_config.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>
#include <yaml-cpp/yaml.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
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
#include "scenario_run.hpp"

namespace exo::apps {

namespace fs = std::filesystem;
using common::ConfigError;
using nlohmann::json;

namespace {

// --- small helpers ------------------------------------------------------------------------------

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
std::uint64_t mix(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (a + 1) + 0xbf58476d1ce4e5b9ULL * (b + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double unit(std::uint64_t x) { return static_cast<double>(x >> 11) * 0x1.0p-53; }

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

double to_double(const std::string& where, const std::string& key, const std::string& v) {
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || end != v.c_str() + v.size() || !std::isfinite(d))
    throw ConfigError(where + ": key '" + key + "': value '" + v + "': expected a number");
  return d;
}

double in_range(const std::string& where, const std::string& key, const std::string& v,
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

std::string scalar_text(const std::string& where, const std::string& key, const YAML::Node& n) {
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

json read_json(const fs::path& path);
void write_json(const fs::path& path, const json& j);

// --- processes ----------------------------------------------------------------------------------

/// A run to do in a child process: its directory and scenario.
struct Job {
  fs::path dir;
  Scenario scenario;
  json point;  ///< what the run is (a sweep's point.json), written beside its results
};

/// How a run ended.
struct Finished {
  fs::path dir;
  bool ok = false;  ///< summary.json written (criteria passed or not)
  std::string error;
};

/// Runs jobs in at most `jobs` child processes. A job runs in DIR.tmp and is renamed to DIR when
/// it wrote its summary; otherwise to DIR.failed (its log kept), and a later call runs it again.
class Pool {
 public:
  Pool(int jobs, bool keep_logs) : jobs_(std::max(1, jobs)), keep_logs_(keep_logs) {}
  ~Pool() {
    for (const auto& r : running_) (void)kill(r.first, SIGKILL);
    for (const auto& r : running_) (void)waitpid(r.first, nullptr, 0);
  }
  Pool(const Pool&) = delete;
  Pool& operator=(const Pool&) = delete;

  [[nodiscard]] bool full() const { return static_cast<int>(running_.size()) >= jobs_; }
  [[nodiscard]] bool idle() const { return running_.empty(); }

  void start(const Job& job) {
    const fs::path tmp = job.dir.string() + ".tmp";
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    if (!job.point.is_null()) write_json(tmp / "point.json", job.point);
    std::fflush(stdout);
    std::fflush(stderr);
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
    if (pid == 0) _exit(child(job, tmp));
    running_.emplace(pid, job.dir);
  }

  /// Waits for one child to end.
  Finished wait_one() {
    int status = 0;
    pid_t pid = -1;
    do {
      pid = waitpid(-1, &status, 0);
    } while (pid < 0 && errno == EINTR);
    if (pid < 0) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    const auto it = running_.find(pid);
    if (it == running_.end()) throw std::runtime_error("waitpid: a child that is not a run");
    Finished f;
    f.dir = it->second;
    running_.erase(it);
    const fs::path tmp = f.dir.string() + ".tmp";
    const bool exited = WIFEXITED(status);
    const int code = exited ? WEXITSTATUS(status) : -1;
    f.ok = exited && (code == 0 || code == 1) && fs::exists(tmp / "summary.json");
    // a simulation that diverged (exit 2) still wrote its summary: an outcome, marked as such
    if (exited && code == 2 && fs::exists(tmp / "summary.json"))
      f.ok = read_json(tmp / "summary.json").value("diverged", false);
    if (f.ok) {
      fs::remove_all(f.dir);
      fs::remove_all(f.dir.string() + ".failed");
      fs::rename(tmp, f.dir);
    } else {
      f.error = exited ? last_error_line(tmp / "log.txt", code)
                       : "killed by signal " + std::to_string(WTERMSIG(status));
      const fs::path failed = f.dir.string() + ".failed";
      fs::remove_all(failed);
      fs::rename(tmp, failed);
    }
    return f;
  }

 private:
  int child(const Job& job, const fs::path& tmp) const {
    const int fd = open((tmp / "log.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      (void)dup2(fd, 1);
      (void)dup2(fd, 2);
      (void)close(fd);
    }
    try {
      RunOptions o;
      o.keep_logs = keep_logs_;
      const RunOutcome out = run_scenario(job.scenario, tmp, o);
      std::fputs(out.report.c_str(), stdout);
      std::fflush(stdout);
      return out.passed ? 0 : 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "exo_scenario: %s\n", e.what());
      std::fflush(stderr);
      return 2;
    }
  }

  static std::string last_error_line(const fs::path& log, int code) {
    std::ifstream in(log);
    std::string line, last;
    while (std::getline(in, line))
      if (line.rfind("exo_scenario: ", 0) == 0) last = line.substr(14);
    return last.empty() ? "exit " + std::to_string(code) : last;
  }

  int jobs_;
  bool keep_logs_;
  std::map<pid_t, fs::path> running_;
};

/// Progress on stderr: at most one line a second, and the last.
class Progress {
 public:
  Progress(std::string what, int total) : what_(std::move(what)), total_(total) {}
  void update(int done, int failed, bool last = false) {
    const auto now = std::chrono::steady_clock::now();
    if (!last && now - printed_ < std::chrono::seconds(1)) return;
    printed_ = now;
    const double el = std::chrono::duration<double>(now - t0_).count();
    const int fresh = done - resumed_;
    std::fprintf(stderr, "%s: %d / %d runs (%d resumed, %d failed), %.0f s", what_.c_str(), done,
                 total_, resumed_, failed, el);
    if (fresh > 0 && done < total_)
      std::fprintf(stderr, ", about %.0f s left", el / fresh * (total_ - done));
    std::fprintf(stderr, "\n");
  }
  void resumed(int n) { resumed_ = n; }

 private:
  std::string what_;
  int total_;
  int resumed_ = 0;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point printed_{};
};

json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error(path.string() + ": not valid JSON: " + e.what());
  }
}

void write_json(const fs::path& path, const json& j) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << '\n';
    if (!out) throw std::runtime_error("cannot write " + path.string());
  }
  fs::rename(tmp, path);
}

std::string csv_cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_number_integer() || v.is_number_unsigned()) return std::to_string(v.get<long long>());
  if (v.is_number()) return format_number(v.get<double>());
  std::string s = v.is_string() ? v.get<std::string>() : v.dump();
  if (s.find_first_of(",\"\n") != std::string::npos) {
    std::string q = "\"";
    for (const char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  }
  return s;
}

/// The first element of a step metric, or null.
json first_of(const json& s, const char* key) {
  const json& m = s["step_metrics"];
  return m.contains(key) && !m[key].empty() ? m[key][0] : json(nullptr);
}

/// A field of the controller's first recovery step as planned once the push had ended, or null.
json first_plan(const json& s, const char* key, int axis = -1) {
  const json& steps = s["controller_steps"];
  if (steps.empty()) return nullptr;
  const json& step = steps[0];
  const json& v = key == std::string("leg") || key == std::string("end_reason")
                      ? step[key]
                      : (step.contains("plan_after_push") ? step["plan_after_push"][key] : json());
  return axis < 0 || v.is_null() ? v : v[static_cast<std::size_t>(axis)];
}

/// The largest peak over the cuffs of a summary's field (force_n or torque_nm); null without an
/// exo.
json peak_over_cuffs(const json& s, const char* field) {
  if (s["exo_mode"] == "none") return nullptr;
  double peak = 0.0;
  for (const auto& [cuff, w] : s["peak_interaction"].items())
    peak = std::max(peak, w[field].get<double>());
  return peak;
}

/// The outcome columns of a results row: a name and how it is read from a run's summary.
struct OutcomeColumn {
  const char* name;
  json (*get)(const json& summary);
};
const std::vector<OutcomeColumn>& outcome_columns() {
  static const std::vector<OutcomeColumn> cols = {
      {"status",
       [](const json& s) { return json(s.value("diverged", false) ? "diverged" : "ok"); }},
      {"fell", [](const json& s) { return s["fell"]; }},
      {"fall_time_s", [](const json& s) { return s["fall_time_s"]; }},
      {"recovery_time_s", [](const json& s) { return s["recovery_time_s"]; }},
      {"balance_loss_time_s", [](const json& s) { return s["balance_loss_time_s"]; }},
      {"dcm_error_at_detection_m",
       [](const json& s) {
         const json& e = s["controller_dcm_error_m"];
         return e.is_object() ? e.value("at_detection", json(nullptr)) : json(nullptr);
       }},
      {"steps_after_push", [](const json& s) { return json(s["step_metrics"].value("count", 0)); }},
      {"first_step_length_m", [](const json& s) { return first_of(s, "length_m"); }},
      {"first_step_width_m", [](const json& s) { return first_of(s, "width_m"); }},
      {"first_step_time_s", [](const json& s) { return first_of(s, "time_s"); }},
      {"controller_steps", [](const json& s) { return json(s["controller_steps"].size()); }},
      {"controller_steps_no_lift_off",
       [](const json& s) { return s.value("controller_steps_no_lift_off", json(0)); }},
      {"plan_leg", [](const json& s) { return first_plan(s, "leg"); }},
      {"plan_x_m", [](const json& s) { return first_plan(s, "position_m", 0); }},
      {"plan_y_m", [](const json& s) { return first_plan(s, "position_m", 1); }},
      {"plan_duration_s", [](const json& s) { return first_plan(s, "duration_s"); }},
      {"plan_end_reason", [](const json& s) { return first_plan(s, "end_reason"); }},
      {"max_com_drift_m", [](const json& s) { return s["max_com_drift_m"]; }},
      {"max_dcm_excursion_m", [](const json& s) { return s["max_dcm_excursion_m"]; }},
      {"human_effort_nm_s", [](const json& s) { return s["human_effort_nm_s"]; }},
      {"exo_positive_work_j", [](const json& s) { return s["exo_positive_work_j"]; }},
      {"peak_cuff_force_n", [](const json& s) { return peak_over_cuffs(s, "force_n"); }},
      {"peak_cuff_torque_nm", [](const json& s) { return peak_over_cuffs(s, "torque_nm"); }},
  };
  return cols;
}

/// The outcome cells of a run, then its error ("" when it ran).
std::vector<json> outcome_row(const fs::path& run_dir, const std::string& error) {
  std::vector<json> row;
  if (!error.empty() || !fs::exists(run_dir / "summary.json")) {
    row.assign(outcome_columns().size(), nullptr);
    row.front() = "error";
    row.emplace_back(error.empty() ? "no summary.json" : error);
    return row;
  }
  const json s = read_json(run_dir / "summary.json");
  for (const auto& c : outcome_columns()) row.push_back(c.get(s));
  row.emplace_back("");
  return row;
}

std::string run_name(int index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", index);
  return buf;
}

/// Writes the results of every run of a sweep found in dirs; returns the indices missing.
std::vector<int> write_results(const json& meta, const std::vector<fs::path>& dirs,
                               const fs::path& out) {
  const int total = meta["runs"].get<int>();
  std::vector<std::string> keys;
  for (const auto& p : meta["parameters"]) keys.push_back(p.get<std::string>());
  std::vector<int> missing;
  std::ostringstream csv;
  csv << "run";
  for (const auto& k : keys) csv << ',' << k;
  for (const auto& c : outcome_columns()) csv << ',' << c.name;
  csv << ",error";
  csv << '\n';
  for (int i = 0; i < total; ++i) {
    std::optional<fs::path> found;
    std::string error;
    for (const auto& d : dirs) {
      const fs::path r = d / "runs" / run_name(i);
      if (fs::exists(r / "summary.json")) {
        found = r;
        break;
      }
      const fs::path failed = r.string() + ".failed";
      if (fs::exists(failed / "point.json")) {
        found = failed;
        const json p = read_json(failed / "point.json");
        error = p.value("error", std::string("failed"));
      }
    }
    if (!found) {
      missing.push_back(i);
      continue;
    }
    const json point = read_json(*found / "point.json");
    csv << i;
    for (const auto& k : keys) csv << ',' << csv_cell(point["values"].value(k, json(nullptr)));
    for (const auto& v : outcome_row(*found, error)) csv << ',' << csv_cell(v);
    csv << '\n';
  }
  const fs::path tmp = out.string() + ".tmp";
  {
    std::ofstream f(tmp);
    f << csv.str();
    if (!f) throw std::runtime_error("cannot write " + out.string());
  }
  fs::rename(tmp, out);
  return missing;
}

/// Says once on stderr when a push of an exo run falls in the controller's quiet-standing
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

}  // namespace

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

int run_sweep(const fs::path& spec_path, const fs::path& out_dir, int jobs, int shard,
              int shard_count) {
  const SweepSpec spec = load_sweep(spec_path);
  const Scenario& base = spec.base_scenario;
  const double calibration_s = controller_config_for(base).calibration_s;
  fs::create_directories(out_dir / "runs");
  json meta = {{"name", spec.name},
               {"hash", spec.hash},
               {"runs", spec.runs},
               {"spec", fs::absolute(spec_path).string()},
               {"base", spec.base.string()}};
  meta["parameters"] = json::array();
  for (const auto& p : spec.params) meta["parameters"].push_back(p.key);
  const fs::path meta_path = out_dir / "sweep.json";
  if (fs::exists(meta_path)) {
    const json old = read_json(meta_path);
    if (old.value("hash", std::string()) != spec.hash) {
      std::cerr << "exo_scenario: " << out_dir.string() << " holds the runs of another sweep ("
                << old.value("name", std::string("?"))
                << ", or this spec or its base scenario changed since, or an older exohil made "
                   "them): use another --out\n";
      return 2;
    }
  }
  write_json(meta_path, meta);
  // the spec beside the results, as it was
  fs::copy_file(spec_path, out_dir / "spec.yaml", fs::copy_options::overwrite_existing);

  std::vector<Job> todo;
  int mine = 0, resumed = 0;
  for (const SweepPoint& pt : expand(spec)) {
    if (pt.index % shard_count != shard) continue;
    ++mine;
    const fs::path dir = out_dir / "runs" / run_name(pt.index);
    if (fs::exists(dir / "summary.json")) {
      ++resumed;
      continue;
    }
    Job job;
    job.dir = dir;
    job.scenario = base;
    for (const auto& [k, v] : spec.fixed) apply_param(job.scenario, k, v, spec_path.string());
    apply_point(spec, job.scenario, pt, spec_path.string());
    json values = json::object();
    for (const auto& [k, v] : pt.values) values[k] = v;
    job.scenario.name = spec.name + "_" + run_name(pt.index);
    job.scenario.criteria = Criteria{};  // a sweep measures; the base's pass criteria do not apply
    warn_calibration(job.scenario, spec.name, calibration_s);
    job.point = {{"index", pt.index}, {"values", values}, {"hash", spec.hash}};
    todo.push_back(std::move(job));
  }
  std::fprintf(stderr,
               "exo_scenario sweep %s: %d runs in all, %d in shard %d/%d, %d done before, "
               "%zu to run with -j %d -> %s\n",
               spec.name.c_str(), spec.runs, mine, shard, shard_count, resumed, todo.size(), jobs,
               out_dir.c_str());
  Pool pool(jobs, spec.keep_logs);
  Progress progress("sweep " + spec.name, mine);
  progress.resumed(resumed);
  int done = resumed, failed = 0;
  std::size_t next = 0;
  while (next < todo.size() || !pool.idle()) {
    while (next < todo.size() && !pool.full()) pool.start(todo[next++]);
    const Finished f = pool.wait_one();
    if (!f.ok) {
      const fs::path failed_dir = f.dir.string() + ".failed";
      json point = read_json(failed_dir / "point.json");
      point["error"] = f.error;
      write_json(failed_dir / "point.json", point);
      ++failed;
      std::fprintf(stderr, "exo_scenario sweep %s: run %s failed: %s (log: %s)\n",
                   spec.name.c_str(), f.dir.filename().c_str(), f.error.c_str(),
                   (failed_dir / "log.txt").c_str());
    }
    ++done;
    progress.update(done, failed, done == mine);
  }
  const std::vector<int> missing = write_results(meta, {out_dir}, out_dir / "results.csv");
  std::fprintf(stderr,
               "exo_scenario sweep %s: %d runs of this shard done, %d failed; %zu of %d "
               "in %s (%zu not here: other shards or not run)\n",
               spec.name.c_str(), mine, failed,
               static_cast<std::size_t>(spec.runs) - missing.size(), spec.runs,
               (out_dir / "results.csv").c_str(), missing.size());
  return failed > 0 ? 1 : 0;
}

int merge_sweeps(const std::vector<fs::path>& dirs, const fs::path& out) {
  std::optional<json> meta;
  for (const auto& d : dirs) {
    if (!fs::exists(d / "sweep.json")) {
      std::cerr << "exo_scenario merge: " << d.string()
                << ": no sweep.json (not a sweep's --out)\n";
      return 2;
    }
    const json m = read_json(d / "sweep.json");
    if (meta && (*meta)["hash"] != m["hash"]) {
      std::cerr << "exo_scenario merge: " << d.string() << " holds another sweep ("
                << m.value("name", std::string("?")) << ", spec " << m.value("hash", std::string())
                << ") than " << dirs.front().string() << " ("
                << meta->value("name", std::string("?")) << ", spec "
                << meta->value("hash", std::string()) << ")\n";
      return 2;
    }
    meta = m;
  }
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  const std::vector<int> missing = write_results(*meta, dirs, out);
  const int total = (*meta)["runs"].get<int>();
  std::fprintf(stderr, "exo_scenario merge: %d of %d runs of %s -> %s\n",
               total - static_cast<int>(missing.size()), total,
               (*meta)["name"].get<std::string>().c_str(), out.c_str());
  if (!missing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < 20; ++i)
      list += (i ? ", " : "") + std::to_string(missing[i]);
    if (missing.size() > 20) list += ", ...";
    std::fprintf(stderr, "exo_scenario merge: %zu runs missing: %s\n", missing.size(),
                 list.c_str());
    return 1;
  }
  return 0;
}

// --- capturability maps ----------------------------------------------------------------------

namespace {

struct Bisection {
  std::string user, condition;
  double direction_deg = 0.0;
  double lo = 0.0, hi = 0.0;  ///< recovered at lo, fell at hi (once hi is tested)
  int tested = 0;             ///< runs done
  bool hi_tested = false;
  bool censored = false;  ///< recovered even at the bracket's top
  bool failed = false;
  int diverged = 0;  ///< runs whose simulation diverged (counted as falls)
  std::string error;
  Scenario scenario;
  json info;  ///< the model's mass and CoM height (run_info.json of a run)
  [[nodiscard]] double next_impulse() const { return hi_tested ? 0.5 * (lo + hi) : hi; }
};

std::string tag(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  std::string s = buf;
  std::replace(s.begin(), s.end(), '.', 'p');
  std::replace(s.begin(), s.end(), '-', 'm');
  return s;
}

}  // namespace

int run_capture(const fs::path& spec_path, const fs::path& out_dir, int jobs) {
  const std::string text = read_text(spec_path);
  const YAML::Node root = load_yaml(spec_path, text);
  const std::string where = spec_path.string();
  reject_unknown(where, root,
                 {"name", "base", "fixed", "directions_deg", "impulse_ns", "iterations",
                  "conditions", "users"});
  if (!root["name"] || !root["base"] || !root["directions_deg"] || !root["impulse_ns"])
    throw ConfigError(where + ": needs name, base, directions_deg and impulse_ns: [lo, hi]");
  const std::string name = root["name"].as<std::string>();
  const fs::path base_path = spec_path.parent_path() / root["base"].as<std::string>();
  const Scenario base = load_scenario(base_path.string());
  const controller::ControllerConfig cc = controller_config_for(base);
  if (base.pushes.size() != 1)
    throw ConfigError(where + ": the base scenario must have exactly one push (it has " +
                      std::to_string(base.pushes.size()) + ")");
  const auto fixed = overrides(where + ": fixed", root["fixed"], base);
  std::vector<double> directions;
  if (!root["directions_deg"].IsSequence() || root["directions_deg"].size() == 0)
    throw ConfigError(where + ": directions_deg: expected a list of angles");
  for (const auto& d : root["directions_deg"])
    directions.push_back(in_range(where, "directions_deg", d.Scalar(), -360, 360));
  const YAML::Node br = root["impulse_ns"];
  if (!br.IsSequence() || br.size() != 2)
    throw ConfigError(where + ": impulse_ns: expected [lo, hi] in N s");
  const double j_lo = in_range(where, "impulse_ns", br[0].Scalar(), 0, 2000);
  const double j_hi = in_range(where, "impulse_ns", br[1].Scalar(), 0, 2000);
  if (j_hi <= j_lo) throw ConfigError(where + ": impulse_ns: hi must be above lo");
  const int iterations =
      root["iterations"]
          ? static_cast<int>(in_range(where, "iterations", root["iterations"].Scalar(), 1, 30))
          : 6;
  std::vector<std::string> conditions = {"none", "zero_torque", "assist"};
  if (root["conditions"]) {
    conditions.clear();
    for (const auto& c : root["conditions"]) conditions.push_back(c.Scalar());
    for (const auto& c : conditions) {
      Scenario check = base;
      apply_param(check, "exo.mode", c, where + ": conditions");
    }
  }
  std::vector<std::pair<std::string, std::vector<std::pair<std::string, std::string>>>> users;
  if (root["users"]) {
    users = named_overrides(where, "users", root["users"], base);
  } else {
    users.emplace_back("default", std::vector<std::pair<std::string, std::string>>{});
  }
  // the highest impulse must be a push the simulator takes
  {
    Scenario check = base;
    apply_param(check, "push.impulse_ns", format_number(j_hi), where + ": impulse_ns");
  }

  const std::string hash = fnv1a(text + "\n--- base ---\n" + read_text(base_path) + models_text());
  fs::create_directories(out_dir / "runs");
  const fs::path meta_path = out_dir / "capture.json";
  if (fs::exists(meta_path) && read_json(meta_path).value("hash", std::string()) != hash) {
    std::cerr << "exo_scenario: " << out_dir.string()
              << " holds another capturability map (or this spec or its base changed since): use "
                 "another --out\n";
    return 2;
  }
  fs::copy_file(spec_path, out_dir / "spec.yaml", fs::copy_options::overwrite_existing);

  std::vector<Bisection> all;
  for (const auto& [user, over] : users) {
    for (const auto& cond : conditions) {
      for (const double dir : directions) {
        Bisection b;
        b.user = user;
        b.condition = cond;
        b.direction_deg = dir;
        b.lo = j_lo;
        b.hi = j_hi;
        b.scenario = base;
        for (const auto& [k, v] : fixed) apply_param(b.scenario, k, v, where);
        for (const auto& [k, v] : over) apply_param(b.scenario, k, v, where);
        apply_param(b.scenario, "exo.mode", cond, where);
        apply_param(b.scenario, "push.direction_deg", format_number(dir), where);
        b.scenario.criteria = Criteria{};
        warn_calibration(b.scenario, name, cc.calibration_s);
        all.push_back(std::move(b));
      }
    }
  }
  const int total = static_cast<int>(all.size()) * (iterations + 1);
  std::fprintf(stderr,
               "exo_scenario capture %s: %zu users x %zu conditions x %zu directions, %d "
               "bisection steps in [%g, %g] N s: up to %d runs with -j %d -> %s\n",
               name.c_str(), users.size(), conditions.size(), directions.size(), iterations, j_lo,
               j_hi, total, jobs, out_dir.c_str());
  Pool pool(jobs, false);
  Progress progress("capture " + name, total);
  int done = 0, failed = 0, resumed = 0;
  std::map<fs::path, std::size_t> running;  // run directory -> bisection
  const auto run_dir = [&](const Bisection& b, double j) {
    return out_dir / "runs" /
           (b.user + "_" + b.condition + "_" + tag(b.direction_deg) + "deg_" + tag(j) + "Ns");
  };
  // the outcome of a run: recovered or not
  const auto record = [&](Bisection& b, const fs::path& dir, double j) {
    const json s = read_json(dir / "summary.json");
    if (b.info.is_null() && fs::exists(dir / "run_info.json"))
      b.info = read_json(dir / "run_info.json");
    // a simulation that diverged counts as a fall (it happens after violent pushes, here
    // after the fall has begun), and is counted
    const bool diverged = s.value("diverged", false);
    const bool fell = s["fell"].get<bool>() || diverged;
    if (diverged) ++b.diverged;
    if (!b.hi_tested) {
      b.hi_tested = true;
      if (!fell) b.censored = true;
    } else if (fell) {
      b.hi = j;
    } else {
      b.lo = j;
    }
    ++b.tested;
  };
  const auto finished = [&](const Bisection& b) {
    return b.failed || b.censored || (b.hi_tested && b.tested >= iterations + 1);
  };
  // replay what earlier calls ran
  for (auto& b : all) {
    while (!finished(b)) {
      const double j = b.next_impulse();
      const fs::path d = run_dir(b, j);
      if (!fs::exists(d / "summary.json")) break;
      record(b, d, j);
      ++resumed;
    }
  }
  done = resumed;
  progress.resumed(resumed);
  // each bisection has at most one run at a time; they all advance together
  std::vector<bool> busy(all.size(), false);
  for (;;) {
    for (std::size_t i = 0; i < all.size() && !pool.full(); ++i) {
      Bisection& b = all[i];
      if (busy[i] || finished(b)) continue;
      const double j = b.next_impulse();
      Job job;
      job.dir = run_dir(b, j);
      job.scenario = b.scenario;
      apply_param(job.scenario, "push.impulse_ns", format_number(j), where);
      job.scenario.name = name + "_" + job.dir.filename().string();
      pool.start(job);
      running[job.dir] = i;
      busy[i] = true;
    }
    if (pool.idle()) break;
    const Finished f = pool.wait_one();
    const std::size_t i = running.at(f.dir);
    running.erase(f.dir);
    busy[i] = false;
    Bisection& b = all[i];
    ++done;
    if (f.ok) {
      record(b, f.dir, b.next_impulse());
    } else {
      b.failed = true;
      b.error = f.error;
      ++failed;
      std::fprintf(stderr, "exo_scenario capture %s: run %s failed: %s\n", name.c_str(),
                   f.dir.filename().c_str(), f.error.c_str());
    }
    progress.update(done, failed);
  }
  progress.update(done, failed, true);

  std::ostringstream csv;
  csv << "user,condition,direction_deg,max_recovered_impulse_ns,fell_at_impulse_ns,censored,runs,"
         "diverged_runs,total_mass_kg,com_height_m,error\n";
  for (const auto& b : all) {
    csv << b.user << ',' << b.condition << ',' << format_number(b.direction_deg) << ','
        << (b.failed ? "" : format_number(b.censored ? b.hi : b.lo)) << ','
        << (b.failed || b.censored ? "" : format_number(b.hi)) << ',' << (b.censored ? 1 : 0) << ','
        << b.tested << ',' << b.diverged << ','
        << (b.info.is_null() ? "" : format_number(b.info["total_mass_kg"].get<double>())) << ','
        << (b.info.is_null() ? "" : format_number(b.info["com_height_m"].get<double>())) << ','
        << csv_cell(b.error) << '\n';
  }
  {
    std::ofstream f(out_dir / "capture.csv");
    f << csv.str();
    if (!f) throw std::runtime_error("cannot write " + (out_dir / "capture.csv").string());
  }
  const sim::Push& push = base.pushes.front();
  json meta = {{"name", name},
               {"hash", hash},
               {"base", base_path.string()},
               {"impulse_ns", {j_lo, j_hi}},
               {"iterations", iterations},
               {"push", {{"start_s", push.start_s}, {"duration_s", push.duration_s}}},
               {"gravity_m_per_s2", cc.gravity_m_per_s2},
               // the step limits of the controller's QP, for the one-step capturability bound
               {"step_limits",
                {{"max_forward_m", cc.step.max_forward_m},
                 {"max_backward_m", cc.step.max_backward_m},
                 {"max_width_m", cc.step.max_width_m},
                 {"duration_min_s", cc.step.duration_min_s}}},
               {"human_step_reaction_delay_s", base.sim.human.step_reaction_delay_s},
               {"runs", done},
               {"failed", failed}};
  write_json(meta_path, meta);
  std::fprintf(stderr, "exo_scenario capture %s: %d runs (%d resumed, %d failed) -> %s\n",
               name.c_str(), done, resumed, failed, (out_dir / "capture.csv").c_str());
  return failed > 0 ? 1 : 0;
}

}  // namespace exo::apps
