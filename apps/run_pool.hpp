// apps/run_pool.hpp: scenario runs in child processes, at most N at a time, each in a folder of
// its own (DIR.tmp while it runs; DIR when it wrote its summary, DIR.failed with its log
// otherwise), and the progress line of a long batch. Used by sweep, capture and check.
#pragma once
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "scenario.hpp"

namespace exo::apps {

/// A run to do in a child process: its directory and scenario.
struct Job {
  std::filesystem::path dir;
  Scenario scenario;
  nlohmann::json point;  ///< what the run is (a sweep's point.json), written beside its results
};

/// How a run ended.
struct Finished {
  std::filesystem::path dir;
  bool ok = false;     ///< summary.json written (criteria passed or not)
  int exit_code = -1;  ///< the child's: 0 criteria passed, 1 not, 2 bad input or diverged
  std::string error;
};

/// Runs jobs in at most `jobs` child processes. A job runs in DIR.tmp and is renamed to DIR when
/// it wrote its summary; otherwise to DIR.failed (its log kept), and a later call runs it again.
class Pool {
 public:
  Pool(int jobs, bool keep_logs);
  ~Pool();
  Pool(const Pool&) = delete;
  Pool& operator=(const Pool&) = delete;

  [[nodiscard]] bool full() const { return static_cast<int>(running_.size()) >= jobs_; }
  [[nodiscard]] bool idle() const { return running_.empty(); }
  void start(const Job& job);
  /// Waits for one child to end.
  Finished wait_one();

 private:
  int child(const Job& job, const std::filesystem::path& tmp) const;
  static std::string last_error_line(const std::filesystem::path& log, int code);

  int jobs_;
  bool keep_logs_;
  std::map<pid_t, std::filesystem::path> running_;
};

/// Progress on stderr: at most one line a second, and the last.
class Progress {
 public:
  Progress(std::string what, int total) : what_(std::move(what)), total_(total) {}
  void update(int done, int failed, bool last = false);
  void resumed(int n) { resumed_ = n; }

 private:
  std::string what_;
  int total_;
  int resumed_ = 0;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point printed_{};
};

/// A JSON file; std::runtime_error naming it when it is missing or not JSON.
[[nodiscard]] nlohmann::json read_json(const std::filesystem::path& path);
/// Writes a JSON file atomically (through path.tmp).
void write_json(const std::filesystem::path& path, const nlohmann::json& j);

}  // namespace exo::apps
