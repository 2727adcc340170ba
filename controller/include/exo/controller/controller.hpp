// controller/include/exo/controller/controller.hpp
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "exo/controller/attitude.hpp"
#include "exo/controller/balance_detector.hpp"
#include "exo/controller/com_estimator.hpp"
#include "exo/controller/config.hpp"
#include "exo/controller/impedance.hpp"
#include "exo/controller/leg_kinematics.hpp"
#include "exo/controller/step_planner.hpp"
#include "exo/controller/step_qp.hpp"
#include "exo/controller/swing_trajectory.hpp"
#include "exo/controller/types.hpp"

namespace exo::controller {

/// What the controller reads each tick. Body frame of the back-module IMU: x forward, y left, z up.
struct SensorFrame {
  std::uint64_t sequence = 0;
  double time_s = 0.0;
  Eigen::Vector3d accel_mps2 =
      Eigen::Vector3d(0.0, 0.0, 9.81);  ///< specific force (gravity reaction)
  Eigen::Vector3d gyro_radps = Eigen::Vector3d::Zero();
  JointArray q_rad{};
  JointArray qdot_radps{};
  JointArray tau_sensor_nm{};  ///< joint torque sensors (hip/knee flex/ext); others ignored
  JointArray motor_current_a{};
  std::array<double, kLegs> foot_force_n{};  ///< vertical load under each foot, N
};

enum class Mode : std::uint8_t {
  kCalibrating = 0,   ///< quiet standing: calibrating the balance detector, zero torque
  kZeroTorque = 1,    ///< transparent: stiffness 0, torque loop only
  kRecoveryStep = 2,  ///< assisting the recovery step of the swing leg
};

/// Why the last mode transition happened.
enum class Reason : std::uint8_t {
  kStartup = 0,
  kCalibrationDone = 1,
  kBalanceLoss = 2,
  kTouchdown = 3,
  kStepTimeout = 4,
  kInvalidSensor = 5,
  kNoLiftOff = 6,  ///< the swing foot still loaded when it should be in the air: the user stays
};

[[nodiscard]] const char* to_string(Mode mode) noexcept;
[[nodiscard]] const char* to_string(Reason reason) noexcept;

/// The current recovery step plan.
struct StepPlan {
  Leg swing_leg = Leg::kRight;
  Eigen::Vector2d cop_target_m = Eigen::Vector2d::Zero();  ///< cop_T (foot centre at touchdown)
  Eigen::Vector2d offset_m = Eigen::Vector2d::Zero();      ///< gamma_T
  double sigma = 1.0;
  double duration_s = 0.0;   ///< T from lift-off
  double elapsed_s = 0.0;    ///< t since lift-off
  double remaining_s = 0.0;  ///< T - t
  bool frozen = false;       ///< remaining time below min_remaining_s: no more re-planning
  bool overdue = false;      ///< the step has run past T_max: the plan says touch down now
  bool lifted = false;       ///< the swing foot has unloaded (below liftoff_force_n) since start
  bool waiting = false;      ///< armed, waiting for the person to lift a foot (start: lift_off)
  double waited_s = 0.0;     ///< how long it has waited
  QpStatus qp_status = QpStatus::kOptimal;
  ActiveSet active{};
  double equality_residual = 0.0;
};

/// Everything the controller knows after a tick; published as the controller status.
struct ControllerStatus {
  Mode mode = Mode::kCalibrating;
  Reason reason = Reason::kStartup;
  std::uint64_t transitions = 0;
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  Eigen::Vector2d com_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_velocity_mps = Eigen::Vector2d::Zero();
  Eigen::Vector2d dcm_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d support_centre_m = Eigen::Vector2d::Zero();
  std::array<Eigen::Vector2d, kLegs> foot_centre_m{};  ///< estimated foot centres, world
  DetectorState detector = DetectorState::kCalibrating;
  double balance_distance2 = 0.0;  ///< squared Mahalanobis distance of the DCM
  double balance_threshold = 0.0;
  /// the calibrated DCM sway relative to the support centre: mean and covariance (xx, xy, yy); the
  /// balance-loss ellipse is (x - mean)^T cov^-1 (x - mean) = balance_threshold
  Eigen::Vector2d balance_mean_m = Eigen::Vector2d::Zero();
  Eigen::Vector3d balance_covariance_m2 = Eigen::Vector3d::Zero();
  bool step_active = false;
  StepPlan plan;
  Eigen::Vector3d swing_foot_desired_m = Eigen::Vector3d::Zero();  ///< x, y world; z clearance
  JointArray q_desired_rad{};
  JointArray qdot_desired_radps{};
  IkStatus ik_status = IkStatus::kOk;
  ImpedanceStatus impedance_status = ImpedanceStatus::kOk;
  std::uint64_t invalid_sensor_frames = 0;
  std::uint64_t qp_invalid_solves = 0;
  std::uint64_t ik_clamped_ticks = 0;
};

enum class TickResult : std::uint8_t { kOk = 0, kInvalidSensor = 1 };

/// The ExoRecovery controller (paper Sec. II-III): IMU attitude -> CoM -> DCM -> balance-loss
/// detector -> step QP with shrinking remaining time -> swing spline -> IK -> impedance and
/// torque loop. Built once from a configuration; tick() allocates nothing and never throws.
/// After a touchdown and the re-arm delay, a DCM still outside the release threshold starts the
/// next recovery step at once (a second step, as people take when one is not enough).
class Controller {
 public:
  explicit Controller(const ControllerConfig& config);

  /// One control cycle (the period is 1 / config.rate_hz).
  [[nodiscard]] TickResult tick(const SensorFrame& sensors, JointCommand& command,
                                ControllerStatus& status) noexcept;

  /// Back to calibration (as after start-up).
  void reset() noexcept;

  [[nodiscard]] const ControllerConfig& config() const noexcept { return config_; }
  [[nodiscard]] double omega() const noexcept { return omega_; }

 private:
  void transition(Mode mode, Reason reason, ControllerStatus& status) noexcept;
  void start_step(const SensorFrame& sensors, ControllerStatus& status) noexcept;
  void wait_for_lift_off(const SensorFrame& sensors, ControllerStatus& status) noexcept;
  void update_step() noexcept;
  void end_step(Reason reason, ControllerStatus& status) noexcept;
  void fill_status(ImpedanceStatus impedance, ControllerStatus& status) const noexcept;
  [[nodiscard]] Eigen::Vector2d pendulum_base() const noexcept;
  /// the centre of both feet's CoP targets
  [[nodiscard]] Eigen::Vector2d feet_centre() const noexcept;
  void rebase_com() noexcept;
  void track_user_steps(const SensorFrame& s) noexcept;
  void update_anchor(const SensorFrame& s) noexcept;
  [[nodiscard]] Eigen::Vector2d pelvis_from_feet() const noexcept;
  [[nodiscard]] bool uses_legs() const noexcept {
    return config_.com_model != ComModel::kTrunkPendulum;
  }
  [[nodiscard]] bool uses_pendulum() const noexcept {
    return config_.com_model != ComModel::kLegKinematics;
  }
  /// the estimate the swing-leg choice and the step's plan use (the detector's with one model)
  [[nodiscard]] const ComEstimator& plan_com() const noexcept {
    return uses_legs() ? legs_com_ : com_;
  }

  ControllerConfig config_;
  double dt_ = 1e-3;
  double omega_ = 1.0;

  AttitudeFilter attitude_;
  ComEstimator com_;       ///< the trunk pendulum (trunk_pendulum, fused)
  ComEstimator legs_com_;  ///< the pelvis through the legs (leg_kinematics, fused)
  BalanceDetector detector_;
  StepQp qp_;
  SwingTrajectory swing_;

  Mode mode_ = Mode::kCalibrating;
  Reason reason_ = Reason::kStartup;
  std::uint64_t transitions_ = 0;
  std::uint64_t invalid_frames_ = 0;
  std::uint64_t qp_invalid_ = 0;
  std::uint64_t ik_clamped_ = 0;

  // feet (ankle points, world horizontal) and the calibration sums
  std::array<Eigen::Vector2d, kLegs> ankle_m_{};
  std::array<Eigen::Vector2d, kLegs> ankle_sum_m_{};
  int calibration_count_ = 0;
  Eigen::Vector2d support_centre_m_ = Eigen::Vector2d::Zero();
  std::array<Eigen::Vector3d, kLegs> fk_trunk_m_{};   // ankle in the trunk frame
  std::array<Eigen::Vector3d, kLegs> ankle_rel_m_{};  // ankle relative to the trunk, world axes
  Eigen::Matrix3d tilt_ = Eigen::Matrix3d::Identity();
  Eigen::Vector2d dcm_m_ = Eigen::Vector2d::Zero();  ///< the plan's DCM (plan_com)
  /// the foot the legs' estimate reaches the pelvis from, taken as fixed on the ground
  int anchor_ = 0;

  double hold_off_s_ = 0.0;
  bool step_active_ = false;
  std::array<bool, kLegs> user_lifted_{};  ///< a foot lifted outside a recovery step
  StepPlan plan_;
  Eigen::Vector2d swing_target_ankle_m_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d swing_start_ankle_m_ = Eigen::Vector2d::Zero();
  JointArray q_des_{};
  JointArray qdot_des_{};
  IkStatus ik_status_ = IkStatus::kOk;
  Eigen::Vector3d swing_desired_m_ = Eigen::Vector3d::Zero();
};

}  // namespace exo::controller
