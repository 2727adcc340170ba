// apps/sweep_detail.hpp: what the sweep's spec, runner, merge and capture share: the spec files'
// helpers (hashes, numbers, YAML checks, override sets) and the results table.
#pragma once
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "scenario.hpp"
#include "sweep.hpp"

namespace exo::apps::detail {

using Overrides = std::vector<std::pair<std::string, std::string>>;

/// A file's whole text; ConfigError naming it when it cannot be read.
[[nodiscard]] std::string read_text(const std::filesystem::path& path);
/// FNV-1a of a text, 16 hex digits: a spec's identity for resume.
[[nodiscard]] std::string fnv1a(const std::string& text);
/// The shipped models' texts (what a run depends on besides the spec and the base scenario).
[[nodiscard]] std::string models_text();
/// A number as a spec writes it (no trailing zeros).
[[nodiscard]] std::string format_number(double v);
/// A number of key in [lo, hi]; ConfigError naming where, the key and the value otherwise.
[[nodiscard]] double in_range(const std::string& where, const std::string& key,
                              const std::string& v, double lo, double hi);
/// A spec file parsed; ConfigError naming it when it is not YAML.
[[nodiscard]] YAML::Node load_yaml(const std::filesystem::path& path, const std::string& text);
/// ConfigError naming the first key of map not in allowed.
void reject_unknown(const std::string& where, const YAML::Node& map,
                    const std::set<std::string>& known);
/// {key: value} overrides, each checked on probe.
[[nodiscard]] Overrides overrides(const std::string& where, const YAML::Node& map,
                                  const Scenario& probe);
/// name: {key: value} sets of overrides (a capture's users, a sweep's cases), each checked.
[[nodiscard]] std::vector<std::pair<std::string, Overrides>> named_overrides(
    const std::string& where, const char* what, const YAML::Node& map, const Scenario& probe);
/// Says once on stderr when a push of an exo run falls in the controller's calibration.
void warn_calibration(const Scenario& sc, const std::string& what, double cal);

/// A results.csv cell of a JSON value.
[[nodiscard]] std::string csv_cell(const nlohmann::json& v);
/// A sweep's run folder name: 000042.
[[nodiscard]] std::string run_name(int index);
/// Writes the results of every run of a sweep found in dirs (meta: its sweep.json); returns the
/// indices missing.
std::vector<int> write_results(const nlohmann::json& meta,
                               const std::vector<std::filesystem::path>& dirs,
                               const std::filesystem::path& out);

}  // namespace exo::apps::detail
