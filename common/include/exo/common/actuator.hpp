// common/include/exo/common/actuator.hpp: the joint actuator (motor + gearbox, seen at the joint):
// a first-order current loop, torque and speed limits, Coulomb + viscous friction. One model for
// the simulator's actuators and for exo_drive_emu, so a drive on the bench bus behaves like the
// simulated one (the emulator keeps the explicit Coulomb friction, the simulator's default
// physics.actuator_coulomb: explicit).
#pragma once
#include <algorithm>
#include <cmath>

namespace exo::common {

struct ActuatorLimits {
  double max_torque_nm = 60.0;
  double max_speed_rad_s = 6.0;
  double current_lag_s = 0.001;
  double coulomb_nm = 0.5;
  double viscous_nm_s_per_rad = 0.2;
};

/// One actuator's state: the motor torque lags its command through the current loop.
class ActuatorModel {
 public:
  /// Advances the current loop by dt toward the command (clamped; a non-finite command is zero)
  /// and returns the torque at the joint at speed v: motor torque, faded out in the direction of
  /// motion near the no-load speed, plus friction (without its Coulomb part when coulomb is
  /// false: the simulator can have its solver apply that, see SimParams::implicit_coulomb).
  double step(const ActuatorLimits& p, double command_nm, double v_rad_s, double dt,
              bool coulomb = true) noexcept {
    const double cmd =
        std::isfinite(command_nm) ? std::clamp(command_nm, -p.max_torque_nm, p.max_torque_nm) : 0.0;
    motor_nm_ += dt / (p.current_lag_s + dt) * (cmd - motor_nm_);
    double tm = motor_nm_;
    const double fade = std::clamp(1.0 - std::abs(v_rad_s) / p.max_speed_rad_s, 0.0, 1.0);
    if (tm * v_rad_s > 0.0) tm *= fade;
    driving_nm_ = tm;
    return tm + (coulomb ? friction(p, v_rad_s) : viscous(p, v_rad_s));
  }
  static double friction(const ActuatorLimits& p, double v_rad_s) noexcept {
    return -p.coulomb_nm * std::tanh(v_rad_s / 0.01) + viscous(p, v_rad_s);
  }
  static double viscous(const ActuatorLimits& p, double v_rad_s) noexcept {
    return -p.viscous_nm_s_per_rad * v_rad_s;
  }
  /// the motor torque after the current loop (what the current measures)
  [[nodiscard]] double motor_nm() const noexcept { return motor_nm_; }
  /// the motor torque after the speed fade (what drives the joint, before friction)
  [[nodiscard]] double driving_nm() const noexcept { return driving_nm_; }
  void reset() noexcept { motor_nm_ = driving_nm_ = 0.0; }

 private:
  double motor_nm_ = 0.0;
  double driving_nm_ = 0.0;
};

}  // namespace exo::common
