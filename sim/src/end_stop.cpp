#include "exo/sim/end_stop.hpp"

#include <algorithm>
#include <cmath>

namespace exo::sim {

int HardEndStop::getIslandIdA() const { return body_island(*m_bodyA); }

int HardEndStop::getIslandIdB() const { return body_island(*m_bodyA); }

void HardEndStop::createConstraintRows(btMultiBodyConstraintArray& rows,
                                       btMultiBodyJacobianData& data,
                                       const btContactSolverInfo& info) {
  const int before = rows.size();
  btMultiBodyJointLimitConstraint::createConstraintRows(rows, data, info);
  if (rows.size() > before) ++engaged_;
}

SoftEndStop::SoftEndStop(btMultiBody* body, int link, double lower, double upper,
                         const EndStopModel& model)
    : OneJointConstraint(body, link, 2, true, MULTIBODY_CONSTRAINT_LIMIT),
      lower_(lower),
      upper_(upper),
      k_(model.stiffness_nm_per_rad),
      zeta_(model.damping_ratio) {}

void SoftEndStop::finalizeMultiDof() {
  allocateJacobiansMultiDof();
  const int dof = 6 + m_bodyA->getLink(m_linkA).m_dofOffset;
  jacobianA(0)[dof] = 1;   // the lower bound pushes the joint up
  jacobianA(1)[dof] = -1;  // the upper one down
  m_numDofsFinalized = m_jacSizeBoth;
}

void SoftEndStop::createConstraintRows(btMultiBodyConstraintArray& rows,
                                       btMultiBodyJacobianData& data,
                                       const btContactSolverInfo& info) {
  if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
  const double q = m_bodyA->getJointPos(m_linkA);
  const double depth[2] = {lower_ - q, q - upper_};
  const double h = info.m_timeStep;
  bool engaged = false;
  for (int r = 0; r < 2; ++r) {
    internalSetAppliedImpulse(r, 0.0);
    // a row once the joint is past the bound. A row from the step in which it would cross
    // (the end-of-step depth > 0) damps the whole of that step's approach: on the rod of
    // end_stop_test its swing lands 4.0 mrad from 8 kHz's at 2 kHz, against 1.0 so
    if (depth[r] <= 0.0) continue;
    engaged = true;
    const JointRow row =
        open_joint_row(*this, r, *m_bodyA, m_linkA, r == 0 ? 1.0 : -1.0, rows, data);
    const double m = 1.0 / std::max(row.mobility, 1e-12);
    const double k = k_;
    const double c = 2.0 * zeta_ * std::sqrt(k * m);
    // P = h (k (e - h w) - c w): w = k e / (c + h k) - P / (h (c + h k))
    close_joint_row(row, k * depth[r] / (c + h * k), 1.0 / (h * (c + h * k)), 0.0,
                    m_maxAppliedImpulse);
  }
  if (engaged) ++engaged_;
}

}  // namespace exo::sim
