// apps/check.hpp: exo_scenario check, the scenarios as tests in a user's own CI. Every scenario
// file given (or found in a folder given) runs, N at a time, each into a folder of its own; one
// verdict line each and a summary on stdout, and a JUnit XML report that GitLab, GitHub Actions
// and Jenkins read (a scenario a test case, its failed criteria the failure's message).
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace exo::apps {

/// One scenario's verdict.
struct CheckResult {
  std::string name;            ///< the scenario's name (its file's when it did not load)
  std::filesystem::path file;  ///< the scenario file
  std::filesystem::path dir;   ///< its run folder (logs, summary.json)
  enum class Verdict { kPass, kFail, kError } verdict = Verdict::kError;
  std::vector<std::string> failures;  ///< the criteria that did not hold (kFail)
  std::string error;                  ///< what went wrong (kError: bad file, crash, divergence)
  double wall_s = 0.0;
};

/// The scenario files of the inputs: a file as it is, a folder's *.yaml files (recursively), in
/// sorted order. Throws std::invalid_argument naming an input that is neither.
[[nodiscard]] std::vector<std::filesystem::path> scenario_files(
    const std::vector<std::filesystem::path>& inputs);

/// The JUnit XML of a check (one testsuite, one testcase per scenario).
[[nodiscard]] std::string junit_xml(const std::vector<CheckResult>& results, double wall_s);

/// exo_scenario check: runs every scenario of the inputs into out_dir/NAME with `jobs` processes,
/// prints a verdict line each and a summary, writes the JUnit report when asked. Exit 0 when every
/// scenario's criteria hold, 1 when any fails or errs, 2 when no scenario was found.
int run_check(const std::vector<std::filesystem::path>& inputs,
              const std::filesystem::path& out_dir, int jobs,
              const std::optional<std::filesystem::path>& junit);

}  // namespace exo::apps
