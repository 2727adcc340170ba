#include "exo/controller/step_planner.hpp"

#include <algorithm>
#include <cmath>

#include "exo/controller/lipm.hpp"

namespace exo::controller {

SigmaBounds remaining_sigma_bounds(double omega, double t_nom, double t_min, double t_max, double t,
                                   double r_min) noexcept {
  SigmaBounds b;
  const double lo = std::max(t_min - t, r_min);
  const double hi = std::max(t_max - t, lo);
  b.nominal = std::exp(omega * std::max(t_nom - t, 0.0));
  b.min = std::exp(omega * std::max(lo, 0.0));
  b.max = std::exp(omega * std::max(hi, 0.0));
  b.overdue = t_max - t < lo;
  return b;
}

double step_duration_from_sigma(double omega, double sigma, double t) noexcept {
  return t + std::log(sigma) / omega;
}

Eigen::Vector2d dcm_direction(const Eigen::Vector2d& rel) noexcept {
  const double n = rel.norm();
  if (!(n > 1e-9)) return Eigen::Vector2d::UnitX();
  return rel / n;
}

Leg choose_swing_leg(const StepConfig& step, const Eigen::Vector2d& rel,
                     const std::array<double, kLegs>& force) noexcept {
  if (rel.y() > step.lateral_deadband_m) return Leg::kLeft;
  if (rel.y() < -step.lateral_deadband_m) return Leg::kRight;
  const double fl = force[static_cast<int>(Leg::kLeft)];
  const double fr = force[static_cast<int>(Leg::kRight)];
  if (fl < fr) return Leg::kLeft;
  if (fr < fl) return Leg::kRight;
  return step.preferred_leg;
}

StepQpProblem make_step_problem(const StepConfig& step, double omega,
                                const StepContext& ctx) noexcept {
  StepQpProblem p;
  const Eigen::Vector2d u = dcm_direction(ctx.dcm_m - ctx.support_centre_m);
  p.xi0 = ctx.dcm_m;
  p.cop0 = ctx.stance_centre_m;
  p.weights = step.weights;
  p.cop_nominal = ctx.swing_start_m + step.nominal_length_m * u;
  // to stop, the CoP lands beyond the DCM by a margin b along its motion (Hof's margin of
  // stability; in walking it is placed behind instead, to keep moving): gamma = xi_T - cop_T = -b u
  p.offset_nominal = -step.nominal_offset_m * u;
  const SigmaBounds s =
      remaining_sigma_bounds(omega, step.nominal_duration_s, step.duration_min_s,
                             step.duration_max_s, ctx.elapsed_s, step.min_remaining_s);
  p.sigma_nominal = s.nominal;
  p.sigma_min = s.min;
  p.sigma_max = s.max;
  // reach around the stance foot; the swing foot stays on its own side, or crosses over in front
  // of the stance foot when the DCM is beyond it (step.crossover)
  double side = side_sign(ctx.swing_leg);
  p.cop_min.x() = ctx.stance_centre_m.x() - step.max_backward_m;
  p.cop_max.x() = ctx.stance_centre_m.x() + step.max_forward_m;
  double min_width = step.min_width_m;
  if (step.crossover && side * (ctx.dcm_m.y() - ctx.stance_centre_m.y()) < 0.0) {
    side = -side;
    min_width = 0.0;
    p.cop_min.x() = std::max(p.cop_min.x(), ctx.stance_centre_m.x() + step.crossover_ahead_m);
    p.cop_max.x() = std::max(p.cop_max.x(), p.cop_min.x());
  }
  const double inner = ctx.stance_centre_m.y() + side * min_width;
  const double outer = ctx.stance_centre_m.y() + side * step.max_width_m;
  p.cop_min.y() = std::min(inner, outer);
  p.cop_max.y() = std::max(inner, outer);
  return p;
}

std::array<Eigen::Vector2d, kLegs> standing_foot_centres(const ControllerConfig& c) noexcept {
  const double half_width = c.legs.l0_m + c.legs.l1_m;
  return {Eigen::Vector2d(c.foot_centre_forward_m, half_width),
          Eigen::Vector2d(c.foot_centre_forward_m, -half_width)};
}

StandingPushPlan plan_standing_push(const ControllerConfig& config, const StepWeights& weights,
                                    const Eigen::Vector2d& push_velocity) noexcept {
  StandingPushPlan out;
  out.omega = lipm_omega(config.gravity_m_per_s2, config.com_height_m);
  StepConfig step = config.step;
  step.weights = weights;
  const auto feet = standing_foot_centres(config);
  const Eigen::Vector2d support = 0.5 * (feet[0] + feet[1]);
  // the push gives the CoM a velocity; the swing leg follows the DCM direction, and from lift-off
  // the controller's pendulum stands on the stance foot (eq. 2 with the CoM over it)
  out.context.support_centre_m = support;
  out.context.swing_leg =
      choose_swing_leg(step, dcm(support, push_velocity, out.omega) - support, {0.0, 0.0});
  out.context.swing_start_m = feet[static_cast<int>(out.context.swing_leg)];
  out.context.stance_centre_m = feet[static_cast<int>(other_leg(out.context.swing_leg))];
  out.context.dcm_m = dcm(out.context.stance_centre_m, push_velocity, out.omega);
  out.context.elapsed_s = 0.0;
  out.problem = make_step_problem(step, out.omega, out.context);
  StepQp qp;
  qp.solve(out.problem, out.solution);
  out.duration_s = step_duration_from_sigma(out.omega, out.solution.sigma, 0.0);
  return out;
}

}  // namespace exo::controller
