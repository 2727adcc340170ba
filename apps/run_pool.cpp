#include "run_pool.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "scenario_run.hpp"

namespace exo::apps {

namespace fs = std::filesystem;
using nlohmann::json;

Pool::Pool(int jobs, bool keep_logs) : jobs_(std::max(1, jobs)), keep_logs_(keep_logs) {}

Pool::~Pool() {
  for (const auto& r : running_) (void)kill(r.first, SIGKILL);
  for (const auto& r : running_) (void)waitpid(r.first, nullptr, 0);
}

void Pool::start(const Job& job) {
  const fs::path tmp = job.dir.string() + ".tmp";
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  if (!job.point.is_null()) write_json(tmp / "point.json", job.point);
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) _exit(child(job, tmp));
  running_.emplace(pid, job.dir);
}

Finished Pool::wait_one() {
  int status = 0;
  pid_t pid = -1;
  do {
    pid = waitpid(-1, &status, 0);
  } while (pid < 0 && errno == EINTR);
  if (pid < 0) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
  const auto it = running_.find(pid);
  if (it == running_.end()) throw std::runtime_error("waitpid: a child that is not a run");
  Finished f;
  f.dir = it->second;
  running_.erase(it);
  const fs::path tmp = f.dir.string() + ".tmp";
  const bool exited = WIFEXITED(status);
  const int code = exited ? WEXITSTATUS(status) : -1;
  f.exit_code = code;
  f.ok = exited && (code == 0 || code == 1) && fs::exists(tmp / "summary.json");
  // a simulation that diverged (exit 2) still wrote its summary: an outcome, marked as such
  if (exited && code == 2 && fs::exists(tmp / "summary.json"))
    f.ok = read_json(tmp / "summary.json").value("diverged", false);
  if (f.ok) {
    fs::remove_all(f.dir);
    fs::remove_all(f.dir.string() + ".failed");
    fs::rename(tmp, f.dir);
  } else {
    f.error = exited ? last_error_line(tmp / "log.txt", code)
                     : "killed by signal " + std::to_string(WTERMSIG(status));
    const fs::path failed = f.dir.string() + ".failed";
    fs::remove_all(failed);
    fs::rename(tmp, failed);
  }
  return f;
}

int Pool::child(const Job& job, const fs::path& tmp) const {
  const int fd = open((tmp / "log.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    (void)dup2(fd, 1);
    (void)dup2(fd, 2);
    (void)close(fd);
  }
  try {
    RunOptions o;
    o.keep_logs = keep_logs_;
    const RunOutcome out = run_scenario(job.scenario, tmp, o);
    std::fputs(out.report.c_str(), stdout);
    std::fflush(stdout);
    return out.passed ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "exo_scenario: %s\n", e.what());
    std::fflush(stderr);
    return 2;
  }
}

std::string Pool::last_error_line(const fs::path& log, int code) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (line.rfind("exo_scenario: ", 0) == 0) last = line.substr(14);
  return last.empty() ? "exit " + std::to_string(code) : last;
}

void Progress::update(int done, int failed, bool last) {
  const auto now = std::chrono::steady_clock::now();
  if (!last && now - printed_ < std::chrono::seconds(1)) return;
  printed_ = now;
  const double el = std::chrono::duration<double>(now - t0_).count();
  const int fresh = done - resumed_;
  std::fprintf(stderr, "%s: %d / %d runs (%d resumed, %d failed), %.0f s", what_.c_str(), done,
               total_, resumed_, failed, el);
  if (fresh > 0 && done < total_)
    std::fprintf(stderr, ", about %.0f s left", el / fresh * (total_ - done));
  std::fprintf(stderr, "\n");
}

json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error(path.string() + ": not valid JSON: " + e.what());
  }
}

void write_json(const fs::path& path, const json& j) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << '\n';
    if (!out) throw std::runtime_error("cannot write " + path.string());
  }
  fs::rename(tmp, path);
}

}  // namespace exo::apps
