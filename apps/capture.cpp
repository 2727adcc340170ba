// exo_scenario capture (apps/sweep.hpp): capturability maps, a bisection of the largest push
// impulse recovered from per user, exo condition and direction.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "exo/common/yaml_reader.hpp"
#include "run_pool.hpp"
#include "scenario_run.hpp"
#include "sweep.hpp"
#include "sweep_detail.hpp"

namespace exo::apps {

namespace fs = std::filesystem;
using common::ConfigError;
using nlohmann::json;
using namespace detail;  // NOLINT(google-build-using-namespace): the sweep's own helpers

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
