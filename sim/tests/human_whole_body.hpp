// Shared by the whole-body tests of the virtual human (human_test.cpp, human_stepping_test.cpp):
// the shipped physics, a recorded run and its fall, a push.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <vector>

#include "exo/sim/sim_config.hpp"
#include "exo/sim/simulator.hpp"

namespace exo::sim::test {

// models/sim.yaml, or the file EXO_SIM_CONFIG names: the same tests judge a variant of the physics
// (e.g. another step or the implicit damping; docs/benchmarks.md, "A 1 kHz step")
inline SimParams shipped() {
  SimParams p;
  load_sim_params(default_sim_config_path(), p);
  p.with_exo = false;
  return p;
}

/// A push of force_n along direction_deg (0 forward, 90 to the left) at the trunk for 0.1 s.
inline Push push_at(double start_s, double force_n, double direction_deg) {
  Push push;
  push.start_s = start_s;
  push.duration_s = 0.1;
  push.force_n = force_n;
  push.direction_deg = direction_deg;
  return push;
}

struct Sample {
  double t;
  Eigen::Vector2d com;
  double pelvis_pitch;
  std::array<double, 2> load;
  std::array<Eigen::Vector2d, 2> cop;   // per foot, world
  std::array<Eigen::Vector2d, 2> foot;  // sole centres, world
  int phase;
};

/// Runs a simulator for duration_s (zero exo torque), recording every tick.
inline std::vector<Sample> run(Simulator& sim, double duration_s,
                               const std::function<void(Simulator&, double)>& each = {}) {
  std::vector<Sample> out;
  ExoCommand none;
  ExoSensors sensors;
  Truth truth;
  const long ticks = std::lround(duration_s * sim.params().control_rate_hz);
  out.reserve(static_cast<std::size_t>(ticks));
  for (long k = 0; k < ticks; ++k) {
    if (each) each(sim, sim.time_s());
    sim.step(none, sensors, truth);
    Sample s;
    s.t = truth.time_s;
    s.com = truth.com_m.head<2>();
    s.pelvis_pitch = truth.pelvis_rpy_rad.y();
    s.load = truth.foot_force_n;
    for (int f = 0; f < 2; ++f) {
      s.cop[f] = truth.foot_cop_m[f] + truth.origin_m;
      s.foot[f] = truth.foot_centre_m[f] + truth.origin_m;
    }
    s.phase = truth.human_step_phase;
    out.push_back(s);
    if (truth.fell) break;
  }
  return out;
}

/// run() stops at a fall: a run that ended early fell.
inline bool fell(const std::vector<Sample>& r, double duration_s) {
  return r.back().t < duration_s - 1e-6;
}

}  // namespace exo::sim::test
