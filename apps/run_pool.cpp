#include "run_pool.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <utility>

#include "scenario_run.hpp"

namespace exo::apps {

namespace fs = std::filesystem;
using nlohmann::json;

Pool::Pool(int jobs, bool keep_logs, bool resume)
    : jobs_(std::max(1, jobs)), keep_logs_(keep_logs), resume_(resume) {}

Pool::~Pool() {
  for (const auto& r : running_) (void)kill(r.first, SIGKILL);
  for (const auto& r : running_) (void)waitpid(r.first, nullptr, 0);
}

Pool::Start Pool::start(const Job& job, bool block) {
  FileLock claim = FileLock::try_take(job.dir.string() + ".lock", block);
  if (!claim.held()) return Start::kHeldElsewhere;
  // a process that held it finished it in the meantime
  if (resume_ && fs::exists(job.dir / "summary.json")) {
    claim.release_and_remove();
    return Start::kDoneElsewhere;
  }
  // left by a run whose process died (its claim went with it)
  const fs::path tmp = job.dir.string() + ".tmp";
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  if (!job.point.is_null()) write_json(tmp / "point.json", job.point);
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    // a run dies with its sweep (a preempted or cancelled task leaves no run behind)
    (void)prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(2);
    _exit(child(job, tmp));
  }
  running_.emplace(pid, Running{job.dir, std::move(claim)});
  return Start::kStarted;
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
  f.dir = it->second.dir;
  FileLock claim = std::move(it->second.claim);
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
    // the error beside the run's point, for the results table of any process
    json point = fs::exists(tmp / "point.json") ? read_json(tmp / "point.json") : json::object();
    point["error"] = f.error;
    write_json(tmp / "point.json", point);
    const fs::path failed = f.dir.string() + ".failed";
    fs::remove_all(failed);
    fs::rename(tmp, failed);
  }
  claim.release_and_remove();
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

Progress::Progress(std::string what, int total)
    : what_(std::move(what)), total_(total), terminal_(isatty(2) != 0) {}

std::string Progress::line(int done, int failed) const {
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  const int fresh = done - resumed_;
  char buf[256];
  int n = std::snprintf(buf, sizeof buf, "%s: %d / %d runs (%d resumed, %d failed), %.0f s",
                        what_.c_str(), done, total_, resumed_, failed, el);
  if (fresh > 0 && done < total_ && n > 0 && n < static_cast<int>(sizeof buf))
    n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), ", about %.0f s left",
                       el / fresh * (total_ - done));
  return buf;
}

void Progress::update(int done, int failed, bool last) {
  done_ = done;
  failed_ = failed;
  const auto now = std::chrono::steady_clock::now();
  const double every = terminal_ ? 0.25 : interval_s_;
  if (!last && printed_ && now - *printed_ < std::chrono::duration<double>(every)) return;
  printed_ = now;
  const std::string l = line(done, failed);
  if (terminal_) {
    // redrawn in place; the last one keeps its line
    std::fprintf(stderr, "\r\033[K%s%s", l.c_str(), last ? "\n" : "");
    drawn_ = !last;
  } else {
    std::fprintf(stderr, "%s\n", l.c_str());
  }
  std::fflush(stderr);
}

void Progress::say(const std::string& message) {
  if (drawn_) std::fprintf(stderr, "\r\033[K");
  std::fprintf(stderr, "%s\n", message.c_str());
  if (drawn_) std::fprintf(stderr, "%s", line(done_, failed_).c_str());
  std::fflush(stderr);
}

std::optional<json> read_json_if(const fs::path& path) {
  std::ifstream in(path);
  if (!in) {
    if (errno == ENOENT) return std::nullopt;
    throw std::runtime_error("cannot open " + path.string() + ": " + std::strerror(errno));
  }
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error(path.string() + ": not valid JSON: " + e.what());
  }
}

json read_json(const fs::path& path) {
  std::optional<json> j = read_json_if(path);
  if (!j) throw std::runtime_error("cannot open " + path.string() + ": " + std::strerror(ENOENT));
  return std::move(*j);
}

fs::path temp_name(const fs::path& path) {
  static const std::string host = [] {
    char h[256] = {};
    if (gethostname(h, sizeof h - 1) != 0) return std::string("host");
    std::string s = h;
    for (char& c : s)
      if (c == '/') c = '_';
    return s;
  }();
  std::string name = path.string();
  name += ".tmp.";
  name += host;
  name += '.';
  name += std::to_string(getpid());
  return name;
}

void write_text(const fs::path& path, const std::string& text) {
  const fs::path tmp = temp_name(path);
  {
    std::ofstream out(tmp);
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error("cannot write " + path.string());
    }
  }
  fs::rename(tmp, path);
}

void write_json(const fs::path& path, const json& j) { write_text(path, j.dump(2) + "\n"); }

namespace {

/// Filesystems without POSIX locks answer these.
bool no_locks(int err) { return err == ENOLCK || err == ENOSYS || err == EOPNOTSUPP; }

void say_unlocked(const fs::path& path) {
  static bool said = false;
  if (said) return;
  said = true;
  std::fprintf(stderr,
               "exo_scenario: %s: this filesystem takes no locks (Lustre without -o flock?): "
               "runs are not claimed, so no two processes may run the same shard into one "
               "--out\n",
               path.c_str());
}

}  // namespace

FileLock::~FileLock() {
  if (fd_ >= 0) (void)close(fd_);
}

FileLock& FileLock::operator=(FileLock&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) (void)close(fd_);
    fd_ = std::exchange(o.fd_, -1);
    unlocked_ = std::exchange(o.unlocked_, false);
    path_ = std::move(o.path_);
  }
  return *this;
}

FileLock FileLock::wait(const fs::path& path) {
  FileLock l;
  l.path_ = path;
  l.fd_ = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (l.fd_ < 0)
    throw std::runtime_error("cannot create the lock " + path.string() + ": " +
                             std::strerror(errno));
  struct flock fl {};
  fl.l_type = F_WRLCK;
  fl.l_whence = SEEK_SET;
  int rc = 0;
  do {
    rc = fcntl(l.fd_, F_SETLKW, &fl);
  } while (rc < 0 && errno == EINTR);
  if (rc < 0) {
    const int err = errno;
    (void)close(std::exchange(l.fd_, -1));
    if (!no_locks(err))
      throw std::runtime_error("cannot lock " + path.string() + ": " + std::strerror(err));
    say_unlocked(path);
    l.unlocked_ = true;
  }
  return l;
}

FileLock FileLock::try_take(const fs::path& path, bool block) {
  for (;;) {
    FileLock l;
    l.path_ = path;
    l.fd_ = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (l.fd_ < 0)
      throw std::runtime_error("cannot create the lock " + path.string() + ": " +
                               std::strerror(errno));
    struct flock fl {};
    fl.l_type = F_WRLCK;
    fl.l_whence = SEEK_SET;
    int rc = 0;
    do {
      rc = fcntl(l.fd_, block ? F_SETLKW : F_SETLK, &fl);
    } while (rc < 0 && block && errno == EINTR);
    if (rc < 0) {
      const int err = errno;
      (void)close(std::exchange(l.fd_, -1));
      if (err == EACCES || err == EAGAIN) return FileLock{};
      // NFSv3: the holder removed the file we opened; as below, take the one at path now
      if (err == ESTALE) continue;
      if (!no_locks(err))
        throw std::runtime_error("cannot lock " + path.string() + ": " + std::strerror(err));
      say_unlocked(path);
      l.unlocked_ = true;
      return l;
    }
    // the holder before us may have removed the file as we opened it: then ours is stale
    struct stat held {
    }, now{};
    if (fstat(l.fd_, &held) == 0 && stat(path.c_str(), &now) == 0 && held.st_ino == now.st_ino &&
        held.st_dev == now.st_dev)
      return l;
  }
}

void FileLock::release_and_remove() {
  if (fd_ >= 0 || unlocked_) (void)unlink(path_.c_str());
  if (fd_ >= 0) (void)close(std::exchange(fd_, -1));
  unlocked_ = false;
}

}  // namespace exo::apps
