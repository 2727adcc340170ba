// exo_scenario capture (apps/sweep.hpp): capturability maps, a bisection of the largest push
// impulse recovered from per user, exo condition and direction.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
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

/// A capture spec loaded: its bisections as they start, and what capture.json says of it.
struct CaptureSpec {
  std::string name, hash, where;
  fs::path spec_path, base_path;
  Scenario base;
  controller::ControllerConfig cc;
  int iterations = 6;
  double j_lo = 0.0, j_hi = 0.0;
  std::size_t users = 0, conditions = 0, directions = 0;
  std::vector<Bisection> all;
  [[nodiscard]] int max_runs() const { return static_cast<int>(all.size()) * (iterations + 1); }
};

CaptureSpec load_capture(const fs::path& spec_path) {
  CaptureSpec c;
  c.spec_path = spec_path;
  const std::string text = read_text(spec_path);
  const YAML::Node root = load_yaml(spec_path, text);
  const std::string& where = c.where = spec_path.string();
  reject_unknown(where, root,
                 {"name", "base", "fixed", "directions_deg", "impulse_ns", "iterations",
                  "conditions", "users"});
  if (!root["name"] || !root["base"] || !root["directions_deg"] || !root["impulse_ns"])
    throw ConfigError(where + ": needs name, base, directions_deg and impulse_ns: [lo, hi]");
  c.name = root["name"].as<std::string>();
  c.base_path = spec_path.parent_path() / root["base"].as<std::string>();
  c.base = load_scenario(c.base_path.string());
  c.cc = controller_config_for(c.base);
  if (c.base.pushes.size() != 1)
    throw ConfigError(where + ": the base scenario must have exactly one push (it has " +
                      std::to_string(c.base.pushes.size()) + ")");
  const auto fixed = overrides(where + ": fixed", root["fixed"], c.base);
  std::vector<double> directions;
  if (!root["directions_deg"].IsSequence() || root["directions_deg"].size() == 0)
    throw ConfigError(where + ": directions_deg: expected a list of angles");
  for (const auto& d : root["directions_deg"])
    directions.push_back(in_range(where, "directions_deg", d.Scalar(), -360, 360));
  const YAML::Node br = root["impulse_ns"];
  if (!br.IsSequence() || br.size() != 2)
    throw ConfigError(where + ": impulse_ns: expected [lo, hi] in N s");
  c.j_lo = in_range(where, "impulse_ns", br[0].Scalar(), 0, 2000);
  c.j_hi = in_range(where, "impulse_ns", br[1].Scalar(), 0, 2000);
  if (c.j_hi <= c.j_lo) throw ConfigError(where + ": impulse_ns: hi must be above lo");
  if (root["iterations"])
    c.iterations =
        static_cast<int>(in_range(where, "iterations", root["iterations"].Scalar(), 1, 30));
  std::vector<std::string> conditions = {"none", "zero_torque", "assist"};
  if (root["conditions"]) {
    conditions.clear();
    for (const auto& cond : root["conditions"]) conditions.push_back(cond.Scalar());
    for (const auto& cond : conditions) {
      Scenario check = c.base;
      apply_param(check, "exo.mode", cond, where + ": conditions");
    }
  }
  std::vector<std::pair<std::string, std::vector<std::pair<std::string, std::string>>>> users;
  if (root["users"]) {
    users = named_overrides(where, "users", root["users"], c.base);
  } else {
    users.emplace_back("default", std::vector<std::pair<std::string, std::string>>{});
  }
  // the highest impulse must be a push the simulator takes
  {
    Scenario check = c.base;
    apply_param(check, "push.impulse_ns", format_number(c.j_hi), where + ": impulse_ns");
  }
  c.hash = fnv1a(text + "\n--- base ---\n" + read_text(c.base_path) + models_text());
  c.users = users.size();
  c.conditions = conditions.size();
  c.directions = directions.size();
  for (const auto& [user, over] : users) {
    for (const auto& cond : conditions) {
      for (const double dir : directions) {
        Bisection b;
        b.user = user;
        b.condition = cond;
        b.direction_deg = dir;
        b.lo = c.j_lo;
        b.hi = c.j_hi;
        b.scenario = c.base;
        for (const auto& [k, v] : fixed) apply_param(b.scenario, k, v, where);
        for (const auto& [k, v] : over) apply_param(b.scenario, k, v, where);
        apply_param(b.scenario, "exo.mode", cond, where);
        apply_param(b.scenario, "push.direction_deg", format_number(dir), where);
        b.scenario.criteria = Criteria{};
        c.all.push_back(std::move(b));
      }
    }
  }
  return c;
}

/// The folder name of a bisection's run at impulse j.
std::string run_folder(const Bisection& b, double j) {
  return b.user + "_" + b.condition + "_" + tag(b.direction_deg) + "deg_" + tag(j) + "Ns";
}

/// The outcome of a run: recovered or not.
void record(Bisection& b, const fs::path& dir, double j) {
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
}

bool finished(const Bisection& b, int iterations) {
  return b.failed || b.censored || (b.hi_tested && b.tested >= iterations + 1);
}

/// Takes a bisection as far as the runs found in dirs go (the first folder holding a run wins);
/// with failures, a run that failed ends it as failed (a table's view: a later call runs it
/// again). Returns the runs taken.
int replay(Bisection& b, const std::vector<fs::path>& dirs, int iterations, bool failures) {
  int n = 0;
  while (!finished(b, iterations)) {
    const double j = b.next_impulse();
    const std::string name = run_folder(b, j);
    std::optional<fs::path> ran, failed;
    for (const auto& d : dirs) {
      if (fs::exists(d / "runs" / name / "summary.json")) {
        ran = d / "runs" / name;
        break;
      }
      if (!failed && fs::exists(d / "runs" / (name + ".failed") / "point.json"))
        failed = d / "runs" / (name + ".failed");
    }
    if (ran) {
      record(b, *ran, j);
      ++n;
      continue;
    }
    if (failures && failed) {
      // (gone when another shard runs it again as we read: then not run yet)
      if (const std::optional<json> p = read_json_if(*failed / "point.json")) {
        b.failed = true;
        b.error = p->value("error", std::string("failed"));
        ++b.tested;
        ++n;
      }
    }
    break;
  }
  return n;
}

/// capture.csv: a row per bisection (an unfinished one: no impulses, its error says so).
std::string capture_table(const std::vector<Bisection>& all, int iterations) {
  std::ostringstream csv;
  csv << "user,condition,direction_deg,max_recovered_impulse_ns,fell_at_impulse_ns,censored,runs,"
         "diverged_runs,total_mass_kg,com_height_m,error\n";
  for (const auto& b : all) {
    const bool open = !finished(b, iterations);
    const bool none = b.failed || open;
    const std::string error = open ? "unfinished: " + std::to_string(b.tested) +
                                         " runs found (another shard's, or not "
                                         "run yet)"
                                   : b.error;
    csv << b.user << ',' << b.condition << ',' << format_number(b.direction_deg) << ','
        << (none ? "" : format_number(b.censored ? b.hi : b.lo)) << ','
        << (none || b.censored ? "" : format_number(b.hi)) << ',' << (b.censored ? 1 : 0) << ','
        << b.tested << ',' << b.diverged << ','
        << (b.info.is_null() ? "" : format_number(b.info["total_mass_kg"].get<double>())) << ','
        << (b.info.is_null() ? "" : format_number(b.info["com_height_m"].get<double>())) << ','
        << csv_cell(error) << '\n';
  }
  return csv.str();
}

json capture_meta(const CaptureSpec& c) {
  const sim::Push& push = c.base.pushes.front();
  return {{"name", c.name},
          {"hash", c.hash},
          {"spec", fs::absolute(c.spec_path).string()},
          {"base", c.base_path.string()},
          {"impulse_ns", {c.j_lo, c.j_hi}},
          {"iterations", c.iterations},
          {"bisections", c.all.size()},
          {"push", {{"start_s", push.start_s}, {"duration_s", push.duration_s}}},
          {"gravity_m_per_s2", c.cc.gravity_m_per_s2},
          // the step limits of the controller's QP, for the one-step capturability bound
          {"step_limits",
           {{"max_forward_m", c.cc.step.max_forward_m},
            {"max_backward_m", c.cc.step.max_backward_m},
            {"max_width_m", c.cc.step.max_width_m},
            {"duration_min_s", c.cc.step.duration_min_s}}},
          {"human_step_reaction_delay_s", c.base.sim.human.step_reaction_delay_s}};
}

/// The table of every bisection as the runs in dirs have it, to out (and capture.json beside
/// it, with the runs found and the bisections unfinished or failed). Returns the bisections
/// not finished.
std::vector<std::string> write_capture(const CaptureSpec& c, const std::vector<fs::path>& dirs,
                                       const fs::path& out, int* runs, int* failed) {
  std::vector<Bisection> all = c.all;
  std::vector<std::string> open;
  *runs = *failed = 0;
  for (auto& b : all) {
    *runs += replay(b, dirs, c.iterations, true);
    if (b.failed) ++*failed;
    if (!finished(b, c.iterations))
      open.push_back(b.user + " " + b.condition + " " + format_number(b.direction_deg) + " deg");
  }
  write_text(out, capture_table(all, c.iterations));
  json meta = capture_meta(c);
  meta["runs"] = *runs;
  meta["failed"] = *failed;
  meta["unfinished"] = open.size();
  write_json(out.parent_path() / "capture.json", meta);
  return open;
}

}  // namespace

int run_capture(const fs::path& spec_path, const fs::path& out_dir, int jobs, int shard,
                int shard_count) {
  const CaptureSpec c = load_capture(spec_path);
  const std::string& name = c.name;
  const std::string& where = c.where;
  fs::create_directories(out_dir / "runs");
  const fs::path meta_path = out_dir / "capture.json";
  {
    // shards sharing this folder start at once: one at a time checks and writes what it holds
    const FileLock lock = FileLock::wait(out_dir / "capture.lock");
    if (fs::exists(meta_path) && read_json(meta_path).value("hash", std::string()) != c.hash) {
      std::cerr << "exo_scenario: " << out_dir.string()
                << " holds another capturability map (or this spec or its base changed since): "
                   "use another --out\n";
      return 2;
    }
    if (!fs::exists(meta_path)) write_json(meta_path, capture_meta(c));
    const std::string spec_text = read_text(spec_path);
    if (!fs::exists(out_dir / "spec.yaml") || read_text(out_dir / "spec.yaml") != spec_text)
      write_text(out_dir / "spec.yaml", spec_text);
  }

  // this shard's bisections: number % shard_count == shard
  std::vector<Bisection> all;
  for (std::size_t i = 0; i < c.all.size(); ++i) {
    if (static_cast<int>(i % static_cast<std::size_t>(shard_count)) != shard) continue;
    all.push_back(c.all[i]);
    warn_calibration(all.back().scenario, name, c.cc.calibration_s);
  }
  const int total = static_cast<int>(all.size()) * (c.iterations + 1);
  std::fprintf(stderr,
               "exo_scenario capture %s: %zu users x %zu conditions x %zu directions, %d "
               "bisection steps in [%g, %g] N s: %zu bisections",
               name.c_str(), c.users, c.conditions, c.directions, c.iterations, c.j_lo, c.j_hi,
               c.all.size());
  if (shard_count > 1) std::fprintf(stderr, ", %zu in shard %d/%d", all.size(), shard, shard_count);
  std::fprintf(stderr, ", up to %d runs with -j %d -> %s\n", total, jobs, out_dir.c_str());
  Pool pool(jobs, false);
  Progress progress("capture " + name, total);
  int done = 0, failed = 0, resumed = 0;
  std::map<fs::path, std::size_t> running;  // run directory -> bisection
  const auto run_dir = [&](const Bisection& b, double j) {
    return out_dir / "runs" / run_folder(b, j);
  };
  // replay what earlier calls ran
  for (auto& b : all) resumed += replay(b, {out_dir}, c.iterations, false);
  done = resumed;
  progress.resumed(resumed);
  // each bisection has at most one run at a time; they all advance together. One whose run
  // another process holds (this shard started twice) is left to it.
  std::vector<bool> busy(all.size(), false), elsewhere(all.size(), false);
  // the next run of bisection i, if it has one to start: started here, or recorded when another
  // process did it; block: wait while another process holds it
  const auto start_next = [&](std::size_t i, bool block) {
    Bisection& b = all[i];
    while (!pool.full() && !busy[i] && !finished(b, c.iterations)) {
      const double j = b.next_impulse();
      Job job;
      job.dir = run_dir(b, j);
      job.scenario = b.scenario;
      apply_param(job.scenario, "push.impulse_ns", format_number(j), where);
      job.scenario.name = name + "_" + job.dir.filename().string();
      job.point = {{"user", b.user},
                   {"condition", b.condition},
                   {"direction_deg", b.direction_deg},
                   {"impulse_ns", j}};
      const Pool::Start st = pool.start(job, block);
      if (st == Pool::Start::kDoneElsewhere) {
        record(b, job.dir, j);  // and on to its next impulse
        ++done;
      } else if (st == Pool::Start::kHeldElsewhere) {
        elsewhere[i] = true;
        return;
      } else {
        running[job.dir] = i;
        busy[i] = true;
      }
    }
  };
  for (;;) {
    for (std::size_t i = 0; i < all.size() && !pool.full(); ++i)
      if (!elsewhere[i]) start_next(i, false);
    if (pool.idle()) {
      // nothing of ours runs: wait for a run another process holds (this shard started twice,
      // or a requeued task while its dead predecessor's lock lasts), then go on with its
      // bisection here
      const auto held = std::find(elsewhere.begin(), elsewhere.end(), true);
      if (held == elsewhere.end()) break;
      const auto i = static_cast<std::size_t>(held - elsewhere.begin());
      *held = false;
      progress.say("exo_scenario capture " + name + ": waiting for a run of bisection " +
                   std::to_string(i) + ", which another process holds");
      start_next(i, true);
      continue;
    }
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
      progress.say("exo_scenario capture " + name + ": run " + f.dir.filename().string() +
                   " failed: " + f.error);
    }
    progress.update(done, failed);
  }
  progress.update(done, failed, true);

  std::vector<std::string> open;
  int runs = 0, failed_bisections = 0;
  {
    // the table of every bisection in the folder, one shard at a time: the last sees them all
    const FileLock lock = FileLock::wait(out_dir / "capture.lock");
    open = write_capture(c, {out_dir}, out_dir / "capture.csv", &runs, &failed_bisections);
  }
  std::fprintf(stderr, "exo_scenario capture %s: %d runs (%d resumed, %d failed) -> %s",
               name.c_str(), done, resumed, failed, (out_dir / "capture.csv").c_str());
  if (!open.empty())
    std::fprintf(stderr, " (%zu of %zu bisections unfinished there: other shards' or not run)",
                 open.size(), c.all.size());
  std::fprintf(stderr, "\n");
  return failed > 0 ? 1 : 0;
}

int merge_captures(const std::vector<fs::path>& dirs, const fs::path& out) {
  const json first = read_json(dirs.front() / "capture.json");
  const fs::path spec = first.value("spec", std::string());
  if (spec.empty() || !fs::exists(spec)) {
    std::cerr << "exo_scenario merge: " << (dirs.front() / "capture.json").string()
              << " names the spec "
              << (spec.empty() ? "(none: made by an older exohil)" : spec.string())
              << ", which is not there: a capture map's merge reads its spec\n";
    return 2;
  }
  const CaptureSpec c = load_capture(spec);
  for (const auto& d : dirs) {
    const json m = read_json(d / "capture.json");
    if (m.value("hash", std::string()) != c.hash) {
      std::cerr << "exo_scenario merge: " << d.string() << " holds another capturability map ("
                << m.value("name", std::string("?")) << ") than " << spec.string()
                << " describes now (" << c.name << ")\n";
      return 2;
    }
  }
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  int runs = 0, failed = 0;
  const std::vector<std::string> open = write_capture(c, dirs, out, &runs, &failed);
  std::fprintf(stderr,
               "exo_scenario merge: %zu of %zu bisections of %s (%d runs, %d failed) -> %s\n",
               c.all.size() - open.size(), c.all.size(), c.name.c_str(), runs, failed, out.c_str());
  if (!open.empty()) {
    std::string list;
    for (std::size_t i = 0; i < open.size() && i < 10; ++i) list += (i ? ", " : "") + open[i];
    if (open.size() > 10) list += ", ...";
    std::fprintf(stderr, "exo_scenario merge: %zu bisections unfinished: %s\n", open.size(),
                 list.c_str());
    return 1;
  }
  return failed > 0 ? 1 : 0;
}

}  // namespace exo::apps
