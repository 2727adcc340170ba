// hil/tests/alloc_test.cpp: the master's cycle allocates nothing once the drives are up, and
// neither does a fault reaction (the control path's rule). Counts every operator new of this test
// binary while a flag is set.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "rig.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace exo::hil {
namespace {

TEST(MasterAllocations, TheCounterCounts) {
  g_allocations = 0;
  g_counting = true;
  auto* v = new std::vector<int>(10);
  g_counting = false;
  delete v;
  EXPECT_EQ(g_allocations.load(), 2);  // the vector and its buffer
  g_allocations = 0;
}

TEST(MasterAllocations, NoneInTheCycleNorInAFault) {
  DriveFaults f;
  f.emcy_after_s = 0.5;
  testing::Rig r({testing::knee_axis(1), testing::knee_axis(2)}, {f, {}});
  r.torque = [](std::size_t) { return 10.0; };
  ASSERT_LE(r.until([&] { return r.master->all_operational(); }, 500), 500);
  long during = 0;
  for (int k = 0; k < 1000; ++k) {
    g_counting = true;
    r.master->receive(r.t);
    for (std::size_t i = 0; i < 2; ++i) r.master->set_torque(i, 10.0);
    r.master->transmit(r.t);
    g_counting = false;
    for (auto& d : r.drives) d->poll(r.t);
    r.t += std::chrono::milliseconds(1);
  }
  during = g_allocations.load();
  EXPECT_EQ(r.master->status(0).fault, AxisFault::kEmergency);  // the fault happened in there
  EXPECT_EQ(during, 0);
}

TEST(MasterAllocations, NoneInAnSdoTimeoutNorInAReconfiguration) {
  DriveFaults f;
  f.sdo_silent_index = canopen::kTpdoMap;
  testing::Rig r({testing::knee_axis(1)}, {f});
  g_allocations = 0;
  for (int k = 0; k < 1000 && r.master->status(0).state != AxisState::kFault; ++k) {
    g_counting = true;
    r.master->receive(r.t);
    r.master->transmit(r.t);
    g_counting = false;
    for (auto& d : r.drives) d->poll(r.t);
    r.t += std::chrono::milliseconds(1);
  }
  EXPECT_EQ(r.master->status(0).fault, AxisFault::kSdoTimeout);
  EXPECT_EQ(g_allocations.load(), 0);
}

}  // namespace
}  // namespace exo::hil
