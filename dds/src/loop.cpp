#include "exo/dds/loop.hpp"

#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>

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

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  (void)clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

Pacer::Pacer(double rate_hz) noexcept
    : period_ns_(static_cast<std::int64_t>(std::llround(1e9 / rate_hz))) {}

void Pacer::wait_next() noexcept {
  const std::int64_t now = monotonic_ns();
  if (ticks_ == 0) {
    next_ns_ = now;
  } else if (now - next_ns_ > kMaxLagTicks * period_ns_) {
    overruns_ += static_cast<std::uint64_t>((now - next_ns_) / period_ns_);
    next_ns_ = now;
  }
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
  next_ns_ += period_ns_;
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
