#include "exo/sim/joint_damper.hpp"

#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <cmath>

namespace exo::sim {

JointDamper::JointDamper(btMultiBody* body, int link)
    : btMultiBodyConstraint(body, body, link, link, 1, false,
                            MULTIBODY_CONSTRAINT_1DOF_JOINT_MOTOR) {}

void JointDamper::finalizeMultiDof() {
  allocateJacobiansMultiDof();
  // the row's Jacobian: the joint's velocity, one entry after the base's six (zero elsewhere)
  jacobianA(0)[6 + m_bodyA->getLink(m_linkA).m_dofOffset] = 1;
  m_numDofsFinalized = m_jacSizeBoth;
}

int body_island(const btMultiBody& body) noexcept {
  if (const btMultiBodyLinkCollider* c = body.getBaseCollider()) return c->getIslandTag();
  for (int i = 0; i < body.getNumLinks(); ++i)
    if (const btMultiBodyLinkCollider* c = body.getLink(i).m_collider) return c->getIslandTag();
  return -1;
}

int JointDamper::getIslandIdA() const { return body_island(*m_bodyA); }

int JointDamper::getIslandIdB() const { return getIslandIdA(); }

void JointDamper::createConstraintRows(btMultiBodyConstraintArray& rows,
                                       btMultiBodyJacobianData& data,
                                       const btContactSolverInfo& info) {
  if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
  dt_s_ = 0.0;
  if (b_ <= 0.0) return;
  const double dt = info.m_timeStep;
  dt_s_ = dt;
  btMultiBodySolverConstraint& row = rows.expandNonInitializing();
  // one body: the row is written here rather than by fillMultiBodyConstraint, which would also
  // solve for a second body (the same one, with a zero Jacobian: one more articulated-body solve
  // per row and step); the other side is Bullet's fixed solver body
  btMultiBody* body = m_bodyA;
  const int ndof = body->getNumDofs() + 6;
  const int dof = 6 + body->getLink(m_linkA).m_dofOffset;
  row.m_multiBodyA = body;
  row.m_linkA = m_linkA;
  row.m_solverBodyIdA = -1;
  row.m_multiBodyB = nullptr;
  row.m_linkB = -1;
  row.m_solverBodyIdB = data.m_fixedBodyId;
  row.m_deltaVelAindex = body->getCompanionId();
  if (row.m_deltaVelAindex < 0) {
    row.m_deltaVelAindex = data.m_deltaVelocities.size();
    body->setCompanionId(row.m_deltaVelAindex);
    data.m_deltaVelocities.resize(data.m_deltaVelocities.size() + ndof);
  }
  row.m_jacAindex = data.m_jacobians.size();
  row.m_jacBindex = -1;
  row.m_deltaVelBindex = -1;
  data.m_jacobians.resize(data.m_jacobians.size() + ndof);
  data.m_deltaVelocitiesUnitImpulse.resize(data.m_deltaVelocitiesUnitImpulse.size() + ndof);
  btScalar* jac = &data.m_jacobians[row.m_jacAindex];
  for (int i = 0; i < ndof; ++i) jac[i] = jacobianA(0)[i];
  // the joint-space response to a unit impulse on the joint: a column of M^-1, whose entry on
  // the joint is the inverse of its effective inertia through the whole articulated body
  btScalar* delta = &data.m_deltaVelocitiesUnitImpulse[row.m_jacAindex];
  body->calcAccelerationDeltasMultiDof(jac, delta, data.scratch_r, data.scratch_v);
  const double mobility = delta[dof];
  // the velocity v* after this step's forces, before the constraints
  const double v_star = body->getVelocityVector()[dof];
  row.m_orgConstraint = this;
  row.m_orgDofIndex = 0;
  row.m_appliedImpulse = 0.0;
  row.m_appliedPushImpulse = 0.0;
  row.m_friction = 0.0;
  row.m_rhsPenetration = 0.0;
  row.m_lowerLimit = lower_nm_ * dt;
  row.m_upperLimit = upper_nm_ * dt;
  row.m_angularComponentA.setZero();
  row.m_angularComponentB.setZero();
  // soft: compliance c = 1 / (b dt). The solver's Gauss-Seidel step on this row,
  // dP = (rhs - c P - J dv) / (d + c) with d the mobility, converges (with every other row) to
  // P = (v_ref - v) / c = b dt (v_ref - v), v the velocity after the step: implicit damping.
  // Hard (b infinite): c = 0, v = v_ref unless a bound holds the impulse
  const double c = std::isinf(b_) ? 0.0 : 1.0 / (b_ * dt);
  const double inv = 1.0 / std::max(std::max(mobility, 0.0) + c, 1e-12);
  row.m_jacDiagABInv = inv;
  row.m_rhs = (v_ref_ - v_star) * inv;
  row.m_cfm = c * inv;
  // a revolute joint's axis, as Bullet's joint motor gives its rows
  const btMultibodyLink& l = m_bodyA->getLink(m_linkA);
  const btVector3 axis = quatRotate(l.m_cachedWorldTransform.getRotation(), l.m_axes[0].m_topVec);
  row.m_contactNormal1.setZero();
  row.m_contactNormal2.setZero();
  row.m_relpos1CrossNormal = axis;
  row.m_relpos2CrossNormal = -axis;
}

}  // namespace exo::sim
