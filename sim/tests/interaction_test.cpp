// The human-exoskeleton coupling: the cuffs carry the exo's weight, the cuff wrenches are equal and
// opposite, and the simulator is deterministic.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "exo/common/actuator.hpp"
#include "exo/sim/models.hpp"
#include "exo/sim/simulator.hpp"

namespace exo::sim {
namespace {

TEST(Interaction, InZeroTorqueTheCuffsCarryTheExoWeight) {
  SimParams p;
  p.with_exo = true;
  Simulator sim(p);
  ExoCommand zero;
  ExoSensors s;
  Truth t;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  const int n = 1000;
  for (int k = 0; k < n; ++k) {
    sim.step(zero, s, t);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const auto& w : t.cuff_on_human) sum += w.force_n;
    mean += sum / n;
  }
  ASSERT_FALSE(t.fell);
  // the cuffs push down on the human by the exo's weight (the exo's feet do not touch the ground)
  const double weight = exo_total_mass() * 9.81;
  EXPECT_NEAR(mean.z(), -weight, 0.03 * weight);
  EXPECT_NEAR(mean.x(), 0.0, 0.05 * weight);
  EXPECT_NEAR(mean.y(), 0.0, 0.01 * weight);
  // and the ground carries human and exo together
  EXPECT_NEAR(s.foot_force_n[0] + s.foot_force_n[1], sim.total_mass_kg() * 9.81,
              0.03 * sim.total_mass_kg() * 9.81);
}

TEST(Interaction, ExoHipTorqueDrivesTheHumanThighThroughTheCuff) {
  for (const double tau : {15.0, -15.0}) {
    SimParams p;
    p.with_exo = true;
    Simulator sim(p);
    ExoCommand c;
    c.torque_nm[1] = tau;  // left hip flex/ext
    ExoSensors s;
    Truth t;
    double fx = 0.0;
    for (int k = 0; k < 200; ++k) {
      sim.step(c, s, t);
      if (k >= 100) fx += t.cuff_on_human[1].force_n.x() / 100;  // left thigh cuff
    }
    // a flexion torque swings the exo thigh forward and the cuff pulls the human thigh with it
    EXPECT_GT(fx * tau, 0.0) << "tau " << tau << " Fx " << fx;
    EXPECT_GT(std::abs(fx), 10.0) << "tau " << tau;
    EXPECT_NEAR(t.exo_torque_nm[1], tau, 1.0) << "motor torque less friction reaches the joint";
  }
}

// physics.actuator_coulomb: implicit makes the actuators' Coulomb friction a hard row of the
// solver (stick-slip): standing in zero torque, the exo's joints, dragged through the cuffs by
// the sway, then hold still where the explicit -coulomb tanh(v / 0.01) lets them creep; what the
// rows apply is reported as the joints' torque, within the friction's bound.
TEST(Interaction, TheActuatorsCoulombFrictionInTheSolverHoldsTheJointsStill) {
  std::array<double, 2> creep{};  // explicit, implicit: the joints' travel over one second
  for (const bool implicit : {false, true}) {
    SimParams p;
    p.implicit_coulomb = implicit;
    Simulator sim(p);
    ExoCommand zero;
    ExoSensors s;
    Truth t;
    std::array<double, kExoJoints> last{}, peak{};
    for (int k = 0; k < 2000; ++k) {
      sim.step(zero, s, t);
      for (int i = 0; i < kExoJoints; ++i) {
        if (k > 1000) creep[implicit] += std::abs(t.exo_q_rad[i] - last[i]);
        last[i] = t.exo_q_rad[i];
        if (k > 1000) peak[i] = std::max(peak[i], std::abs(t.exo_torque_nm[i]));
      }
    }
    ASSERT_FALSE(t.fell);
    for (int i = 0; i < kExoJoints; ++i) {
      const ActuatorParams& a = p.actuators[i % 3];
      EXPECT_LT(peak[i], a.coulomb_nm + 0.01) << "joint " << i << " implicit " << implicit;
      if (implicit) {
        EXPECT_GT(peak[i], 0.1) << "joint " << i << ": the row acts";
      }
    }
  }
  // measured 2026-12-25: 0.012 rad explicit, 0.00027 implicit (the six joints, 1 s)
  EXPECT_GT(creep[0], 3e-3) << "the explicit friction creeps";
  EXPECT_LT(creep[1], 0.1 * creep[0]) << "the row holds the joints";
}

TEST(Interaction, AMeasuredBenchTorqueIsAppliedAsItIs) {
  // bench HIL: the torque a real actuator measured replaces the simulated actuator at its joint:
  // applied at once and exactly (no current lag, no friction), while the other joints keep their
  // actuator model; with the Coulomb friction in the solver too (no row on the bench joint)
  for (const bool implicit : {false, true}) {
    SCOPED_TRACE(implicit ? "actuator_coulomb: implicit" : "actuator_coulomb: explicit");
    SimParams p;
    p.with_exo = true;
    p.implicit_coulomb = implicit;
    Simulator sim(p);
    ExoCommand c;
    c.torque_nm[5] = 7.25;  // right knee: a bench drive
    c.measured[5] = true;
    c.torque_nm[2] = 7.25;  // left knee: simulated
    ExoSensors s;
    Truth t;
    sim.step(c, s, t);
    EXPECT_DOUBLE_EQ(t.exo_torque_nm[5], 7.25);
    EXPECT_LT(t.exo_torque_nm[2], 7.0);  // the first tick of a 1 ms current lag
    for (int k = 0; k < 50; ++k) sim.step(c, s, t);
    EXPECT_DOUBLE_EQ(t.exo_torque_nm[5], 7.25);
    EXPECT_NEAR(s.tau_sensor_nm[5], 7.25, 0.25);  // its simulated torque sensor, with its noise
    EXPECT_NE(t.exo_torque_nm[2], 7.25);          // motor torque less friction
    EXPECT_NEAR(s.motor_current_a[5], 7.25 / p.actuators[2].torque_per_amp_nm_per_a, 1e-12);
  }
}

// The actuator without its Coulomb part (what the simulator applies when the solver has it) is
// the motor torque and the viscous friction only; with it, the tanh as well.
TEST(Interaction, TheActuatorLeavesItsCoulombFrictionToTheSolverWhenAsked) {
  const common::ActuatorLimits a;
  const double v = 0.05;
  common::ActuatorModel with, without;
  const double tau_with = with.step(a, 10.0, v, 1e-3);
  const double tau_without = without.step(a, 10.0, v, 1e-3, false);
  EXPECT_DOUBLE_EQ(with.driving_nm(), without.driving_nm());
  EXPECT_NEAR(tau_without, without.driving_nm() - a.viscous_nm_s_per_rad * v, 1e-12);
  EXPECT_NEAR(tau_with - tau_without, -a.coulomb_nm * std::tanh(v / 0.01), 1e-12);
}

TEST(Interaction, ModelsMatchTheirTables) {
  const Subject mean_subject;
  const Anthropometry a = anthropometry(mean_subject);
  EXPECT_NEAR(a.hat_mass + 2 * (a.thigh_mass + a.shank_mass + a.foot_mass), 67.7, 1e-9);
  EXPECT_NEAR(a.thigh_length, 0.245 * 1.68, 1e-12);
  EXPECT_NEAR(exo_total_mass(), 20.0, 0.5) << "paper: about 20 kg with batteries";
  EXPECT_THROW(validate(Subject{0.5, 60}), std::invalid_argument);
  EXPECT_THROW(validate(Subject{1.7, -3}), std::invalid_argument);
}

TEST(Interaction, SameSeedSameRunOtherSeedOtherNoise) {
  auto run = [](std::uint64_t seed) {
    SimParams p;
    p.seed = seed;
    Simulator sim(p);
    Push push;
    push.start_s = 0.2;
    push.force_n = 150;
    sim.add_push(push);
    ExoCommand c;
    c.torque_nm = {0.0, 2.0, -1.0, 0.0, 0.0, 0.0};
    ExoSensors s;
    Truth t;
    std::vector<double> out;
    for (int k = 0; k < 600; ++k) {
      sim.step(c, s, t);
      out.push_back(t.com_m.x());
      out.push_back(s.gyro_radps.y());
    }
    return out;
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

// The poses the views draw: every link of both bodies where the physics has it, the exo's
// segments strapped beside the person's, in the order of the URDFs.
TEST(Interaction, PosesPlaceEveryLinkOfBothBodies) {
  SimParams p;
  p.with_exo = true;
  Simulator sim(p);
  ExoCommand zero;
  ExoSensors s;
  Truth t;
  for (int k = 0; k < 100; ++k) sim.step(zero, s, t);
  BodyPoses poses;
  sim.poses(poses);
  EXPECT_EQ(poses.tick, s.tick);
  EXPECT_DOUBLE_EQ(poses.time_s, t.time_s);
  ASSERT_EQ(sim.human_links(), urdf_link_names(human_urdf(p.subject), "human"));
  ASSERT_EQ(sim.exo_links(), urdf_link_names(exo_urdf(p.subject), "exo"));
  ASSERT_EQ(poses.human.size(), 13u);
  ASSERT_EQ(poses.exo.size(), 13u);
  const auto at = [&](const std::vector<LinkPose>& body, const std::vector<std::string>& names,
                      const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    EXPECT_NE(it, names.end()) << name;
    return body[static_cast<std::size_t>(it - names.begin())];
  };
  const auto human = [&](const std::string& n) { return at(poses.human, sim.human_links(), n); };
  const auto exo = [&](const std::string& n) { return at(poses.exo, sim.exo_links(), n); };
  EXPECT_EQ(sim.human_links()[0], "pelvis");
  EXPECT_NEAR(human("pelvis").position_m.z(), t.pelvis_height_m, 1e-12);
  for (const auto* body : {&poses.human, &poses.exo})
    for (const LinkPose& l : *body) EXPECT_NEAR(l.orientation.norm(), 1.0, 1e-9);
  // standing: the feet on the ground, left and right of the pelvis, the knees between
  const Anthropometry a = anthropometry(p.subject);
  for (const std::string leg : {"left", "right"}) {
    const double y = leg == "left" ? 1.0 : -1.0;
    EXPECT_LT(human(leg + "_foot").position_m.z(), a.ankle_height + 0.02) << leg;
    EXPECT_GT(y * (human(leg + "_foot").position_m.y() - human("pelvis").position_m.y()), 0.05);
    const double knee_z = human(leg + "_shank").position_m.z();
    EXPECT_NEAR(knee_z, a.ankle_height + a.shank_length, 0.03) << leg;
    // the exo's knee joint beside the person's, its foot plate under the person's foot
    EXPECT_LT((exo("exo_" + leg + "_shank").position_m - human(leg + "_shank").position_m).norm(),
              0.03)
        << leg;
    EXPECT_LT((exo("exo_" + leg + "_foot").position_m - human(leg + "_foot").position_m).norm(),
              0.1)
        << leg;
  }
  // sized once: the next call allocates nothing
  const LinkPose* storage = poses.human.data();
  sim.step(zero, s, t);
  sim.poses(poses);
  EXPECT_EQ(poses.human.data(), storage);
  EXPECT_EQ(poses.tick, s.tick);
}

}  // namespace
}  // namespace exo::sim
