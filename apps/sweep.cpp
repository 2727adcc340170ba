// exo_scenario sweep (apps/sweep.hpp): the runner and its resume.
#include "sweep.hpp"

#include <cstdio>
#include <deque>
#include <iostream>
#include <vector>

#include "run_pool.hpp"
#include "scenario_run.hpp"
#include "sweep_detail.hpp"

namespace exo::apps {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace detail;  // NOLINT(google-build-using-namespace): the sweep's own helpers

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
  {
    // shards sharing this folder start at once: one at a time checks and writes what it holds
    const FileLock lock = FileLock::wait(out_dir / "sweep.lock");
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
    if (!fs::exists(meta_path) || read_json(meta_path) != meta) write_json(meta_path, meta);
    // the spec beside the results, as it was
    const std::string spec_text = read_text(spec_path);
    if (!fs::exists(out_dir / "spec.yaml") || read_text(out_dir / "spec.yaml") != spec_text)
      write_text(out_dir / "spec.yaml", spec_text);
  }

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
  int done = resumed, failed = 0, ran = 0, elsewhere = 0;
  std::size_t next = 0;
  // runs another process holds (this shard started twice, or a requeued task while the lock of
  // its dead predecessor lasts, as on NFS until its lease ends): waited for once nothing else is
  // left, then done here unless that process finished them
  std::deque<std::size_t> held;
  while (next < todo.size() || !held.empty() || !pool.idle()) {
    while (!pool.full()) {
      std::size_t k = 0;
      bool block = false;
      if (next < todo.size()) {
        k = next++;
      } else if (!held.empty() && pool.idle()) {
        k = held.front();
        held.pop_front();
        block = true;
        progress.say("exo_scenario sweep " + spec.name + ": waiting for run " +
                     todo[k].dir.filename().string() + ", which another process holds");
      } else {
        break;
      }
      const Pool::Start st = pool.start(todo[k], block);
      if (st == Pool::Start::kHeldElsewhere) {
        held.push_back(k);
      } else if (st == Pool::Start::kDoneElsewhere) {
        ++elsewhere;
        ++done;
        progress.update(done, failed, done == mine);
      }
    }
    if (pool.idle()) continue;
    const Finished f = pool.wait_one();
    ++ran;
    if (!f.ok) {
      ++failed;
      progress.say("exo_scenario sweep " + spec.name + ": run " + f.dir.filename().string() +
                   " failed: " + f.error + " (log: " + (f.dir.string() + ".failed/log.txt") + ")");
    }
    ++done;
    progress.update(done, failed, done == mine);
  }
  std::vector<int> missing;
  {
    // the table of every run in the folder, by one shard at a time: the last to finish sees all
    const FileLock lock = FileLock::wait(out_dir / "sweep.lock");
    missing = write_results(meta, {out_dir}, out_dir / "results.csv");
  }
  // a run another process held or finished (a shard started twice) was its to do
  std::fprintf(stderr,
               "exo_scenario sweep %s: %d runs of this shard done (%d ran here, %d another "
               "process's), %d failed; %zu of %d in %s (%zu not here: other shards or not run)\n",
               spec.name.c_str(), mine, ran, elsewhere, failed,
               static_cast<std::size_t>(spec.runs) - missing.size(), spec.runs,
               (out_dir / "results.csv").c_str(), missing.size());
  return failed > 0 ? 1 : 0;
}

}  // namespace exo::apps
