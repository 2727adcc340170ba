// dds/include/exo/dds/log_batch.hpp: the logged topics in batches, written off the loop's thread.
#pragma once
#include <pthread.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <semaphore>
#include <string>
#include <thread>
#include <tuple>
#include <type_traits>
#include <utility>

#include "exo/dds/participant.hpp"

namespace exo::dds {

/// The samples of a logged topic in batches (sim/truth_log, exo/status_log, for exo_record): Batch
/// is the IDL's batch type, with count and a fixed array samples[] of Sample. The loop's thread
/// adds a sample each tick, a copy into a ring of batches; a full batch, or the open one at
/// flush(), goes to a thread of its own, which writes it to DDS. A reliable Fast DDS 2.9 writer
/// allocates on every write (its StatefulWriter's std::function callbacks, ~10 per write) and
/// serialising 30 kB is not the loop's work: the loop's thread neither allocates nor blocks here,
/// unless all kRing batches wait to be written (a reader holding the lockstep writer back: then it
/// sleeps on a futex until one is written, as lockstep must lose nothing). A batch DDS refuses
/// (its reliable history full past the 5 s block) is counted in refused().
template <class Batch, class Sample, class PubSubType>
class BatchWriter {
 public:
  static constexpr std::size_t kRing = 8;

  BatchWriter(Participant& participant, const std::string& topic, Timing timing)
      : writer_(participant, topic, timing), ring_(std::make_unique<Batch[]>(kRing)) {
    thread_ = std::thread([this] { write_batches(); });
    (void)pthread_setname_np(thread_.native_handle(), "exo_log_batch");
  }
  ~BatchWriter() {
    flush();
    stop_.store(true, std::memory_order_release);
    ready_.release();
    thread_.join();
  }
  BatchWriter(const BatchWriter&) = delete;
  BatchWriter& operator=(const BatchWriter&) = delete;

  /// Adds one sample; a full batch is handed to the writing thread.
  void add(const Sample& sample) {
    ring_[handed_ % kRing].samples()[count_++] = sample;
    if (count_ == capacity()) hand_over();
  }
  /// Hands the samples added since the last batch, if any, to the writing thread.
  void flush() {
    if (count_ > 0) hand_over();
  }
  /// flush(), then waits until every batch is written and acknowledged by the matched reliable
  /// readers, or the timeout passes; true when all are (call before leaving).
  bool drain(std::chrono::milliseconds timeout) {
    flush();
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (written_.load(std::memory_order_acquire) < handed_) {
      if (std::chrono::steady_clock::now() >= end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        end - std::chrono::steady_clock::now());
    return writer_.wait_acknowledged(std::max(left, std::chrono::milliseconds(0)));
  }
  /// Batches DDS refused (a reliable history full for too long).
  [[nodiscard]] std::uint64_t refused() const noexcept {
    return refused_.load(std::memory_order_relaxed);
  }
  [[nodiscard]] int matched() const { return writer_.matched(); }
  [[nodiscard]] static constexpr std::size_t capacity() noexcept {
    return std::tuple_size_v<std::remove_reference_t<decltype(std::declval<Batch&>().samples())>>;
  }

 private:
  void hand_over() {
    ring_[handed_ % kRing].count(static_cast<std::uint16_t>(count_));
    count_ = 0;
    // the batch after it must be free: written by the thread (waited for only when all are held;
    // asleep, not spinning: a SCHED_FIFO loop spinning could starve the writing thread)
    for (;;) {
      const std::uint64_t written = written_.load(std::memory_order_acquire);
      if (handed_ + 1 - written < kRing) break;
      written_.wait(written, std::memory_order_acquire);
    }
    ++handed_;
    handed_shared_.store(handed_, std::memory_order_release);
    ready_.release();
  }
  void write_batches() {
    std::uint64_t written = 0;
    for (;;) {
      ready_.acquire();
      const std::uint64_t handed = handed_shared_.load(std::memory_order_acquire);
      for (; written < handed; ++written) {
        if (!writer_.write(ring_[written % kRing]))
          refused_.fetch_add(1, std::memory_order_relaxed);
        written_.store(written + 1, std::memory_order_release);
        written_.notify_one();
      }
      // leaves once stopped and every batch handed over is written (the destructor's flush()
      // may hand over the last while this thread was still writing an earlier one)
      if (stop_.load(std::memory_order_acquire) &&
          written == handed_shared_.load(std::memory_order_acquire))
        return;
    }
  }

  Writer<Batch, PubSubType> writer_;
  std::unique_ptr<Batch[]> ring_;
  std::size_t count_ = 0;     ///< samples in the open batch (the loop's thread)
  std::uint64_t handed_ = 0;  ///< batches handed over (the loop's thread)
  std::atomic<std::uint64_t> handed_shared_{0};
  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint64_t> refused_{0};
  std::atomic<bool> stop_{false};
  std::counting_semaphore<> ready_{0};
  std::thread thread_;
};

}  // namespace exo::dds
