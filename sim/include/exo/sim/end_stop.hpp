// sim/include/exo/sim/end_stop.hpp
#pragma once
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>

#include "exo/sim/joint_damper.hpp"

#include <cstdint>

namespace exo::sim {

/// How a body's URDF joint limits (end stops) are solved (BuildOptions::end_stops).
struct EndStopModel {
  /// false: hard, Bullet's joint limit (an inelastic stop, its overshoot taken back by 0.2 of it
  /// per step: a stop whose stiffness grows as 1 / dt^2). true: soft, a spring of this stiffness
  /// past the bound and a damper of this damping ratio on the joint's effective inertia of each
  /// step, solved implicitly: the same stop at any step
  bool soft = false;
  double stiffness_nm_per_rad = 10000.0;
  double damping_ratio = 1.0;
};

/// What an end stop counts: the steps in which its joint was past a bound (hard: at or past).
class EndStopCount {
 public:
  [[nodiscard]] std::int64_t engaged_steps() const noexcept { return engaged_; }

 protected:
  std::int64_t engaged_ = 0;
};

/// A hard URDF joint limit (Bullet's) solved in the island of the body's colliders: Bullet's own
/// names the joint's link's and its parent's, and skips the limit when neither has a collider
/// (body_island).
class HardEndStop final : public btMultiBodyJointLimitConstraint, public EndStopCount {
 public:
  HardEndStop(btMultiBody* body, int link, double lower, double upper)
      : btMultiBodyJointLimitConstraint(body, link, lower, upper) {}
  [[nodiscard]] int getIslandIdA() const override;
  [[nodiscard]] int getIslandIdB() const override;
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override;
};

/// A soft URDF joint limit: past a bound by e (rad), a torque k e - c w pushes the joint back
/// (never pulls; at most Bullet's cap of 100 N m s a step), w its velocity away from the stop,
/// solved implicitly over the step (e at the end of the step): P = dt (k (e - dt w) - c w) with
/// w the velocity at the step's end. c = 2 zeta sqrt(k m), m the joint's effective inertia
/// through the whole articulated body in this step. It acts from the step after the joint
/// crosses a bound (at most one step's travel past it without a force, as Bullet's own limit).
class SoftEndStop final : public OneJointConstraint, public EndStopCount {
 public:
  SoftEndStop(btMultiBody* body, int link, double lower, double upper, const EndStopModel& model);

  void finalizeMultiDof() override;
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override;

 private:
  double lower_;
  double upper_;
  double k_;  ///< N m / rad
  double zeta_;
};

}  // namespace exo::sim
