// Benchmarks of the controller's hot path: the step QP (warm and cold) and the whole tick.
// Google Benchmark measures the mean time per call; every call is also timed on its own with the
// time-stamp counter, and the per-call median and 99th percentile are reported as counters
// (p50_ns, p99_ns, including the timer's own overhead, reported as timer_ns) and summarised
// against the targets of issue 2 at the end.
#include <benchmark/benchmark.h>
#include <x86intrin.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "../../controller/tests/synthetic_body.hpp"
#include "exo/controller/controller.hpp"
#include "exo/controller/lipm.hpp"
#include "exo/controller/step_planner.hpp"
#include "exo/controller/step_qp.hpp"

namespace {

using namespace exo::controller;

double ns_per_tsc_tick() {
  static const double value = [] {
    const auto t0 = std::chrono::steady_clock::now();
    const unsigned long long c0 = __rdtsc();
    while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(100)) {
    }
    const unsigned long long c1 = __rdtsc();
    const double ns =
        std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
    return ns / static_cast<double>(c1 - c0);
  }();
  return value;
}

inline unsigned long long stamp() {
  _mm_lfence();
  const unsigned long long t = __rdtsc();
  _mm_lfence();
  return t;
}

// Per-call durations, preallocated.
class Samples {
 public:
  Samples() { ticks_.resize(1 << 21); }
  void clear() { n_ = 0; }
  void add(unsigned long long t) {
    if (n_ < ticks_.size()) ticks_[n_++] = t;
  }
  double percentile_ns(double q) {
    if (n_ == 0) return 0.0;
    const std::size_t k = std::min(n_ - 1, static_cast<std::size_t>(q * static_cast<double>(n_)));
    std::nth_element(ticks_.begin(), ticks_.begin() + static_cast<long>(k),
                     ticks_.begin() + static_cast<long>(n_));
    return static_cast<double>(ticks_[k]) * ns_per_tsc_tick();
  }

 private:
  std::vector<unsigned long long> ticks_;
  std::size_t n_ = 0;
};

struct Figures {
  double p50 = 0, p99 = 0, mean = 0;
};
std::map<std::string, Figures>& results() {
  static std::map<std::string, Figures> r;
  return r;
}

double timer_overhead_ns() {
  static const double value = [] {
    Samples s;
    for (int i = 0; i < 100000; ++i) {
      const auto a = stamp();
      const auto b = stamp();
      s.add(b - a);
    }
    return s.percentile_ns(0.5);
  }();
  return value;
}

void report(benchmark::State& state, Samples& s, const std::string& name) {
  Figures f;
  f.p50 = s.percentile_ns(0.50);
  f.p99 = s.percentile_ns(0.99);
  state.counters["p50_ns"] = f.p50;
  state.counters["p99_ns"] = f.p99;
  state.counters["timer_ns"] = timer_overhead_ns();
  results()[name] = f;
}

ControllerConfig config() {
  static const ControllerConfig c =
      load_controller_config(std::string(EXO_MODELS_DIR) + "/controller.yaml");
  return c;
}

// The QP sequence of one recovery step: a forward push, the DCM running away as the LIPM with the
// CoP on the stance foot, the problem re-built every 1 ms with the remaining time.
std::vector<StepQpProblem> step_sequence() {
  const ControllerConfig c = config();
  const double omega = lipm_omega(c.gravity_m_per_s2, c.com_height_m);
  const auto plan = plan_standing_push(c, c.step.weights, {0.5, 0.05});
  StepContext ctx = plan.context;
  LipmState lipm;
  lipm.com_m = ctx.support_centre_m;
  lipm.dcm_m = ctx.dcm_m;
  std::vector<StepQpProblem> out;
  for (int k = 0; k < 350; ++k) {
    ctx.elapsed_s = k * 1e-3;
    ctx.dcm_m = lipm.dcm_m;
    out.push_back(make_step_problem(c.step, omega, ctx));
    lipm = lipm_propagate(lipm, ctx.stance_centre_m, omega, 1e-3);
  }
  return out;
}

std::vector<StepQpProblem> random_sequence() {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const ControllerConfig c = config();
  const double omega = lipm_omega(c.gravity_m_per_s2, c.com_height_m);
  std::vector<StepQpProblem> out;
  for (int k = 0; k < 4096; ++k) {
    const Eigen::Vector2d v(0.8 * u(rng), 0.6 * u(rng));
    auto plan = plan_standing_push(c, c.step.weights, v);
    plan.context.elapsed_s = 0.15 * (u(rng) + 1.0);
    out.push_back(make_step_problem(c.step, omega, plan.context));
  }
  return out;
}

void BM_QpSolveWarm(benchmark::State& state) {
  const auto problems = step_sequence();
  StepQp qp;
  StepQpSolution s;
  Samples samples;
  std::size_t i = 0;
  long hits = 0, n = 0;
  for (auto _ : state) {
    const auto t0 = stamp();
    qp.solve(problems[i], s);
    const auto t1 = stamp();
    samples.add(t1 - t0);
    benchmark::DoNotOptimize(s);
    hits += s.warm_start_hit;
    ++n;
    if (++i == problems.size()) i = 0;
  }
  state.counters["warm_hit_rate"] = static_cast<double>(hits) / static_cast<double>(n);
  report(state, samples, "qp_warm");
}
BENCHMARK(BM_QpSolveWarm);

void BM_QpSolveCold(benchmark::State& state) {
  const auto problems = random_sequence();
  StepQp qp;
  StepQpSolution s;
  Samples samples;
  std::size_t i = 0;
  for (auto _ : state) {
    qp.reset();
    const auto t0 = stamp();
    qp.solve(problems[i], s);
    const auto t1 = stamp();
    samples.add(t1 - t0);
    benchmark::DoNotOptimize(s);
    if (++i == problems.size()) i = 0;
  }
  report(state, samples, "qp_cold");
}
BENCHMARK(BM_QpSolveCold);

// Sensor frames of a whole push recovery, recorded once from the synthetic body.
struct Recording {
  std::vector<SensorFrame> frames;
  std::size_t step_begin = 0;
  std::size_t step_end = 0;
};

const Recording& recording() {
  static const Recording r = [] {
    Recording out;
    const ControllerConfig c = config();
    Controller controller(c);
    exo::controller::testing::SyntheticBody body(c);
    JointCommand cmd;
    ControllerStatus st;
    int step_ticks = 0;
    for (int k = 0; k < 4000; ++k) {
      if (k == 2500) body.push({0.5, 0.05});
      SensorFrame& f = body.step();
      if (st.mode == Mode::kRecoveryStep) {
        ++step_ticks;
        f.foot_force_n[static_cast<int>(st.plan.swing_leg)] = step_ticks > 400 ? 300.0 : 0.0;
      }
      out.frames.push_back(f);
      (void)controller.tick(f, cmd, st);
      if (st.mode == Mode::kRecoveryStep && out.step_begin == 0) out.step_begin = out.frames.size();
      if (st.mode != Mode::kRecoveryStep && out.step_begin != 0 && out.step_end == 0) {
        out.step_end = out.frames.size();
      }
    }
    return out;
  }();
  return r;
}

// Replays [begin, end) of the recording from a controller snapshot taken at begin.
void tick_benchmark(benchmark::State& state, bool during_step, const char* name) {
  const Recording& rec = recording();
  const ControllerConfig c = config();
  Controller warmup(c);
  JointCommand cmd;
  ControllerStatus st;
  const std::size_t begin = during_step ? rec.step_begin : 2100;
  const std::size_t end = during_step ? rec.step_end : 2500;
  for (std::size_t k = 0; k < begin; ++k) (void)warmup.tick(rec.frames[k], cmd, st);
  Controller controller = warmup;
  Samples samples;
  std::size_t i = begin;
  long in_step = 0, n = 0;
  for (auto _ : state) {
    const auto t0 = stamp();
    const TickResult r = controller.tick(rec.frames[i], cmd, st);
    const auto t1 = stamp();
    samples.add(t1 - t0);
    benchmark::DoNotOptimize(r);
    benchmark::DoNotOptimize(cmd);
    in_step += st.mode == Mode::kRecoveryStep;
    ++n;
    if (++i == end) {
      state.PauseTiming();
      controller = warmup;
      i = begin;
      state.ResumeTiming();
    }
  }
  state.counters["recovery_fraction"] = static_cast<double>(in_step) / static_cast<double>(n);
  report(state, samples, name);
}

void BM_ControllerTickRecoveryStep(benchmark::State& state) {
  tick_benchmark(state, true, "tick_step");
}
BENCHMARK(BM_ControllerTickRecoveryStep);

void BM_ControllerTickZeroTorque(benchmark::State& state) {
  tick_benchmark(state, false, "tick_zero_torque");
}
BENCHMARK(BM_ControllerTickZeroTorque);

void summary() {
  struct Target {
    const char* key;
    const char* label;
    double p50, p99;
  };
  const Target targets[] = {{"qp_warm", "QP solve, warm", 100, 250},
                            {"qp_cold", "QP solve, cold", 100, 250},
                            {"tick_step", "controller tick, recovery step", 5000, 15000},
                            {"tick_zero_torque", "controller tick, zero torque", 5000, 15000}};
  std::printf("\nper-call latency (TSC, %.2f ns per tick, timer overhead %.1f ns included)\n",
              ns_per_tsc_tick(), timer_overhead_ns());
  std::printf("%-34s %10s %10s %12s %12s  %s\n", "", "p50 ns", "p99 ns", "target p50", "target p99",
              "verdict");
  bool all = true;
  for (const auto& t : targets) {
    const auto it = results().find(t.key);
    if (it == results().end()) continue;
    const bool ok = it->second.p50 <= t.p50 && it->second.p99 <= t.p99;
    all = all && ok;
    std::printf("%-34s %10.1f %10.1f %12.0f %12.0f  %s\n", t.label, it->second.p50, it->second.p99,
                t.p50, t.p99, ok ? "ok" : "MISSED");
  }
  std::printf("%s\n", all ? "all targets met" : "some targets missed");
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  summary();
  return 0;
}
