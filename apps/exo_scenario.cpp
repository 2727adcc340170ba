// exo_scenario: the simulator and the ExoRecovery controller in one process, deterministic and
// faster than real time; one scenario, a sweep of many, or a capturability map.
//   exo_scenario run models/scenarios/NAME.yaml --out DIR
//   exo_scenario sweep SPEC.yaml --out DIR [-j N] [--shard I/N]
//   exo_scenario merge --out FILE.csv DIR...
//   exo_scenario capture SPEC.yaml --out DIR [-j N] [--shard I/N]
//   exo_scenario check FILE_OR_DIR... [--out DIR] [-j N] [--junit FILE]
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "check.hpp"
#include "exo/common/yaml_reader.hpp"
#include "scenario.hpp"
#include "scenario_run.hpp"
#include "sweep.hpp"
#include "version.hpp"

namespace {

constexpr const char* kRunUsage =
    "usage: exo_scenario run SCENARIO.yaml --out DIR\n"
    "  Runs the simulator and the controller in one process (deterministic, faster than real\n"
    "  time) and writes DIR/summary.json, DIR/eurobench/*.yaml and CSV logs (truth, human, cuffs,\n"
    "  exo, controller). Exit 0 when the scenario's criteria hold, 1 when they do not.\n";
constexpr const char* kSweepUsage =
    "usage: exo_scenario sweep SPEC.yaml --out DIR [-j N] [--shard I/N]\n"
    "  Runs a grid or a random sample of variations of a scenario (SPEC: docs/scenarios.md,\n"
    "  'Sweeps'), N at a time (default: the number of CPUs), each in DIR/runs/NNNNNN; runs\n"
    "  already there are not run again (resume). --shard I/N: only the runs with number % N == I\n"
    "  (0 <= I < N; e.g. a Slurm array task id). Shards may share one DIR (each run is claimed by\n"
    "  a lock; docs/cluster.md). Writes DIR/results.csv, one row per run found. Progress on\n"
    "  stderr: runs done, failed and the time left. Exit 0, or 1 when a run failed (its log kept\n"
    "  in DIR/runs/NNNNNN.failed).\n";
constexpr const char* kMergeUsage =
    "usage: exo_scenario merge --out FILE.csv DIR...\n"
    "  One results.csv from the DIRs of a sweep's shards, or one capture.csv (and capture.json\n"
    "  beside it) from a capturability map's. Exit 1 and the missing runs (or unfinished\n"
    "  bisections) named when some are in none of them.\n";
constexpr const char* kCaptureUsage =
    "usage: exo_scenario capture SPEC.yaml --out DIR [-j N] [--shard I/N]\n"
    "  Capturability map: per user, exo condition and push direction, the largest push impulse\n"
    "  recovered from (bisection), in DIR/capture.csv and DIR/capture.json; resumes like sweep.\n"
    "  --shard I/N: only the bisections with number % N == I (shards may share one DIR); the\n"
    "  table has every bisection finished in DIR. Plot it with scripts/plot_capture.py DIR.\n";
constexpr const char* kCheckUsage =
    "usage: exo_scenario check FILE_OR_DIR... [--out DIR] [-j N] [--junit FILE]\n"
    "  Scenarios as tests (e.g. in CI): runs every scenario file given and every *.yaml in the\n"
    "  folders given, N at a time, each into DIR/NAME (default DIR: reports/check); prints a\n"
    "  PASS / FAIL / ERROR line each and a summary, and with --junit a JUnit XML report. Exit 0\n"
    "  when every scenario's criteria hold, 1 when any fails or errs.\n";
constexpr const char* kTail =
    "Exit 2 on bad input, with a message naming what is wrong. exo_scenario COMMAND --help: one\n"
    "command; --version: the version and commit.\n";

struct Command {
  const char* name;
  const char* usage;
};
constexpr Command kCommands[] = {{"run", kRunUsage},
                                 {"sweep", kSweepUsage},
                                 {"merge", kMergeUsage},
                                 {"capture", kCaptureUsage},
                                 {"check", kCheckUsage}};

/// The usage of a command; all of them for "" or an unknown one.
std::string usage_of(const std::string& cmd) {
  std::string all;
  for (const Command& c : kCommands) {
    if (cmd == c.name) return c.usage;
    all += c.usage;
  }
  return all;
}

bool known_command(const std::string& cmd) {
  for (const Command& c : kCommands)
    if (cmd == c.name) return true;
  return false;
}

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

int default_jobs() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

int parse_int(const std::string& what, const std::string& v, int lo, int hi) {
  char* end = nullptr;
  const long n = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || n < lo || n > hi)
    throw UsageError(what + ": '" + v + "': expected an integer in [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
  return static_cast<int>(n);
}

int run_one(const std::string& scenario_path, const std::filesystem::path& out_dir) {
  const exo::apps::Scenario sc = exo::apps::load_scenario(scenario_path);
  exo::apps::RunOptions o;
  o.progress = isatty(2) != 0;
  const exo::apps::RunOutcome outcome = exo::apps::run_scenario(sc, out_dir, o);
  std::fputs(outcome.report.c_str(), stdout);
  return outcome.passed ? 0 : 1;
}

int dispatch(const std::vector<std::string>& args) {
  if (args.empty()) throw UsageError("a command is required: run, sweep, merge, capture or check");
  const std::string& cmd = args[0];
  if (!known_command(cmd))
    throw UsageError("unknown command '" + cmd + "' (run, sweep, merge, capture or check)");
  if (args.size() == 2 && (args[1] == "--help" || args[1] == "-h")) {
    std::cout << usage_of(cmd);
    return 0;
  }
  std::vector<std::string> positional;
  std::string out;
  std::optional<std::string> junit;
  int jobs = default_jobs(), shard = 0, shards = 1;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    const auto value = [&]() -> const std::string& {
      if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
      return args[++i];
    };
    if (a == "--out") {
      out = value();
    } else if ((a == "-j" || a == "--jobs") && cmd != "run" && cmd != "merge") {
      jobs = parse_int(a, value(), 1, 256);
    } else if (a.size() > 2 && a.rfind("-j", 0) == 0 && cmd != "run" && cmd != "merge") {
      jobs = parse_int("-j", a.substr(2), 1, 256);
    } else if (a == "--junit" && cmd == "check") {
      junit = value();
    } else if (a == "--shard" && (cmd == "sweep" || cmd == "capture")) {
      const std::string& v = value();
      const auto slash = v.find('/');
      if (slash == std::string::npos) throw UsageError("--shard: '" + v + "': expected I/N");
      shards = parse_int("--shard N", v.substr(slash + 1), 1, 100000);
      shard = parse_int("--shard I", v.substr(0, slash), 0, shards - 1);
    } else if (!a.empty() && a[0] == '-') {
      std::string m = "unknown option '";
      m.append(a).append("' for ").append(cmd);
      throw UsageError(m);
    } else {
      positional.push_back(a);
    }
  }
  if (cmd == "check") {
    if (positional.empty()) throw UsageError("check: scenario files or folders are required");
    std::vector<std::filesystem::path> inputs(positional.begin(), positional.end());
    std::optional<std::filesystem::path> junit_path;
    if (junit) junit_path = *junit;
    try {
      return exo::apps::run_check(inputs, out.empty() ? "reports/check" : out, jobs, junit_path);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("check: ") + e.what());
    }
  }
  if (out.empty()) throw UsageError(cmd + ": --out is required");
  if (cmd == "merge") {
    if (positional.empty()) throw UsageError("merge: the directories of the shards are required");
    std::vector<std::filesystem::path> dirs(positional.begin(), positional.end());
    return exo::apps::merge_sweeps(dirs, out);
  }
  if (positional.size() != 1) throw UsageError(cmd + ": one spec or scenario file is required");
  if (cmd == "run") return run_one(positional[0], out);
  if (cmd == "sweep") return exo::apps::run_sweep(positional[0], out, jobs, shard, shards);
  if (cmd == "capture") return exo::apps::run_capture(positional[0], out, jobs, shard, shards);
  throw UsageError("unknown command '" + cmd + "' (run, sweep, merge, capture or check)");
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.size() == 1 && (args[0] == "--help" || args[0] == "-h")) {
    std::cout << usage_of("") << kTail;
    return 0;
  }
  if (args.size() == 1 && args[0] == "--version") {
    exo::print_version("exo_scenario");
    return 0;
  }
  try {
    return dispatch(args);
  } catch (const UsageError& e) {
    const std::string cmd = args.empty() ? "" : args[0];
    std::cerr << "exo_scenario: " << e.what() << '\n' << usage_of(cmd) << kTail;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "exo_scenario: " << e.what() << '\n';
    return 2;
  }
}
