// apps/scenario_run.hpp: one scenario run in this process (the simulator and the controller,
// deterministic, faster than real time): what `exo_scenario run` does, and each run of a sweep.
#pragma once
#include <filesystem>

#include "recorder.hpp"
#include "scenario.hpp"

namespace exo::apps {

struct RunOptions {
  bool progress = false;  ///< the simulated time on stderr every 5 s
  bool keep_logs = true;  ///< false: the CSV logs are removed once summary.json is written
};

/// Runs sc and writes out_dir/summary.json, the Eurobench files, run_info.json (the model's mass
/// and CoM height at t = 0, for the capturability bound) and the CSV logs. Throws on bad input
/// or a diverged simulation (the logs stay).
RunOutcome run_scenario(const Scenario& sc, const std::filesystem::path& out_dir,
                        const RunOptions& options);

}  // namespace exo::apps
