// dds/include/exo/dds/loop.hpp: what a 1 kHz loop between processes needs besides the messages:
// pacing on the wall clock with absolute-time sleeps and its period / jitter / overrun figures,
// and a gate on the tick numbers of the samples it takes (fresh, stale or out of order, lost).
#pragma once
#include <time.h>

#include <chrono>
#include <cstdint>
#include <string>

namespace exo::dds {

/// Ticks without a fresh input after which a real-time loop's watchdog acts (zero torque in the
/// simulator, every joint off in the controller).
inline constexpr int kWatchdogTicks = 3;

/// A loop's timing figures of one tick (all zero: none, as in lockstep).
struct LoopFigures {
  double period_us = 0.0;
  double jitter_us = 0.0;
  double compute_us = 0.0;
  std::uint64_t overruns = 0;
  double publish_us = 0.0;  ///< of compute_us, the time in DDS writes (a PublishTimer's)
};

/// Paces a loop at a fixed rate with clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME): each tick
/// starts at t0 + k / rate, so a late tick does not shift the ones after it. Allocates nothing.
class Pacer {
 public:
  explicit Pacer(double rate_hz) noexcept;

  /// Sleeps until the start of the next tick (returns at once when it is already past) and
  /// measures the period since the previous one. After a stall of more than max_lag ticks the
  /// schedule restarts from now (the lost ticks are counted as overruns), rather than running a
  /// burst of ticks back to back.
  void wait_next() noexcept;
  /// Marks the end of this tick's work: its compute time, and an overrun if it ran past the
  /// start of the next tick.
  void work_done() noexcept;

  /// A loop that runs on the arrival of its input instead of its own clock (the controller on
  /// the simulator's sensor frames): waits with wait_for(std::chrono::nanoseconds), which returns
  /// true when the input is there, at most until one period and a half after the last tick
  /// started, then starts the tick. Its ticks follow the input's clock, one per input; an input
  /// that does not come still gives a tick at that deadline, without it (for the watchdog). The
  /// period, jitter, compute time and overruns are measured as with wait_next. Returns whether the
  /// input came.
  template <class WaitFor>
  bool wait_input(WaitFor&& wait_for) {
    const bool came = wait_for(std::chrono::nanoseconds(input_wait_ns()));
    start_tick();
    return came;
  }
  /// How long wait_input waits now (ns, >= 0).
  [[nodiscard]] std::int64_t input_wait_ns() const noexcept;
  /// Starts a tick now (wait_input's second half).
  void start_tick() noexcept;

  [[nodiscard]] std::uint64_t ticks() const noexcept { return ticks_; }
  [[nodiscard]] double period_us() const noexcept { return period_us_; }
  [[nodiscard]] double jitter_us() const noexcept { return jitter_us_; }
  [[nodiscard]] double compute_us() const noexcept { return compute_us_; }
  [[nodiscard]] std::uint64_t overruns() const noexcept { return overruns_; }
  [[nodiscard]] LoopFigures figures() const noexcept {
    return {period_us_, jitter_us_, compute_us_, overruns_};
  }
  [[nodiscard]] double nominal_period_us() const noexcept {
    return static_cast<double>(period_ns_) * 1e-3;
  }

  static constexpr int kMaxLagTicks = 50;

 private:
  std::int64_t period_ns_;
  std::int64_t next_ns_ = 0;  // start of the next tick
  std::int64_t last_wake_ns_ = 0;
  std::int64_t wake_ns_ = 0;
  std::uint64_t ticks_ = 0;
  double period_us_ = 0.0;
  double jitter_us_ = 0.0;
  double compute_us_ = 0.0;
  std::uint64_t overruns_ = 0;
};

/// Runs the calling thread, and the threads it starts afterwards, under SCHED_FIFO at this priority
/// (1-99), with every page of the process locked in memory. For a process without DDS (a drive
/// emulator, whose bus threads should be real time too). Returns an empty string, or why it
/// failed (no permission: run as root or with CAP_SYS_NICE, or raise the rtprio limit).
[[nodiscard]] std::string set_realtime_priority(int priority);

/// Real time for a process with DDS, step 1 of 2, before the participant is created: every page
/// locked in memory, and the calling thread at nice kHelperNice under the normal scheduler, which
/// the threads DDS starts (receive, events, flow control) inherit. Not all of them may be
/// SCHED_FIFO: Fast DDS 2.9's asynchronous flow-controller thread busy-waits (try_lock in a loop)
/// for a writer's mutex, and at one FIFO priority on 2 CPUs it kept the thread holding that mutex
/// from running: with a monitor attached, exo_sim and exo_controller took 862 s for 10 s of loop.
[[nodiscard]] std::string prepare_loop_realtime();

/// What enter_loop_realtime did.
struct LoopRealtime {
  std::string error;        ///< empty when it worked
  int receive_threads = 0;  ///< threads found waiting in recvfrom and raised
};

/// Step 2, once the participant exists: the calling thread (the loop) under SCHED_FIFO at this
/// priority (1-99), and the process's threads that wait in recvfrom (DDS's UDP receive threads,
/// which deliver the loop's inputs; a bus's receive thread) at one below, so that the loop
/// preempts them. DDS's other threads (events and resends, flow control) stay at nice
/// kHelperNice: ahead of every normal process, behind the loop.
[[nodiscard]] LoopRealtime enter_loop_realtime(int priority);

/// The nice value of a real-time process's other DDS threads.
inline constexpr int kHelperNice = -10;

/// Monotonic nanoseconds (CLOCK_MONOTONIC, the clock Pacer sleeps on).
[[nodiscard]] std::int64_t monotonic_ns() noexcept;

/// Sums what a tick spends handing its samples to DDS: the writes, which serialise each sample
/// and, for a synchronous writer, send it to every matched reader from the calling thread. That
/// is what each process watching the loop adds to the loop's own work (LoopFigures::publish_us,
/// publish_us in sim/timing and exo/timing). Allocates nothing.
class PublishTimer {
 public:
  /// Runs publish() (a writer's write, or several) and adds its wall time to this tick's sum.
  template <class F>
  void timed(F&& publish) {
    const std::int64_t t0 = monotonic_ns();
    publish();
    ns_ += monotonic_ns() - t0;
  }
  /// This tick's sum in microseconds; the next tick starts from 0.
  [[nodiscard]] double take_us() noexcept {
    const double us = static_cast<double>(ns_) * 1e-3;
    ns_ = 0;
    return us;
  }

 private:
  std::int64_t ns_ = 0;
};

/// What a sample's tick number says about it.
enum class Admission : std::uint8_t {
  kFresh,    ///< newer than every sample used so far: use it
  kStale,    ///< not newer than one already used (late, duplicated or reordered): drop it
  kInvalid,  ///< tick 0, or beyond the limit given: drop it
};

/// Admits the samples of one stream by their tick numbers, so nothing is applied out of order,
/// and counts what it drops and the ticks it never saw (gaps). Allocates nothing.
class SequenceGate {
 public:
  /// tick: the sample's; newest_allowed: the highest tick it may carry (a command cannot answer a
  /// sensor frame not yet sent).
  Admission admit(std::uint64_t tick, std::uint64_t newest_allowed = UINT64_MAX) noexcept;
  /// A new stream (a restarted peer numbers from 1 again): forget the last tick, keep the counts.
  void restart() noexcept { last_ = 0; }

  [[nodiscard]] std::uint64_t last() const noexcept { return last_; }
  [[nodiscard]] std::uint64_t fresh() const noexcept { return fresh_; }
  [[nodiscard]] std::uint64_t stale() const noexcept { return stale_; }
  [[nodiscard]] std::uint64_t invalid() const noexcept { return invalid_; }
  /// ticks skipped between two fresh samples
  [[nodiscard]] std::uint64_t lost() const noexcept { return lost_; }

 private:
  std::uint64_t last_ = 0;
  std::uint64_t fresh_ = 0;
  std::uint64_t stale_ = 0;
  std::uint64_t invalid_ = 0;
  std::uint64_t lost_ = 0;
};

}  // namespace exo::dds
