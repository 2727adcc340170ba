// sim/include/exo/sim/joint_damper.hpp
#pragma once
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>

namespace exo::sim {

/// The island of a multibody's colliders (the base's, else the first link's; -1 without any).
/// Bullet solves a constraint in the island its getIslandIdA / B name and skips one of island -1;
/// its own joint limit names the island of the joint's link and of its parent, so a limit on a
/// link without a collider of its own is skipped. The rows of this project name the body's.
int body_island(const btMultiBody& body) noexcept;

/// One solver row on one revolute joint of one body (the other side is Bullet's fixed solver
/// body), written here rather than by fillMultiBodyConstraint, which would also solve for a
/// second body (the same one, with a zero Jacobian: one more articulated-body solve per row and
/// step). open_joint_row appends it with the owner's Jacobian row `jac_row` (sign s on the joint)
/// and returns the joint's mobility (its inverse effective inertia through the whole articulated
/// body, 1 / (kg m^2)) and its velocity w* = s qdot after this step's forces, before the
/// constraints; close_joint_row then sets what it solves. The row lives in `rows`: close it
/// before the next row is opened (a new row may move the array).
struct JointRow {
  btMultiBodySolverConstraint* row = nullptr;
  double mobility = 0.0;        ///< 1 / (kg m^2)
  double velocity_rad_s = 0.0;  ///< s qdot after this step's forces
};
JointRow open_joint_row(btMultiBodyConstraint& owner, int jac_row, btMultiBody& body, int link,
                        double sign, btMultiBodyConstraintArray& rows,
                        btMultiBodyJacobianData& data);
/// The row solves w = w_ref - compliance P for the impulse P (N m s) within [lower, upper], w the
/// joint's velocity s qdot at the end of the step (rad/s; compliance in rad/s per N m s; 0: hard).
/// The solver's Gauss-Seidel step on it, dP = (rhs - cfm P - J dv) / (d + c) with d the
/// mobility, converges (with every other row) to P = (w_ref - w) / compliance.
void close_joint_row(const JointRow& r, double w_ref_rad_s, double compliance, double lower_nm_s,
                     double upper_nm_s) noexcept;

/// A constraint on one joint of one body, solved in the island of the body's colliders
/// (body_island): the base of this project's joint rows.
class OneJointConstraint : public btMultiBodyConstraint {
 public:
  OneJointConstraint(btMultiBody* body, int link, int rows, bool unilateral,
                     btTypedMultiBodyConstraintType type)
      : btMultiBodyConstraint(body, body, link, link, rows, unilateral, type) {}
  [[nodiscard]] int getIslandIdA() const final { return body_island(*m_bodyA); }
  [[nodiscard]] int getIslandIdB() const final { return body_island(*m_bodyA); }
  void debugDraw(btIDebugDraw*) final {}
};

/// A viscous damper on one revolute joint, solved by Bullet's constraint solver together with the
/// contacts and the joint limits, so implicitly: over a step dt it applies the impulse
/// b dt (v_ref - v), v the joint's velocity at the end of the step, within [lower, upper] N m x dt.
/// It is one soft joint-velocity row (constraint-force mixing 1 / (b dt)). An explicit damper
/// b (v_ref - v_start) is only stable while b dt stays below twice the joint's effective inertia;
/// this one is stable at any b and dt, and tends to the explicit one as b dt falls.
/// With b infinite the row is hard: the impulse that brings v to v_ref within the bounds. So,
/// toward 0 within +-mu, it is Coulomb friction that sticks (stick-slip) at any step.
/// It is solved in the island of the body's colliders (body_island): a body without any is not
/// damped (MultiBody gives every body one).
class JointDamper final : public OneJointConstraint {
 public:
  JointDamper(btMultiBody* body, int link);

  /// The next steps' damping b (N m s / rad, >= 0; 0 removes the row, infinity makes it hard),
  /// the velocity it damps
  /// toward (rad/s) and the bounds of its torque (N m, lower <= upper; the interval need not hold
  /// 0: a bound of [1, 2] N m applies at least 1 N m whatever the velocity).
  void set(double b, double v_ref, double lower_nm, double upper_nm) noexcept {
    b_ = b;
    v_ref_ = v_ref;
    lower_nm_ = lower_nm;
    upper_nm_ = upper_nm;
  }
  /// The torque it applied over the last step, N m.
  [[nodiscard]] double torque_nm() noexcept {
    return dt_s_ > 0.0 ? getAppliedImpulse(0) / dt_s_ : 0.0;
  }

  void finalizeMultiDof() override;
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override;

 private:
  double b_ = 0.0;
  double v_ref_ = 0.0;
  double lower_nm_ = 0.0;
  double upper_nm_ = 0.0;
  double dt_s_ = 0.0;  ///< of the last step it made a row in (0: none)
};

}  // namespace exo::sim
