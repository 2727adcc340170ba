// sim/include/exo/sim/simulator.hpp
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "exo/common/actuator.hpp"
#include "exo/sim/human/params.hpp"
#include "exo/sim/models.hpp"
#include "exo/sim/multibody.hpp"
#include "exo/sim/world.hpp"

namespace exo::sim {
namespace human {
class Human;
}

inline constexpr int kExoJoints = 6;  ///< left hip abd/add, hip flex/ext, knee, then right
inline constexpr int kHumanJoints =
    12;  ///< per leg: hip abd/add, flex/ext, rotation, knee, ankle pd, ankle ie
inline constexpr int kCuffs = 7;  ///< trunk, then per leg thigh, shank, foot (left, right)

extern const std::array<const char*, kExoJoints> kExoJointNames;
extern const std::array<const char*, kHumanJoints> kHumanJointNames;
extern const std::array<const char*, kCuffs> kCuffNames;

/// The virtual human's parameters and stance (exo::sim::human, HUMAN_MODEL.md).
using human::default_muscles;
using human::HumanParams;
using human::MuscleJoint;
using human::Stance;

struct CuffParams {
  double k_translation_n_per_m = 10000.0;
  double d_translation_n_s_per_m = 100.0;
  double k_rotation_nm_per_rad = 50.0;
  double d_rotation_nm_s_per_rad = 1.0;
  Eigen::Vector3d misalignment_m = Eigen::Vector3d::Zero();  ///< exo frame offset at strap-on
};

/// Defaults per cuff (trunk, then thigh, shank, foot per leg). Limb cuffs from HUMAN_MODEL.md
/// (soft tissue + strap: 5-20 kN/m, 10-100 Nm/rad, ~0.6 of critical damping for the exo segment);
/// the trunk harness (hip belt and shoulder straps) carries the 12.6 kg back module hung behind the
/// pelvis, so it is stiffer in rotation: 800 Nm/rad holds its 15 Nm of gravity moment to 1 degree.
inline std::array<CuffParams, kCuffs> default_cuffs() {
  const CuffParams trunk{20000.0, 400.0, 800.0, 15.0, Eigen::Vector3d::Zero()};
  const CuffParams limb{10000.0, 100.0, 50.0, 1.0, Eigen::Vector3d::Zero()};
  const CuffParams foot{15000.0, 100.0, 50.0, 1.0, Eigen::Vector3d::Zero()};
  return {trunk, limb, limb, foot, limb, limb, foot};
}

/// An actuator at the joint: the limits and friction of exo::common::ActuatorModel, and its
/// sensors.
struct ActuatorParams : common::ActuatorLimits {
  double torque_per_amp_nm_per_a = 5.05;
  double torque_sensor_noise_nm = 0.05;
  double reflected_inertia_kg_m2 = 0.0;  ///< rotor inertia x (motor turns per joint turn)^2
};

struct SensorParams {
  double accel_noise_mps2 = 0.05;
  Eigen::Vector3d accel_bias_mps2{0.02, -0.03, 0.05};
  double gyro_noise_radps = 0.005;
  Eigen::Vector3d gyro_bias_radps{0.005, -0.004, 0.002};
  double encoder_counts_per_rev = 1048576.0;  ///< 2^20 per joint revolution
  double velocity_noise_radps = 0.002;
};

/// A push on the trunk.
enum class PushProfile : std::uint8_t { kStep, kRamp, kHalfSine };
struct Push {
  double start_s = 1.0;
  double duration_s = 0.1;
  double force_n = 100.0;      ///< peak
  double direction_deg = 0.0;  ///< 0 = forward (+x), 90 = to the left (+y)
  double height_m = 0.3;       ///< point of application above the hip joint centres, on the trunk
  /// a pure moment on the trunk as well (peak, N m): it tilts the trunk toward direction_deg
  /// (about the horizontal axis e_z x direction), with the force's profile
  double torque_nm = 0.0;
  PushProfile profile = PushProfile::kHalfSine;
  /// the profile's value at t_s: 0 outside the push, 1 at its peak
  [[nodiscard]] double profile_at(double t_s) const noexcept;
  [[nodiscard]] double magnitude(double t_s) const noexcept;  ///< force, N
};

struct SimParams {
  Subject subject;
  bool with_exo = true;
  double physics_rate_hz = 2000.0;
  double control_rate_hz = 1000.0;
  double ground_friction = 0.9;
  int solver_iterations = 10;
  bool friction_anchors = true;  ///< static friction holds planted feet (WorldParams)
  /// the actuators' Coulomb friction as a hard row of Bullet's solver, +-coulomb_nm toward rest
  /// (stick-slip, at any step); false: explicit, -coulomb_nm tanh(v / 0.01 rad/s) per substep
  bool implicit_coulomb = false;
  /// how the exo's URDF end stops are solved: hard (Bullet's joint limit) or a soft implicit
  /// spring and damper (EndStopModel)
  EndStopModel exo_end_stops;
  HumanParams human;
  Stance stance;  ///< where the feet stand at t = 0
  std::array<CuffParams, kCuffs> cuffs = default_cuffs();
  std::array<ActuatorParams, 3> actuators{};  ///< hip abd/add, hip flex/ext, knee flex/ext
  SensorParams sensors;
  std::uint64_t seed = 1;
  double fall_height_fraction =
      0.7;  ///< fell when the pelvis is below this fraction of its standing height
  /// the start pose is simulated this long before t = 0 (zero exo torque, no push), so that the
  /// run starts from the loaded standing equilibrium rather than from the unloaded geometry
  double settle_s = 3.0;
};

/// What the exoskeleton's own sensors read at one control tick (like a real exo).
struct ExoSensors {
  std::uint64_t tick = 0;
  double time_s = 0.0;
  Eigen::Vector3d accel_mps2 =
      Eigen::Vector3d::Zero();  ///< back-module IMU, body frame, specific force
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();
  std::array<double, kExoJoints> q_rad{};
  std::array<double, kExoJoints> qdot_radps{};
  std::array<double, kExoJoints>
      tau_sensor_nm{};  ///< torque sensors (flex/ext); current-derived on abd/add
  std::array<double, kExoJoints> motor_current_a{};
  std::array<double, 2> foot_force_n{};         ///< vertical load under each foot
  std::array<Eigen::Vector2d, 2> foot_cop_m{};  ///< CoP under each foot, world
};

/// Joint-level torque setpoints for the 6 actuators.
struct ExoCommand {
  std::array<double, kExoJoints> torque_nm{};
  /// bench joints (HIL): torque_nm is the torque a real actuator measured at its output, applied
  /// as it is, in place of the simulated actuator (whose model, friction included, is bypassed)
  std::array<bool, kExoJoints> measured{};
};

struct Wrench {
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_nm = Eigen::Vector3d::Zero();
};

/// Ground truth at one control tick.
struct Truth {
  double time_s = 0.0;
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();  ///< human + exo
  Eigen::Vector3d com_velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector2d dcm_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d cop_m = Eigen::Vector2d::Zero();
  std::array<double, kHumanJoints> human_q_rad{};
  std::array<double, kHumanJoints> muscle_torque_nm{};
  std::array<Wrench, kCuffs> cuff_on_human{};      ///< world frame, at the cuff point
  std::array<double, kExoJoints> exo_torque_nm{};  ///< applied at the joints (motor - friction)
  std::array<double, kExoJoints> exo_q_rad{};
  std::array<double, kExoJoints> exo_qdot_radps{};
  Eigen::Vector3d push_force_n = Eigen::Vector3d::Zero();
  double pelvis_height_m = 0.0;
  Eigen::Vector3d pelvis_rpy_rad = Eigen::Vector3d::Zero();  ///< roll (x), pitch (y), yaw (z)
  std::array<bool, 2> foot_contact{};
  /// foot centres (CoP targets), horizontal, relative to the support centre at t = 0 (the frame
  /// of the controller's plans: x forward, y left)
  std::array<Eigen::Vector2d, 2> foot_centre_m{};
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();  ///< that support centre at t = 0, world
  double exo_positive_work_j =
      0.0;  ///< cumulative sum over joints of max(0, motor torque x speed) dt
  /// vertical ground force under each human foot, N, and its CoP (frame of foot_centre_m)
  std::array<double, 2> foot_force_n{};
  std::array<Eigen::Vector2d, 2> foot_cop_m{};
  /// the virtual human's balance: its CoM reference (frame of foot_centre_m)
  Eigen::Vector2d human_com_ref_m = Eigen::Vector2d::Zero();
  /// the virtual human's stepping: phase (0 standing, 1 preparing, 2 swinging, 3 accepting the
  /// load), swing leg (0 left, 1 right, -1 none) and the foot-centre target (frame of
  /// foot_centre_m)
  int human_step_phase = 0;
  int human_swing_leg = -1;
  Eigen::Vector2d human_step_target_m = Eigen::Vector2d::Zero();
  bool fell = false;
  bool diverged = false;  ///< the state is no longer finite or left the scene: the run is invalid
};

/// One link's pose, world: the origin and orientation of its URDF frame.
struct LinkPose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

/// Every link of the human and of the exoskeleton at one tick, for viewing (the run's poses.csv,
/// the sim/poses topic), in the order of Simulator::human_links() and exo_links().
struct BodyPoses {
  std::uint64_t tick = 0;  ///< the control tick (1, 2, ...), as ExoSensors::tick
  double time_s = 0.0;
  std::vector<LinkPose> human;
  std::vector<LinkPose> exo;  ///< empty without an exoskeleton
};

/// The physics of a person wearing the exoskeleton: two Bullet multibodies coupled by cuffs, the
/// virtual human's muscles and balance layer, the exo's actuators and sensors, pushes.
/// Deterministic for a given SimParams (every noise source is seeded from params.seed).
class Simulator {
 public:
  explicit Simulator(const SimParams& params);
  ~Simulator();

  /// Pushes one run can hold (room reserved at construction, so adding one allocates nothing).
  static constexpr std::size_t kMaxPushes = 256;
  /// Adds a push (start_s on the simulation clock); false, and nothing added, once kMaxPushes are
  /// held.
  bool add_push(const Push& push);

  /// One control tick (1 / control_rate_hz): applies the command through the actuators for
  /// every physics substep, then reads the sensors and the truth.
  void step(const ExoCommand& command, ExoSensors& sensors, Truth& truth);

  [[nodiscard]] double time_s() const noexcept { return time_s_; }
  [[nodiscard]] const SimParams& params() const noexcept { return params_; }
  [[nodiscard]] double total_mass_kg() const;
  [[nodiscard]] double standing_pelvis_height_m() const noexcept { return stand_pelvis_z_; }
  /// The virtual human (for tests and read-outs).
  [[nodiscard]] human::Human& human();
  [[nodiscard]] const human::Human& human() const;
  /// The links of the human's and of the exoskeleton's URDF (exo: empty without one), the root
  /// first, then depth-first: the order of poses().
  [[nodiscard]] const std::vector<std::string>& human_links() const;
  [[nodiscard]] const std::vector<std::string>& exo_links() const;
  /// Every link's pose now. Sizes out's vectors on the first call; allocates nothing once sized.
  void poses(BodyPoses& out) const;

  /// The ground's wrench on a human foot over the last tick, world: force, and the point where it
  /// acts (CoP, on the ground).
  void foot_ground_wrench(int foot, Eigen::Vector3d& force_n, Eigen::Vector3d& cop_m) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  SimParams params_;
  double time_s_ = 0.0;
  double stand_pelvis_z_ = 0.0;
};

}  // namespace exo::sim
