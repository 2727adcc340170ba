#include "exo/sim/joint_damper.hpp"

#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <cmath>

namespace exo::sim {

JointDamper::JointDamper(btMultiBody* body, int link)
    : OneJointConstraint(body, link, 1, false, MULTIBODY_CONSTRAINT_1DOF_JOINT_MOTOR) {}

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

JointRow open_joint_row(btMultiBodyConstraint& owner, int jac_row, btMultiBody& body, int link,
                        double sign, btMultiBodyConstraintArray& rows,
                        btMultiBodyJacobianData& data) {
  btMultiBodySolverConstraint& row = rows.expandNonInitializing();
  const int ndof = body.getNumDofs() + 6;
  const int dof = 6 + body.getLink(link).m_dofOffset;
  row.m_multiBodyA = &body;
  row.m_linkA = link;
  row.m_solverBodyIdA = -1;
  row.m_multiBodyB = nullptr;
  row.m_linkB = -1;
  row.m_solverBodyIdB = data.m_fixedBodyId;
  row.m_deltaVelAindex = body.getCompanionId();
  if (row.m_deltaVelAindex < 0) {
    row.m_deltaVelAindex = data.m_deltaVelocities.size();
    body.setCompanionId(row.m_deltaVelAindex);
    data.m_deltaVelocities.resize(data.m_deltaVelocities.size() + ndof);
  }
  row.m_jacAindex = data.m_jacobians.size();
  row.m_jacBindex = -1;
  row.m_deltaVelBindex = -1;
  data.m_jacobians.resize(data.m_jacobians.size() + ndof);
  data.m_deltaVelocitiesUnitImpulse.resize(data.m_deltaVelocitiesUnitImpulse.size() + ndof);
  btScalar* jac = &data.m_jacobians[row.m_jacAindex];
  const btScalar* source = owner.jacobianA(jac_row);
  for (int i = 0; i < ndof; ++i) jac[i] = source[i];
  // the joint-space response to a unit impulse on the joint: a column of M^-1, whose entry on
  // the joint is the inverse of its effective inertia through the whole articulated body
  btScalar* delta = &data.m_deltaVelocitiesUnitImpulse[row.m_jacAindex];
  body.calcAccelerationDeltasMultiDof(jac, delta, data.scratch_r, data.scratch_v);
  row.m_orgConstraint = &owner;
  row.m_orgDofIndex = jac_row;
  row.m_appliedImpulse = 0.0;
  row.m_appliedPushImpulse = 0.0;
  row.m_friction = 0.0;
  row.m_rhsPenetration = 0.0;
  row.m_angularComponentA.setZero();
  row.m_angularComponentB.setZero();
  // a revolute joint's axis, as Bullet's joint motor gives its rows
  const btMultibodyLink& l = body.getLink(link);
  const btVector3 axis =
      sign * quatRotate(l.m_cachedWorldTransform.getRotation(), l.m_axes[0].m_topVec);
  row.m_contactNormal1.setZero();
  row.m_contactNormal2.setZero();
  row.m_relpos1CrossNormal = axis;
  row.m_relpos2CrossNormal = -axis;
  return {&row, delta[dof] * sign, sign * body.getVelocityVector()[dof]};
}

void close_joint_row(const JointRow& r, double w_ref_rad_s, double compliance, double lower_nm_s,
                     double upper_nm_s) noexcept {
  btMultiBodySolverConstraint& row = *r.row;
  const double inv = 1.0 / std::max(std::max(r.mobility, 0.0) + compliance, 1e-12);
  row.m_lowerLimit = lower_nm_s;
  row.m_upperLimit = upper_nm_s;
  row.m_jacDiagABInv = inv;
  row.m_rhs = (w_ref_rad_s - r.velocity_rad_s) * inv;
  row.m_cfm = compliance * inv;
}

void JointDamper::createConstraintRows(btMultiBodyConstraintArray& rows,
                                       btMultiBodyJacobianData& data,
                                       const btContactSolverInfo& info) {
  if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
  dt_s_ = 0.0;
  if (b_ <= 0.0) return;
  const double dt = info.m_timeStep;
  dt_s_ = dt;
  const JointRow r = open_joint_row(*this, 0, *m_bodyA, m_linkA, 1.0, rows, data);
  // soft: compliance 1 / (b dt), so P = b dt (v_ref - v), v the velocity after the step:
  // implicit damping. Hard (b infinite): compliance 0, v = v_ref unless a bound holds the impulse
  const double c = std::isinf(b_) ? 0.0 : 1.0 / (b_ * dt);
  close_joint_row(r, v_ref_, c, lower_nm_ * dt, upper_nm_ * dt);
}

}  // namespace exo::sim
