// apps/sweep.hpp: many scenario runs from one spec. A sweep varies a base scenario over a
// grid or a random sample of parameters; a capturability map bisects, per push direction, the
// largest push impulse the person recovers from. Runs go to child processes (-j N), each into a
// directory of its own that a later call finds and does not run again (resume); a sweep can be
// split over cluster tasks (--shard I/N) and merged.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "scenario.hpp"

namespace exo::apps {

/// One parameter of a sweep: its key (e.g. push.force_n) and its values (grid), or a range or
/// choices to draw from (random).
struct SweepParam {
  std::string key;
  std::vector<std::string> values;  ///< grid values, or the choices of a random draw
  bool range = false;               ///< random draw: uniform in [lo, hi]
  double lo = 0.0, hi = 0.0;
};

struct SweepSpec {
  std::string name;
  std::filesystem::path base;  ///< the scenario every run starts from
  Scenario base_scenario;      ///< ... as loaded
  bool random = false;         ///< sampling: grid (every combination) or random
  int runs = 0;                ///< random: how many
  std::uint64_t seed = 1;      ///< random: the sample's seed
  bool keep_logs = false;      ///< keep each run's CSV logs (summary and Eurobench files always)
  std::vector<std::pair<std::string, std::string>> fixed;  ///< overrides of every run
  using Overrides = std::vector<std::pair<std::string, std::string>>;
  /// named sets of overrides (e.g. subjects: height and mass together), varied as the parameter
  /// "case" (the first parameter of a grid; a uniform pick in a random sample)
  std::vector<std::pair<std::string, Overrides>> cases;
  std::vector<SweepParam> params;
  std::string hash;  ///< of the spec and base texts: a resumed sweep must be the same sweep
};

/// One run: its number and the value of each parameter.
struct SweepPoint {
  int index = 0;
  std::vector<std::pair<std::string, std::string>> values;
};

/// Loads a sweep spec; throws common::ConfigError naming the file, key and value.
[[nodiscard]] SweepSpec load_sweep(const std::filesystem::path& path);

/// The runs of a spec, numbered from 0 (grid: the last parameter varies fastest).
[[nodiscard]] std::vector<SweepPoint> expand(const SweepSpec& spec);

/// Sets one parameter of a scenario. Keys: duration_s, seed, push.force_n, push.impulse_ns,
/// push.direction_deg, push.duration_s, push.start_s (every push of the scenario),
/// human.height_m, human.mass_kg, human.strength_scale, human.reflex_delay_s, human.cns_delay_s,
/// human.step_reaction_delay_s, human.stepping (true / false), human.sway_scale (the motor
/// noise's, 0: none; apply it once), human.swing_duration_s,
/// human.step_length_gain, human.max_steps, human.ankle_stiffness_mgh (both ankles' intrinsic
/// plantar/dorsiflexion stiffness together, in m g h of the reference subject), stance.kind
/// (side_by_side / staggered / tandem / angled), stance.length_m, stance.width_m, stance.lead
/// (left / right), push.torque_nm, cuffs.stiffness_scale (every cuff, translation and rotation,
/// damping alike), exo.mode (none / zero_torque / assist), exo.preset (w1 / w2 / w3),
/// exo.com_model (trunk_pendulum / leg_kinematics). Throws common::ConfigError naming `where`,
/// the key and the value.
void apply_param(Scenario& sc, const std::string& key, const std::string& value,
                 const std::string& where);

/// Sets every value of a run: its case's overrides for "case", apply_param for the others.
void apply_point(const SweepSpec& spec, Scenario& sc, const SweepPoint& point,
                 const std::string& where);

struct PoolOptions {
  int jobs = 1;
  bool keep_logs = false;
};

/// exo_scenario sweep: runs the points of the shard (index % shard_count == shard) not yet in
/// out_dir/runs, then writes out_dir/results.csv of every run there. Returns the exit code.
int run_sweep(const std::filesystem::path& spec_path, const std::filesystem::path& out_dir,
              int jobs, int shard, int shard_count);

/// exo_scenario merge: results.csv (out) from the runs in the directories of one sweep's shards
/// (or of a capturability map's: merge_captures); exit 1 and the missing runs named when some
/// are not there.
int merge_sweeps(const std::vector<std::filesystem::path>& dirs, const std::filesystem::path& out);

/// exo_scenario capture: the capturability map of a spec (bisection per direction, user and exo
/// condition), written to out_dir/capture.csv and capture.json. With shards, only the
/// bisections numbered % shard_count == shard run; the table has every bisection finished in
/// out_dir. Returns the exit code.
int run_capture(const std::filesystem::path& spec_path, const std::filesystem::path& out_dir,
                int jobs, int shard = 0, int shard_count = 1);

/// exo_scenario merge of capture maps' folders: capture.csv (out) and capture.json beside it from
/// the runs found in dirs, the bisections replayed from them; exit 1 naming the unfinished.
int merge_captures(const std::vector<std::filesystem::path>& dirs,
                   const std::filesystem::path& out);

}  // namespace exo::apps
