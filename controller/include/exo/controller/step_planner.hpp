// controller/include/exo/controller/step_planner.hpp
#pragma once
#include <Eigen/Core>

#include "exo/controller/config.hpp"
#include "exo/controller/step_qp.hpp"
#include "exo/controller/types.hpp"

namespace exo::controller {

/// Nominal value and bounds of sigma = e^{omega (T - t)} at time t since lift-off:
/// nominal e^{omega max(T_nom - t, 0)}, bounds e^{omega max(T_min - t, r)} .. e^{omega max(T_max -
/// t, r)} with r = min_remaining_s (0 = off). Past T_max the upper bound meets the lower one (the
/// step is due now) instead of inverting.
struct SigmaBounds {
  double nominal = 1.0;
  double min = 1.0;
  double max = 1.0;
  bool overdue = false;  ///< t + min_remaining > T_max: the bounds met, the step is due now
};

[[nodiscard]] SigmaBounds remaining_sigma_bounds(double omega, double nominal_duration_s,
                                                 double duration_min_s, double duration_max_s,
                                                 double elapsed_s, double min_remaining_s) noexcept;

/// Step duration from lift-off, T = t + ln(sigma) / omega, s.
[[nodiscard]] double step_duration_from_sigma(double omega, double sigma,
                                              double elapsed_s) noexcept;

/// Where the planner stands: world horizontal positions, m.
struct StepContext {
  Eigen::Vector2d dcm_m = Eigen::Vector2d::Zero();  ///< xi0
  Eigen::Vector2d support_centre_m =
      Eigen::Vector2d::Zero();  ///< centre of the stance before the step
  Eigen::Vector2d stance_centre_m = Eigen::Vector2d::Zero();  ///< stance foot centre = cop0
  Eigen::Vector2d swing_start_m = Eigen::Vector2d::Zero();    ///< swing foot centre at lift-off
  Leg swing_leg = Leg::kRight;
  double elapsed_s = 0.0;  ///< time since lift-off
};

/// Unit direction of the DCM deviation from the support centre (forward if it is negligible).
[[nodiscard]] Eigen::Vector2d dcm_direction(const Eigen::Vector2d& dcm_rel_m) noexcept;

/// Swing leg from the DCM direction: the leg on the side the DCM moves to; inside the lateral
/// deadband, the less loaded leg; when both are equally loaded, the preferred leg.
[[nodiscard]] Leg choose_swing_leg(const StepConfig& step, const Eigen::Vector2d& dcm_rel_m,
                                   const std::array<double, kLegs>& foot_force_n) noexcept;

/// The QP of Sec. II-C for this context: nominal step of nominal_length along the DCM direction
/// from the swing foot, nominal DCM offset against that direction, sigma from the remaining time,
/// CoP bounds from the leg's reach around the stance foot (no cross-over).
[[nodiscard]] StepQpProblem make_step_problem(const StepConfig& step, double omega,
                                              const StepContext& context) noexcept;

/// Feet of a subject standing in the default posture: foot centres relative to the support
/// centre, left first.
[[nodiscard]] std::array<Eigen::Vector2d, kLegs> standing_foot_centres(
    const ControllerConfig& config) noexcept;

/// The quick look of exo_plan: a subject standing still is pushed to a CoM velocity; at lift-off,
/// as in the controller, the CoM pendulum stands on the stance foot. Returns the context and the
/// planned step.
struct StandingPushPlan {
  StepContext context;
  StepQpProblem problem;
  StepQpSolution solution;
  double omega = 0.0;
  double duration_s = 0.0;
};

[[nodiscard]] StandingPushPlan plan_standing_push(
    const ControllerConfig& config, const StepWeights& weights,
    const Eigen::Vector2d& push_velocity_mps) noexcept;

}  // namespace exo::controller
