// The pacing and the sequence gate of the loops between processes (exo/dds/loop.hpp).
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "exo/dds/loop.hpp"

namespace exo::dds {
namespace {

TEST(SequenceGate, AdmitsOnlyNewerTicksAndCountsWhatItDrops) {
  SequenceGate g;
  EXPECT_EQ(g.admit(1), Admission::kFresh);
  EXPECT_EQ(g.admit(2), Admission::kFresh);
  EXPECT_EQ(g.admit(2), Admission::kStale);  // a duplicate
  EXPECT_EQ(g.admit(5), Admission::kFresh);  // 3 and 4 never came
  EXPECT_EQ(g.admit(4), Admission::kStale);  // ... and 4 comes late: never applied after 5
  EXPECT_EQ(g.admit(3), Admission::kStale);
  EXPECT_EQ(g.admit(6), Admission::kFresh);
  EXPECT_EQ(g.last(), 6u);
  EXPECT_EQ(g.fresh(), 4u);
  EXPECT_EQ(g.stale(), 3u);
  EXPECT_EQ(g.lost(), 2u);  // the gap 3..4, even though both came late
  EXPECT_EQ(g.invalid(), 0u);
}

TEST(SequenceGate, RefusesTickZeroAndTicksBeyondTheNewestAllowed) {
  SequenceGate g;
  EXPECT_EQ(g.admit(0), Admission::kInvalid);
  // a command cannot answer a sensor frame that has not been sent
  EXPECT_EQ(g.admit(11, 10), Admission::kInvalid);
  EXPECT_EQ(g.admit(10, 10), Admission::kFresh);
  EXPECT_EQ(g.invalid(), 2u);
  EXPECT_EQ(g.lost(), 0u);  // the first fresh sample opens the stream: no gap before it
}

TEST(SequenceGate, ARestartedStreamNumbersFromOneAgain) {
  SequenceGate g;
  for (std::uint64_t k = 1; k <= 100; ++k) ASSERT_EQ(g.admit(k), Admission::kFresh);
  EXPECT_EQ(g.admit(1), Admission::kStale);
  g.restart();
  EXPECT_EQ(g.admit(1), Admission::kFresh);
  EXPECT_EQ(g.admit(2), Admission::kFresh);
  EXPECT_EQ(g.fresh(), 102u);  // counts are kept
  EXPECT_EQ(g.stale(), 1u);
  EXPECT_EQ(g.lost(), 0u);
}

// The pacer's schedule is absolute: a tick that starts late does not shift the next ones, and a
// stall longer than kMaxLagTicks restarts the schedule (counting the lost ticks) instead of a
// burst.
TEST(Pacer, RestartsItsScheduleAfterAStallAndCountsTheLostTicks) {
  // (on a loaded machine this thread may wait a period or more for a CPU: the assertions are
  // lower bounds of what a stall does, and the last allows half a period of such waiting)
  Pacer p(1000.0);
  p.wait_next();
  p.work_done();
  std::this_thread::sleep_for(std::chrono::milliseconds(80));  // 80 ticks late
  p.wait_next();
  EXPECT_GE(p.overruns(), 79u);
  EXPECT_GE(p.period_us(), 80000.0);
  EXPECT_GE(p.jitter_us(), 79000.0);
  // after the restart the next tick is one period on, not a burst of the missed ones (which
  // would start at once)
  p.wait_next();
  EXPECT_GE(p.period_us(), 500.0);
  EXPECT_EQ(p.ticks(), 3u);
}

TEST(Pacer, AWorkLongerThanAPeriodIsAnOverrun) {
  Pacer p(1000.0);
  p.wait_next();
  std::this_thread::sleep_for(std::chrono::milliseconds(3));
  p.work_done();
  EXPECT_EQ(p.overruns(), 1u);
  EXPECT_GE(p.compute_us(), 3000.0);
}

// On its input: a tick as soon as the input is there, else at one period and a half after the
// last tick (the bounds asserted are those a loaded machine cannot break: waits only get longer)
TEST(Pacer, OnItsInputATickStartsWhenTheInputComesOrAtItsDeadline) {
  Pacer p(1000.0);
  std::chrono::nanoseconds asked{};
  const auto absent = [&](std::chrono::nanoseconds t) {
    asked = t;
    std::this_thread::sleep_for(t);
    return false;
  };
  const auto present = [&](std::chrono::nanoseconds t) {
    asked = t;
    return true;
  };
  EXPECT_TRUE(p.wait_input(present));  // the first tick: no period yet
  EXPECT_EQ(p.ticks(), 1u);
  EXPECT_FALSE(p.wait_input(absent));
  EXPECT_LE(asked.count(), 1'500'000);
  EXPECT_GE(p.period_us(), 1500.0);  // it waited the whole deadline
  EXPECT_GE(p.jitter_us(), 500.0);
  // the input there at once: the tick starts without waiting for the clock
  const auto before = std::chrono::steady_clock::now();
  EXPECT_TRUE(p.wait_input(present));
  EXPECT_LT(std::chrono::steady_clock::now() - before, std::chrono::milliseconds(1000))
      << "a tick on an input waits for nothing";
  EXPECT_EQ(p.ticks(), 3u);
  // the tick's work past one period is an overrun, as on the clock
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  p.work_done();
  EXPECT_EQ(p.overruns(), 1u);
  // a deadline already past: no wait at all
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_EQ(p.input_wait_ns(), 0);
}

TEST(PublishTimer, SumsWhatItTimedInATickAndNothingElse) {
  PublishTimer t;
  int writes = 0;
  t.timed([&] {
    ++writes;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // work that is not a write
  t.timed([&] {
    ++writes;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  EXPECT_EQ(writes, 2);
  const double us = t.take_us();
  EXPECT_GE(us, 3000.0);
  EXPECT_LT(us, 200000.0);
  EXPECT_EQ(t.take_us(), 0.0);  // the next tick starts from nothing
}

}  // namespace
}  // namespace exo::dds
