// apps/run_pool.hpp: scenario runs in child processes, at most N at a time, each in a folder of
// its own (DIR.tmp while it runs; DIR when it wrote its summary, DIR.failed with its log
// otherwise), and the progress line of a long batch. Used by sweep, capture and check.
//
// Several processes may share one output folder (shards of a sweep on a cluster, a shard started
// twice, a requeued task): a run is claimed by a lock on DIR.lock held while it runs (released by
// the kernel when its holder dies, also on NFS), temporary files carry the host and process in
// their names, and the tables every process rewrites are written under the folder's lock.
#pragma once
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "scenario.hpp"

namespace exo::apps {

/// A run to do in a child process: its directory and scenario.
struct Job {
  std::filesystem::path dir;
  Scenario scenario;
  nlohmann::json point;  ///< what the run is (a sweep's point.json), written beside its results
};

/// An exclusive lock on a file (fcntl, so also over NFS), released when it is destroyed or its
/// process dies. Filesystems without locks (Lustre mounted without -o flock) are said once on
/// stderr and run unlocked.
class FileLock {
 public:
  FileLock() = default;
  ~FileLock();
  FileLock(FileLock&& o) noexcept : fd_(o.fd_), unlocked_(o.unlocked_), path_(std::move(o.path_)) {
    o.fd_ = -1;
    o.unlocked_ = false;
  }
  FileLock& operator=(FileLock&& o) noexcept;
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

  /// Waits for the lock on path (created when missing, kept afterwards).
  [[nodiscard]] static FileLock wait(const std::filesystem::path& path);
  /// The lock on path if nobody holds it, else an empty lock; with block, waits for the holder to
  /// release it. The file is removed on release (release_and_remove), so a taker checks that it
  /// locked the file still at path (and takes it again if not).
  [[nodiscard]] static FileLock try_take(const std::filesystem::path& path, bool block = false);
  [[nodiscard]] bool held() const { return fd_ >= 0 || unlocked_; }
  /// Removes the file, then releases the lock.
  void release_and_remove();

 private:
  int fd_ = -1;
  bool unlocked_ = false;  ///< the filesystem has no locks: held without one
  std::filesystem::path path_;
};

/// How a run ended.
struct Finished {
  std::filesystem::path dir;
  bool ok = false;     ///< summary.json written (criteria passed or not)
  int exit_code = -1;  ///< the child's: 0 criteria passed, 1 not, 2 bad input or diverged
  std::string error;
};

/// Runs jobs in at most `jobs` child processes. A job runs in DIR.tmp and is renamed to DIR when
/// it wrote its summary; otherwise to DIR.failed (its log kept, its error in point.json), and a
/// later call runs it again. A job another process holds is not started (or, with block, once
/// that process has let it go), nor (resume) one that has its summary by the time it is claimed.
class Pool {
 public:
  Pool(int jobs, bool keep_logs, bool resume = true);
  ~Pool();
  Pool(const Pool&) = delete;
  Pool& operator=(const Pool&) = delete;

  [[nodiscard]] bool full() const { return static_cast<int>(running_.size()) >= jobs_; }
  [[nodiscard]] bool idle() const { return running_.empty(); }
  /// How a start went: started, or not because another process holds the run or finished it.
  enum class Start { kStarted, kHeldElsewhere, kDoneElsewhere };
  /// block: wait while another process holds the run (then it is done, or started here: the
  /// holder died or its run failed); never kHeldElsewhere.
  Start start(const Job& job, bool block = false);
  /// Waits for one child to end.
  Finished wait_one();

 private:
  struct Running {
    std::filesystem::path dir;
    FileLock claim;  ///< DIR.lock, held while the run runs
  };
  int child(const Job& job, const std::filesystem::path& tmp) const;
  static std::string last_error_line(const std::filesystem::path& log, int code);

  int jobs_;
  bool keep_logs_;
  bool resume_;
  std::map<pid_t, Running> running_;
};

/// Progress on stderr: runs done of the total, resumed, failed, the time and an ETA from the runs
/// done here. On a terminal one line redrawn in place (4 times a second at most); otherwise (a
/// log file, a Slurm task's output) a line every `interval_s` (5 s) and the last.
class Progress {
 public:
  Progress(std::string what, int total);
  void update(int done, int failed, bool last = false);
  void resumed(int n) { resumed_ = n; }
  /// A message of its own line (a failed run), the progress line drawn again after it.
  void say(const std::string& line);
  /// The line as printed (for the tests): "sweep x: 3 / 8 runs (1 resumed, 0 failed), 4 s, ..."
  [[nodiscard]] std::string line(int done, int failed) const;
  void set_terminal(bool terminal, double interval_s) {
    terminal_ = terminal;
    interval_s_ = interval_s;
  }

 private:
  std::string what_;
  int total_;
  int resumed_ = 0;
  bool terminal_ = false;
  double interval_s_ = 5.0;
  int done_ = 0, failed_ = 0;
  bool drawn_ = false;  ///< a terminal line is on screen without its newline
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  std::optional<std::chrono::steady_clock::time_point> printed_;
};

/// A JSON file; std::runtime_error naming it when it is missing or not JSON.
[[nodiscard]] nlohmann::json read_json(const std::filesystem::path& path);
/// read_json, or nothing when the file is not there (a run folder another process removes as it
/// runs the run again).
[[nodiscard]] std::optional<nlohmann::json> read_json_if(const std::filesystem::path& path);
/// A temporary name beside path unique to this process: path.tmp.HOST.PID (processes on several
/// hosts may share the folder).
[[nodiscard]] std::filesystem::path temp_name(const std::filesystem::path& path);
/// Writes a file atomically (through its temp_name, then rename).
void write_text(const std::filesystem::path& path, const std::string& text);
/// Writes a JSON file atomically.
void write_json(const std::filesystem::path& path, const nlohmann::json& j);

}  // namespace exo::apps
