// The exoskeleton's actuators, one physics substep: current-loop lag, torque and speed limits,
// Coulomb and viscous friction (common::ActuatorModel; with physics.actuator_coulomb: implicit the
// Coulomb part is a hard row of the solver); a bench joint applies the torque its real drive
// measured. And the damping of the passive ankles.
#include <algorithm>
#include <cmath>
#include <limits>

#include "simulator_impl.hpp"

namespace exo::sim {

void Simulator::Impl::apply_actuators(const SimParams& p, double dt, int substeps) {
  MultiBody& body = *exo;
  // actuators: current-loop lag, torque and speed limits, Coulomb + viscous friction
  for (int i = 0; i < kExoJoints; ++i) {
    const ActuatorParams& ap = p.actuators[i % 3];
    const int link = exo_joint[i];
    const double vi = body.bullet().getJointVel(link);
    double applied = 0.0;
    JointDamper* row = coulomb[i];
    if (measured[i]) {  // a bench actuator's measured output torque, as it is (its friction too)
      applied = std::isfinite(command[i]) ? command[i] : 0.0;
      actuator[i].reset();
      if (row) row->set(0.0, 0.0, 0.0, 0.0);
    } else {
      applied = actuator[i].step(ap, command[i], vi, dt, row == nullptr);
      // the Coulomb friction in the solver: a hard row toward rest, bounded by +-coulomb_nm
      if (row) {
        const double hard = ap.coulomb_nm > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
        row->set(hard, 0.0, -ap.coulomb_nm, ap.coulomb_nm);
      }
    }
    const double tm = measured[i] ? applied : actuator[i].driving_nm();
    body.bullet().addJointTorque(link, applied);
    exo_torque_sum[i] += applied / substeps;
    exo_work += std::max(0.0, tm * vi) * dt;
  }
  for (const int link : exo_passive)
    body.bullet().addJointTorque(link, -0.5 * body.bullet().getJointVel(link));
}

void Simulator::Impl::after_actuators_step(int substeps) {
  for (int i = 0; i < kExoJoints; ++i)
    if (JointDamper* row = coulomb[i]) exo_torque_sum[i] += row->torque_nm() / substeps;
}

}  // namespace exo::sim
