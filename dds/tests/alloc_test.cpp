// The control path allocates nothing, DDS included (issue 22): every operator new of the calling
// thread is counted around the loop's DDS calls once a run is going: the simulator's write of a
// sensor frame and take of a command, the controller's take of the frame and write of the
// command, with the real-time and the lockstep QoS profiles, over UDP as the processes use it.
// Fast DDS's own threads (receive, events) are not the control path and are not counted. The
// two participants are in one process here, which Fast DDS would connect without a socket
// (intra-process delivery: the writer's thread then fills the reader's history, and that
// allocates a vector per sample, in DataReaderHistory::update_instance_nts); the loop's processes
// never share one, so intra-process delivery is off, as between them. A binary of its own: it
// replaces the global operator new.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <optional>
#include <string>
#include <thread>

#include <fastrtps/xmlparser/XMLProfileManager.h>

#include "exo/dds/log_batch.hpp"
#include "exo/dds/participant.hpp"
#include "exo_msgsPubSubTypes.h"

namespace {
thread_local bool t_counting = false;
thread_local long t_allocations = 0;
}  // namespace

void* operator new(std::size_t n) {
  if (t_counting) ++t_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (t_counting) ++t_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
// the replacement new and delete are malloc and free: GCC, inlining both into a caller, takes the
// pair for a mismatch
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace exo::dds {
namespace {

using SensorWriter = Writer<msg::SensorFrame, msg::SensorFramePubSubType>;
using SensorReader = Reader<msg::SensorFrame, msg::SensorFramePubSubType>;
using CommandWriter = Writer<msg::MotorCommand, msg::MotorCommandPubSubType>;
using CommandReader = Reader<msg::MotorCommand, msg::MotorCommandPubSubType>;

// as between the loop's processes (see the top of this file)
void intraprocess_off() {
  eprosima::fastrtps::LibrarySettingsAttributes lib;
  lib.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(lib);
}

int test_domain() { return 100 + static_cast<int>(getpid() % 100); }

struct Counted {
  long writes = 0, takes = 0;
};

// The loop's calls for `cycles` round trips after `warmup`: counts the allocations of this
// thread inside write() and take() only.
Counted run_loop(Timing timing, int warmup, int cycles,
                 const std::optional<std::string>& keystore = std::nullopt) {
  intraprocess_off();
  const auto identity = [&](const char* enclave) -> std::optional<Security> {
    if (!keystore) return std::nullopt;
    return Security{*keystore, enclave};
  };
  Participant sim(test_domain(), default_qos_path(), Transport::kUdp, identity("sim"));
  Participant ctl(test_domain(), default_qos_path(), Transport::kUdp, identity("controller"));
  SensorWriter sensors_out(sim, kSensorsTopic, timing);
  CommandReader commands_in(sim, kCommandTopic, timing);
  SensorReader sensors_in(ctl, kSensorsTopic, timing);
  CommandWriter commands_out(ctl, kCommandTopic, timing);
  EXPECT_TRUE(
      wait_matched(std::chrono::seconds(10), sensors_out, commands_in, sensors_in, commands_out));
  msg::SensorFrame s, s_in;
  msg::MotorCommand c, c_in;
  Counted counted;
  const auto counted_call = [](long& into, auto&& call) {
    t_allocations = 0;
    t_counting = true;
    const bool r = call();
    t_counting = false;
    into += t_allocations;
    return r;
  };
  int answered = 0;
  for (int k = 1; k <= warmup + cycles; ++k) {
    const bool count = k > warmup;
    long ignored = 0;
    s.header().tick(static_cast<std::uint64_t>(k));
    counted_call(count ? counted.writes : ignored, [&] { return sensors_out.write(s); });
    if (!sensors_in.wait(std::chrono::milliseconds(50))) continue;
    while (counted_call(count ? counted.takes : ignored, [&] { return sensors_in.take(s_in); })) {
      c.header(s_in.header());
      counted_call(count ? counted.writes : ignored, [&] { return commands_out.write(c); });
    }
    if (!commands_in.wait(std::chrono::milliseconds(50))) continue;
    while (counted_call(count ? counted.takes : ignored, [&] { return commands_in.take(c_in); }))
      answered += count ? 1 : 0;
  }
  EXPECT_GT(answered, cycles / 2) << "the loop did not run";
  return counted;
}

TEST(DdsAllocations, TheCounterCountsThisThread) {
  t_allocations = 0;
  t_counting = true;
  int* volatile p = new int(3);  // volatile: the pair new/delete may not be elided
  t_counting = false;
  delete p;
  EXPECT_EQ(t_allocations, 1);
  std::thread([] {
    int* volatile q = new int(4);  // another thread: not counted
    delete q;
  }).join();
  EXPECT_EQ(t_allocations, 1);
}

TEST(DdsAllocations, NoneInTheRealTimeLoopsWriteAndTake) {
  const Counted c = run_loop(Timing::kRealtime, 200, 1000);
  EXPECT_EQ(c.writes, 0);
  EXPECT_EQ(c.takes, 0);
}

TEST(DdsAllocations, NoneInTheLockstepLoopsWriteAndTake) {
  const Counted c = run_loop(Timing::kLockstep, 200, 1000);
  EXPECT_EQ(c.writes, 0);
  EXPECT_EQ(c.takes, 0);
}

// With DDS-Security (the payload encrypted, the default governance): what encrypting costs the
// loop's thread in allocations
TEST(DdsAllocations, SecureRealTimeLoopsWriteAndTake) {
  const std::string ks =
      (std::filesystem::temp_directory_path() / ("exo_alloc_keys_" + std::to_string(getpid())))
          .string();
  ASSERT_EQ(std::system((std::string(EXO_KEYSTORE_SH) + " -k " + ks + " init > /dev/null").c_str()),
            0);
  const Counted c = run_loop(Timing::kRealtime, 200, 1000, ks);
  std::filesystem::remove_all(ks);
  EXPECT_EQ(c.writes, 0);
  EXPECT_EQ(c.takes, 0);
}

// The per-tick sim/truth and exo/status are written on the loop's thread; their readers are
// watchers (exo_monitor, best-effort), as exo_record reads the batches. Their writers' profile
// (kWatchedTiming) allocates nothing per write with a watcher matched, and the watcher gets them.
// (The reliable record profiles allocate 10 times a write here, the watcher best-effort too.)
TEST(DdsAllocations, NoneInThePerTickWritesToAWatcher) {
  intraprocess_off();
  Participant sim(test_domain(), default_qos_path(), Transport::kUdp);
  Participant mon(test_domain(), default_qos_path(), Transport::kMonitor);
  Writer<msg::SimTruth, msg::SimTruthPubSubType> out(sim, kTruthTopic, kWatchedTiming);
  Reader<msg::SimTruth, msg::SimTruthPubSubType> in(mon, kTruthTopic, Timing::kMonitor);
  ASSERT_TRUE(wait_matched(std::chrono::seconds(10), out, in));
  msg::SimTruth t, t_in;
  long allocations = 0;
  int taken = 0;
  for (int k = 1; k <= 1200; ++k) {
    t.header().tick(static_cast<std::uint64_t>(k));
    t_allocations = 0;
    t_counting = k > 200;
    (void)out.write(t);
    t_counting = false;
    allocations += t_allocations;
    while (in.take(t_in)) ++taken;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  // what is still on its way
  for (int k = 0; k < 100 && taken < 1200; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    while (in.take(t_in)) ++taken;
  }
  EXPECT_EQ(allocations, 0) << "in 1000 writes";
  EXPECT_GT(taken, 1000) << "the watcher gets them (of 1200)";
}

// The logged topics' batches (sim/truth_log, exo/status_log) as the loop's processes add to them
// each tick: nothing allocated on the loop's thread, also when a full batch goes out (its DDS
// write, which allocates, is on the batch writer's own thread)
TEST(DdsAllocations, NoneInAddingToTheLogBatches) {
  intraprocess_off();
  Participant sim(test_domain(), default_qos_path(), Transport::kUdp);
  Participant rec(test_domain(), default_qos_path(), Transport::kUdp);
  BatchWriter<msg::SimTruthBatch, msg::SimTruth, msg::SimTruthBatchPubSubType> writer(
      sim, kTruthLogTopic, Timing::kLogBatchLockstep);
  Reader<msg::SimTruthBatch, msg::SimTruthBatchPubSubType> reader(rec, kTruthLogTopic,
                                                                  Timing::kLogBatchLockstep);
  for (int i = 0; i < 1000 && (writer.matched() == 0 || reader.matched() == 0); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(writer.matched(), 1);
  static msg::SimTruth t;
  static msg::SimTruthBatch batch;  // 30 kB: not on the stack
  long allocations = 0, batches = 0, samples = 0;
  for (std::uint64_t k = 1; k <= 2000; ++k) {
    t.header().tick(k);
    t_allocations = 0;
    t_counting = true;
    writer.add(t);
    if (k % 300 == 0) writer.flush();
    t_counting = false;
    allocations += t_allocations;
    while (reader.take(batch)) {
      ++batches;
      samples += batch.count();
    }
    if (k % 25 == 0) std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  ASSERT_TRUE(writer.drain(std::chrono::seconds(5)));
  while (reader.take(batch)) {
    ++batches;
    samples += batch.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(samples, 2000);
  EXPECT_GE(batches, 2000 / 25);
  EXPECT_EQ(writer.refused(), 0U);
}

}  // namespace
}  // namespace exo::dds
