// sim/src/simulator_impl.hpp: the simulator's state (Simulator::Impl), shared by the files of its
// parts: simulator.cpp (construction, the world's stepping, pushes, ground reactions, the truth),
// actuators.cpp, cuffs.cpp and sensors.cpp.
#pragma once
#include <array>
#include <memory>
#include <random>
#include <vector>

#include "exo/common/actuator.hpp"
#include "exo/sim/human/human.hpp"
#include "exo/sim/joint_damper.hpp"
#include "exo/sim/models.hpp"
#include "exo/sim/multibody.hpp"
#include "exo/sim/simulator.hpp"
#include "exo/sim/world.hpp"

namespace exo::sim {

struct CuffDef {
  int human_link, exo_link;
  Eigen::Vector3d human_local, exo_local;
};

struct Simulator::Impl {
  World world;
  std::unique_ptr<MultiBody> human_body;
  std::unique_ptr<human::Human> human;
  std::unique_ptr<MultiBody> exo;
  std::array<int, kExoJoints> exo_joint{};
  std::vector<int> exo_passive;
  std::array<CuffDef, kCuffs> cuffs{};
  std::array<common::ActuatorModel, kExoJoints> actuator{};
  /// the actuators' Coulomb friction in the solver (SimParams::implicit_coulomb), else null
  std::array<JointDamper*, kExoJoints> coulomb{};
  std::array<double, kExoJoints> command{};
  std::array<bool, kExoJoints> measured{};
  std::vector<Push> pushes;
  std::mt19937_64 rng;
  std::normal_distribution<double> normal{0.0, 1.0};
  Eigen::Vector3d imu_local{-0.08, 0.0, 0.15};  // the IMU in the back module
  Eigen::Vector3d imu_velocity_prev = Eigen::Vector3d::Zero();
  double total_mass = 0.0;
  double omega = 3.3;  // of the truth's DCM: sqrt(g / the standing CoM height)
  // per-tick accumulators of the substeps
  std::array<double, 2> foot_force{};
  std::array<Eigen::Vector3d, 2> foot_force_vec{};
  std::array<Eigen::Vector2d, 2> foot_moment{};
  std::array<Wrench, kCuffs> cuff_sum{};
  std::array<double, kExoJoints> exo_torque_sum{};
  Eigen::Vector3d push_force = Eigen::Vector3d::Zero();
  double exo_work = 0.0;
  Anthropometry anthro{};
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // support centre at t = 0
  long tick = 0;

  /// CoM and CoM velocity of the person and the exo together (the person alone without one)
  [[nodiscard]] Eigen::Vector3d system_com() const {
    const MultiBody& h = *human_body;
    return exo ? Eigen::Vector3d((h.com() * h.total_mass() + exo->com() * exo->total_mass()) /
                                 total_mass)
               : h.com();
  }
  [[nodiscard]] Eigen::Vector3d system_com_velocity() const {
    const MultiBody& h = *human_body;
    return exo ? Eigen::Vector3d(
                     (h.com_velocity() * h.total_mass() + exo->com_velocity() * exo->total_mass()) /
                     total_mass)
               : h.com_velocity();
  }
  /// what the human senses now (undelayed): the CoM of what it carries, the last tick's loads
  [[nodiscard]] human::Senses senses() const {
    human::Senses s;
    s.com_m = system_com();
    s.com_velocity_mps = system_com_velocity();
    s.foot_load_n = foot_force;
    s.exo = static_cast<bool>(exo);
    for (int leg = 0; leg < 2; ++leg) s.thigh_cuff_force_n[leg] = cuff_sum[1 + 3 * leg].force_n;
    return s;
  }

  explicit Impl(const SimParams& p)
      : world(WorldParams{9.81, p.ground_friction, p.solver_iterations, true, p.friction_anchors}),
        rng(p.seed) {}

  // one physics substep of dt (of `substeps` per control tick), in this order:
  /// the pushes active at time t on the trunk, each at its own height above the hips
  /// (simulator.cpp)
  void apply_pushes(double t, int substeps);
  /// the actuators of the exo's joints and the damping of its passive ankles (actuators.cpp)
  void apply_actuators(const SimParams& p, double dt, int substeps);
  /// after the world's step: the Coulomb friction the solver applied (actuators.cpp)
  void after_actuators_step(int substeps);
  /// the cuffs: 6-D spring-dampers between the strapped frames (cuffs.cpp)
  void apply_cuffs(const SimParams& p, int substeps);
  /// after the world's step: the ground's reaction under the human's feet (simulator.cpp)
  void sum_ground_reactions(double dt, int substeps);

  /// the cuffs' frames at strap-on (cuffs.cpp)
  void strap_cuffs(const Anthropometry& a, const SimParams& p);
  /// the exoskeleton's sensors at the end of a control tick, and the exo's joints in the truth
  /// (sensors.cpp)
  void read_sensors(const SimParams& p, double dt_ctrl, double time_s, ExoSensors& sensors,
                    Truth& truth);
};

}  // namespace exo::sim
