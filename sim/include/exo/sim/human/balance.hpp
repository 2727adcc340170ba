// sim/include/exo/sim/human/balance.hpp
#pragma once
#include <Eigen/Core>
#include <array>
#include <cmath>

#include "exo/sim/human/support.hpp"

namespace exo::sim::human {

/// The CNS's (delayed) view of the body: what the balance layer feeds back, world frame.
struct SensedBody {
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();  ///< human + exo
  Eigen::Vector3d com_velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d trunk_rpy_rad = Eigen::Vector3d::Zero();     ///< roll, pitch, yaw of the pelvis
  Eigen::Vector3d trunk_rate_radps = Eigen::Vector3d::Zero();  ///< its angular velocity, world
};

/// What the balance layer controls this tick: which feet are down, where, and how the CMP is
/// chosen.
struct BalanceTask {
  enum class Cmp : unsigned char {
    kStance,   ///< DCM feedback about dcm_ref in the stance frame (B2)
    kHoldDcm,  ///< CMP on the DCM (single support, preparing a step): the DCM held where it is
  };
  Cmp cmp = Cmp::kStance;
  std::array<bool, 2> support{true, true};    ///< left, right foot down
  std::array<Sole, 2> soles{};                ///< each shrunk by the sole margin already
  std::array<Eigen::Vector2d, 2> anchors{};   ///< the ends of the foot line (load/unload axis)
  std::array<double, 2> max_share{1.0, 1.0};  ///< caps on each foot's share of the load
  Eigen::Vector2d dcm_ref = Eigen::Vector2d::Zero();  ///< = the CoM reference c_ref
  bool hip_strategy_allowed = true;
  bool trunk_through_cop = true;  ///< false: the trunk moment is left to the caller (ablation)
  Eigen::Vector2d cmp_offset = Eigen::Vector2d::Zero();  ///< added to r_d (motor noise), m
  Eigen::Vector3d extra_trunk_moment_nm = Eigen::Vector3d::Zero();  ///< e.g. a swing hip's reaction
};

/// Gains of the balance layer, in the units of the body they act on (already scaled).
struct BalanceGains {
  double dcm_gain_across = 1.5;  ///< K_n: total DCM-to-CMP gain across the foot line
  double dcm_gain_along = 0.8;   ///< K_u: CNS gain along it
  /// the ankles' intrinsic (undelayed) stiffness and damping per ankle, N m/rad and N m s/rad:
  /// their share of K_n is left out of the CNS's (kappa_int of HUMAN_MODEL.md B2)
  double ankle_k_pd = 0.0, ankle_k_ie = 0.0, ankle_b_pd = 0.0, ankle_b_ie = 0.0;
  double ankle_height_m = 0.07;
  double trunk_kp_nm_per_rad = 150.0;
  double trunk_kd_nm_s_per_rad = 40.0;
  double trunk_yaw_scale = 0.1;       ///< heading kept by the hip rotators at this fraction
  double hip_strategy_max_nm = 60.0;  ///< deliberate trunk moment when the CoP saturates
  double hip_strategy_max_trunk_rad = 25.0 * M_PI / 180.0;
  double hip_strategy_max_s = 0.3;
};

/// One foot's ground wrench: a force at a CoP (on the ground) plus a free moment about z.
struct FootWrench {
  double share = 0.0;
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();
  Eigen::Vector3d cop_m = Eigen::Vector3d::Zero();
  double free_moment_nm = 0.0;
};

struct BalanceOutput {
  double omega = 3.3;                                       ///< sqrt(g / CoM height), 1/s
  Eigen::Vector2d dcm = Eigen::Vector2d::Zero();            ///< sensed DCM
  Eigen::Vector2d cmp_desired = Eigen::Vector2d::Zero();    ///< r_d
  Eigen::Vector2d cop_for_com = Eigen::Vector2d::Zero();    ///< p*: r_d held inside the support
  Eigen::Vector2d cmp_effective = Eigen::Vector2d::Zero();  ///< r_d after the hip strategy cap
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();      ///< the net CoP commanded (trunk included)
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();  ///< total ground force commanded
  Eigen::Vector3d trunk_moment_nm = Eigen::Vector3d::Zero();  ///< desired (PD + extra)
  bool hip_strategy = false;
  double kappa_intrinsic = 0.0;  ///< the ankles' undelayed CoP gain across the foot line
  std::array<FootWrench, 2> feet{};
};

/// The balance layer of HUMAN_MODEL.md B2 and B4: a CMP from DCM feedback in the stance frame,
/// kept inside the support (the rest through a capped hip strategy: CoM before trunk), a CoP that
/// also rights the trunk (p = r + e_z x T / F_z, so the CoM sees r whatever the trunk does), and
/// that wrench split over the feet that are down (distribute). Keeps the hip strategy's timer.
class Balance {
 public:
  explicit Balance(const BalanceGains& gains) : gains_(gains) {}
  [[nodiscard]] const BalanceGains& gains() const noexcept { return gains_; }

  /// One control tick of dt_s for a body of mass_kg (the load the legs carry).
  void update(const SensedBody& body, const BalanceTask& task, double mass_kg, double dt_s,
              BalanceOutput& out) noexcept;

 private:
  BalanceGains gains_;
  double saturated_s_ = 0.0;
};

}  // namespace exo::sim::human
