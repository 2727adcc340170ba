// The exoskeleton's actuators, one physics substep: current-loop lag, torque and speed limits,
// Coulomb and viscous friction (common::ActuatorModel); a bench joint applies the torque its real
// drive measured. And the damping of the passive ankles.
#include <algorithm>
#include <cmath>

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
    if (measured[i]) {  // a bench actuator's measured output torque, as it is
      applied = std::isfinite(command[i]) ? command[i] : 0.0;
      actuator[i].reset();
    } else {
      applied = actuator[i].step(ap, command[i], vi, dt);
    }
    const double tm = measured[i] ? applied : actuator[i].driving_nm();
    body.bullet().addJointTorque(link, applied);
    exo_torque_sum[i] += applied / substeps;
    exo_work += std::max(0.0, tm * vi) * dt;
  }
  for (const int link : exo_passive)
    body.bullet().addJointTorque(link, -0.5 * body.bullet().getJointVel(link));
}

}  // namespace exo::sim
