#include "exo/controller/lipm.hpp"

#include <cmath>

namespace exo::controller {

double lipm_omega(double gravity_m_per_s2, double com_height_m) noexcept {
  return std::sqrt(gravity_m_per_s2 / com_height_m);
}

Eigen::Vector2d dcm(const Eigen::Vector2d& com_m, const Eigen::Vector2d& com_velocity_mps,
                    double omega) noexcept {
  return com_m + com_velocity_mps / omega;
}

LipmState lipm_propagate(const LipmState& state, const Eigen::Vector2d& cop_m, double omega,
                         double t_s) noexcept {
  const double grow = std::exp(omega * t_s);
  const double decay = 1.0 / grow;
  LipmState out;
  // eq. 6
  out.dcm_m = (state.dcm_m - cop_m) * grow + cop_m;
  // eq. 3 integrated with the DCM of eq. 6; reduces to eq. 5 when cop = xi0
  out.com_m =
      cop_m + (state.dcm_m - cop_m) * (0.5 * (grow - decay)) + (state.com_m - cop_m) * decay;
  return out;
}

Eigen::Vector2d lipm_com_velocity(const LipmState& state, double omega) noexcept {
  return omega * (state.dcm_m - state.com_m);
}

}  // namespace exo::controller
