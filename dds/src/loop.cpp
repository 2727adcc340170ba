#include "exo/dds/loop.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

namespace exo::dds {

std::string set_realtime_priority(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &p) != 0)
    return "SCHED_FIFO priority " + std::to_string(priority) + ": " + std::strerror(errno);
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    return std::string("mlockall: ") + std::strerror(errno);
  return {};
}

std::string prepare_loop_realtime() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    return std::string("mlockall: ") + std::strerror(errno);
  // PRIO_PROCESS with a thread id: this thread only (Linux); threads started later inherit it
  const auto tid = static_cast<id_t>(syscall(SYS_gettid));
  if (setpriority(PRIO_PROCESS, tid, kHelperNice) != 0)
    return "nice " + std::to_string(kHelperNice) + ": " + std::strerror(errno);
  return {};
}

namespace {

/// The threads of this process other than the caller that are blocked in recvfrom, read from
/// /proc/self/task/TID/syscall (its first field is the number of the system call the thread is
/// in). Read a few times: a receive thread may be busy with a packet at one moment.
std::vector<pid_t> threads_in_recvfrom() {
  const auto self = static_cast<pid_t>(syscall(SYS_gettid));
  std::vector<pid_t> found;
  for (int round = 0; round < 5; ++round) {
    for (const auto& entry : std::filesystem::directory_iterator("/proc/self/task")) {
      const pid_t tid = std::atoi(entry.path().filename().c_str());
      if (tid == self || std::find(found.begin(), found.end(), tid) != found.end()) continue;
      std::ifstream in(entry.path() / "syscall");
      long number = -1;
      if (in >> number && number == SYS_recvfrom) found.push_back(tid);
    }
    timespec pause{0, 10'000'000};
    (void)nanosleep(&pause, nullptr);
  }
  return found;
}

}  // namespace

LoopRealtime enter_loop_realtime(int priority) {
  LoopRealtime r;
  sched_param p{};
  p.sched_priority = priority;
  if (const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p); err != 0) {
    r.error = "SCHED_FIFO priority " + std::to_string(priority) + ": " + std::strerror(err);
    return r;
  }
  sched_param below{};
  below.sched_priority = priority > 1 ? priority - 1 : 1;
  for (const pid_t tid : threads_in_recvfrom()) {
    if (sched_setscheduler(tid, SCHED_FIFO, &below) != 0) {
      r.error =
          "SCHED_FIFO for receive thread " + std::to_string(tid) + ": " + std::strerror(errno);
      return r;
    }
    ++r.receive_threads;
  }
  return r;
}

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  (void)clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

Pacer::Pacer(double rate_hz) noexcept
    : period_ns_(static_cast<std::int64_t>(std::llround(1e9 / rate_hz))) {}

void Pacer::wait_next() noexcept {
  const std::int64_t now = monotonic_ns();
  // the first tick, or a stall of more than kMaxLagTicks: the schedule starts again from this
  // tick's wake-up (not from `now`: the thread may lose the CPU before it wakes, and the next
  // tick would then follow at once)
  bool restart = ticks_ == 0;
  if (!restart && now - next_ns_ > kMaxLagTicks * period_ns_) {
    overruns_ += static_cast<std::uint64_t>((now - next_ns_) / period_ns_);
    restart = true;
  }
  if (restart) next_ns_ = now;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(next_ns_ / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(next_ns_ % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
  wake_ns_ = monotonic_ns();
  if (ticks_ > 0) {
    period_us_ = static_cast<double>(wake_ns_ - last_wake_ns_) * 1e-3;
    jitter_us_ = std::abs(period_us_ - nominal_period_us());
  }
  last_wake_ns_ = wake_ns_;
  next_ns_ = (restart ? wake_ns_ : next_ns_) + period_ns_;
  ++ticks_;
}

std::int64_t Pacer::input_wait_ns() const noexcept {
  if (ticks_ == 0) return period_ns_;
  return std::max<std::int64_t>(0, last_wake_ns_ + period_ns_ + period_ns_ / 2 - monotonic_ns());
}

void Pacer::start_tick() noexcept {
  wake_ns_ = monotonic_ns();
  if (ticks_ > 0) {
    period_us_ = static_cast<double>(wake_ns_ - last_wake_ns_) * 1e-3;
    jitter_us_ = std::abs(period_us_ - nominal_period_us());
  }
  last_wake_ns_ = wake_ns_;
  next_ns_ = wake_ns_ + period_ns_;
  ++ticks_;
}

void Pacer::work_done() noexcept {
  const std::int64_t now = monotonic_ns();
  compute_us_ = static_cast<double>(now - wake_ns_) * 1e-3;
  if (now > next_ns_) ++overruns_;
}

Admission SequenceGate::admit(std::uint64_t tick, std::uint64_t newest_allowed) noexcept {
  if (tick == 0 || tick > newest_allowed) {
    ++invalid_;
    return Admission::kInvalid;
  }
  if (tick <= last_) {
    ++stale_;
    return Admission::kStale;
  }
  if (last_ != 0) lost_ += tick - last_ - 1;
  last_ = tick;
  ++fresh_;
  return Admission::kFresh;
}

}  // namespace exo::dds
