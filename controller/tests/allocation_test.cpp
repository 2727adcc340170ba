// Proves that the control path allocates nothing after start-up: malloc is interposed and counts
// every heap allocation of this process, and Eigen's EIGEN_RUNTIME_NO_MALLOC flag forbids Eigen
// allocations around each tick (exo_controller_alloc_test_asserts compiles the controller with
// assertions on, where an Eigen allocation then aborts as well).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>

#include "exo/controller/controller.hpp"
#include "exo/controller/step_qp.hpp"
#include "synthetic_body.hpp"

// Every heap allocation of the process goes through malloc (operator new, Eigen's aligned_malloc,
// the C library), so malloc itself is interposed and counted; the real work is glibc's.
// NOLINTBEGIN(bugprone-reserved-identifier): glibc's own entry points
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
}
// NOLINTEND(bugprone-reserved-identifier)

namespace {
std::atomic<long> g_allocations{0};
}

extern "C" {
void* malloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  *out = __libc_memalign(alignment, n);
  return *out ? 0 : 12;  // ENOMEM
}
}

namespace exo::controller {
namespace {

// Counts the allocations made by f with Eigen's allocation check on.
template <class F>
long allocations_in(F&& f) {
  const long before = g_allocations.load();
  Eigen::internal::set_is_malloc_allowed(false);
  f();
  Eigen::internal::set_is_malloc_allowed(true);
  return g_allocations.load() - before;
}

TEST(Allocation, TheCounterSeesAllocations) {
  // the guard itself works: a vector allocates through operator new, a dynamic Eigen matrix
  // through Eigen's aligned_malloc
  const long n = allocations_in([] {
    std::vector<int> v(100);
    v[0] = 1;
    ASSERT_EQ(v[0], 1);
  });
  EXPECT_GE(n, 1);
  const long e = g_allocations.load();
  Eigen::MatrixXd m = Eigen::MatrixXd::Identity(20, 20);
  EXPECT_GE(g_allocations.load() - e, 1);
  EXPECT_EQ(m(3, 3), 1.0);
}

TEST(Allocation, ControllerTickAllocatesNothingThroughAWholePushRecovery) {
  const ControllerConfig config =
      load_controller_config(std::string(EXO_MODELS_DIR) + "/controller.yaml");
  Controller controller(config);
  testing::SyntheticBody body(config);
  JointCommand command;
  ControllerStatus status;
  long allocations = 0;
  int recovery_ticks = 0;
  bool invalid_seen = false;
  for (int k = 0; k < 5000; ++k) {
    if (k == 2500) body.push({0.5, 0.1});
    SensorFrame& frame = body.step();
    if (status.mode == Mode::kRecoveryStep) {
      ++recovery_ticks;
      frame.foot_force_n[static_cast<int>(status.plan.swing_leg)] =
          recovery_ticks > 350 ? 300.0 : 0.0;
    }
    SensorFrame bad = frame;
    if (k == 4000) bad.gyro_radps.x() = std::numeric_limits<double>::quiet_NaN();
    allocations += allocations_in([&] {
      const TickResult r = controller.tick(k == 4000 ? bad : frame, command, status);
      invalid_seen = invalid_seen || r == TickResult::kInvalidSensor;
    });
  }
  EXPECT_EQ(allocations, 0);
  // the run went through every mode
  EXPECT_GT(recovery_ticks, 100);
  EXPECT_TRUE(invalid_seen);
  EXPECT_GE(status.transitions, 3u);
}

TEST(Allocation, QpSolveAllocatesNothingIncludingFallbacks) {
  StepQp qp;
  StepQpProblem p;
  p.xi0 = {0.2, 0.05};
  p.cop_nominal = {0.3, 0.1};
  p.cop_min = {-0.3, 0.0};
  p.cop_max = {0.4, 0.4};
  p.sigma_min = 2.0;
  p.sigma_max = 12.0;
  p.sigma_nominal = 4.0;
  StepQpSolution s;
  const long n = allocations_in([&] {
    for (int i = 0; i < 1000; ++i) {
      p.xi0.x() += 1e-4;
      qp.solve(p, s);
    }
    StepQpProblem bad = p;
    bad.weights.cop = -1.0;
    qp.solve(bad, s);
  });
  EXPECT_EQ(n, 0);
  EXPECT_EQ(s.status, QpStatus::kInvalidKeptLast);
}

}  // namespace
}  // namespace exo::controller

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
