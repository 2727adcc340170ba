// The virtual human's steps (HUMAN_MODEL.md T6) and its damping in the solver, on the whole
// simulated body. T6 also runs with the part it pins switched off and checks that it then fails.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "exo/sim/human/human.hpp"
#include "exo/sim/human/stepping.hpp"
#include "human_whole_body.hpp"

namespace exo::sim {
namespace {

using test::fell;
using test::push_at;
using test::run;
using test::Sample;
using test::shipped;

// T6: pushes of 200-700 N forward, sideways and backward: at most max_steps steps in a recovery,
// as many or more steps for a larger push that the person recovers from, and no step begun with
// the DCM inside the support shrunk by capture_margin_off_m.
struct StepCount {
  int steps = 0;
  int most_in_a_recovery = 0;
  double least_start_distance_m = 0.0;
  bool fell = false;
};

StepCount push_and_count(const SimParams& p, double force_n, double direction_deg) {
  Simulator sim(p);
  sim.add_push(push_at(2.0, force_n, direction_deg));
  const auto r = run(sim, 6.0);
  StepCount c;
  c.fell = fell(r, 6.0);
  c.steps = sim.human().stepping().total_steps();
  c.most_in_a_recovery = sim.human().stepping().most_steps_in_a_recovery();
  c.least_start_distance_m = sim.human().stepping().least_start_distance_m();
  return c;
}

std::string t6_check(const SimParams& p, int max_steps) {
  std::string why;
  for (double dir : {0.0, 90.0, 180.0}) {
    int last_recovered = 0;
    for (double f = 200.0; f <= 700.0; f += 100.0) {
      const StepCount c = push_and_count(p, f, dir);
      const std::string at = std::to_string(static_cast<int>(f)) + " N at " +
                             std::to_string(static_cast<int>(dir)) + " deg: ";
      if (c.most_in_a_recovery > max_steps)
        why += at + std::to_string(c.most_in_a_recovery) + " steps; ";
      if (c.steps > 0 && c.least_start_distance_m < 0.0) why += at + "a step inside P_off; ";
      if (!c.fell) {
        if (c.steps < last_recovered) why += at + "fewer steps than a smaller push; ";
        last_recovered = c.steps;
      }
    }
  }
  return why;
}

TEST(HumanT6, StepsGrowWithThePushUpToTheLimitAndNeverStartInsideTheSupport) {
  const std::string why = t6_check(shipped(), 4);
  EXPECT_TRUE(why.empty()) << why;
}

TEST(HumanT6, FailsWhenStepsStartInsideTheSupport) {
  // the hysteresis inverted: a step decided 5 cm inside the support, the recovery ending 3 cm in
  SimParams p = shipped();
  p.human.capture_margin_on_m = 0.05;
  const std::string why = t6_check(p, 4);
  EXPECT_NE(why.find("inside P_off"), std::string::npos) << why;
}

// The muscles' damping in the solver (physics.muscle_damping: implicit) is the explicit damping
// integrated at the step's end instead of its start: at 2 kHz the body does the same, to the
// spread of the numerics. A 300 N push forward and one to the side: both recover with the same
// steps, and the feet land and the CoM paths stay within 3 cm of the explicit ones. Measured
// (forward / sideways): implicit 1.9 / 0.4 cm from explicit at 8 kHz, explicit 2 kHz 0.3 / 0.2 cm;
// 50 solver iterations instead of 10 move explicit 2 kHz by 1.2 / 0.6 cm.
TEST(HumanDamping, ImplicitDoesWhatExplicitDoesAt2kHz) {
  struct Outcome {
    std::vector<Sample> r;
    int steps = 0;
  };
  auto pushed = [](bool implicit, double direction_deg) {
    SimParams p = shipped();
    p.physics_rate_hz = 2000.0;
    p.human.implicit_damping = implicit;
    Simulator sim(p);
    sim.add_push(push_at(1.0, 300.0, direction_deg));
    Outcome o;
    o.r = run(sim, 4.0);
    o.steps = sim.human().stepping().total_steps();
    return o;
  };
  for (double dir : {0.0, 90.0}) {
    const Outcome e = pushed(false, dir);
    const Outcome i = pushed(true, dir);
    ASSERT_FALSE(fell(e.r, 4.0)) << dir;
    ASSERT_FALSE(fell(i.r, 4.0)) << dir;
    EXPECT_GE(e.steps, 1) << dir;
    EXPECT_EQ(i.steps, e.steps) << dir;
    for (int f = 0; f < 2; ++f)
      EXPECT_LT((i.r.back().foot[f] - e.r.back().foot[f]).norm(), 0.03) << dir << " foot " << f;
    double apart = 0.0;
    for (std::size_t k = 0; k < std::min(i.r.size(), e.r.size()); ++k)
      apart = std::max(apart, (i.r[k].com - e.r[k].com).norm());
    EXPECT_LT(apart, 0.03) << dir;
    RecordProperty("com_apart_m_" + std::to_string(static_cast<int>(dir)), std::to_string(apart));
  }
}
}  // namespace
}  // namespace exo::sim
