#include "exo/sim/human/balance.hpp"

#include <algorithm>
#include <cmath>

namespace exo::sim::human {
namespace {

constexpr double kG = 9.81;

/// The CoP a support can give for a target p (with the caps on the shares); shares and CoPs out.
Eigen::Vector2d support_cop(const BalanceTask& task, const Eigen::Vector2d& p,
                            std::array<FootShare, 2>& shares) {
  if (task.support[0] && task.support[1]) {
    return distribute(task.soles, task.anchors, p, task.max_share, shares);
  }
  const int f = task.support[0] ? 0 : 1;
  shares[f] = {1.0, task.soles[f].project(p)};
  shares[1 - f] = {0.0, task.soles[1 - f].centre};
  return shares[f].cop;
}

/// e_z x v for a horizontal v.
Eigen::Vector2d ez_cross(const Eigen::Vector2d& v) { return {-v.y(), v.x()}; }

}  // namespace

void Balance::update(const SensedBody& body, const BalanceTask& task, double mass_kg, double dt_s,
                     BalanceOutput& out) noexcept {
  const BalanceGains& g = gains_;
  const double height = std::max(body.com_m.z(), 0.3);
  const double omega = std::sqrt(kG / height);
  const double fz = mass_kg * kG;
  const Eigen::Vector2d c = body.com_m.head<2>();
  const Eigen::Vector2d v = body.com_velocity_mps.head<2>();
  const Eigen::Vector2d dcm = c + v / omega;
  out.omega = omega;
  out.dcm = dcm;

  // the stance frame: u along the foot line, n across it (one foot: along and across the sole)
  const bool two = task.support[0] && task.support[1];
  const int stance = task.support[0] ? 0 : 1;
  Eigen::Vector2d u = task.soles[stance].axis();
  if (two && (task.anchors[1] - task.anchors[0]).norm() > 1e-3) {
    u = (task.anchors[1] - task.anchors[0]).normalized();
  }
  const Eigen::Vector2d n = ez_cross(u);

  // the ankles' own (undelayed) CoP gain across the foot line: tipping about u turns each ankle
  // about inversion/eversion by cos(phi) and plantar/dorsiflexion by sin(phi)
  const double mgh = fz * std::max(height - g.ankle_height_m, 0.3);
  double k_across = 0.0, b_across = 0.0;
  for (int f = 0; f < 2; ++f) {
    if (!task.support[f]) continue;
    const double cphi = task.soles[f].axis().dot(u);
    const double c2 = cphi * cphi, s2 = 1.0 - c2;
    k_across += g.ankle_k_ie * c2 + g.ankle_k_pd * s2;
    b_across += g.ankle_b_ie * c2 + g.ankle_b_pd * s2;
  }
  out.kappa_intrinsic = k_across / mgh;

  // B2: r_d = xi_ref + K_u [(xi - xi_ref) . u] u + K_n [(xi - xi_ref) . n] n, less what the
  // intrinsic springs already give across the line
  Eigen::Vector2d r = dcm;
  if (task.cmp == BalanceTask::Cmp::kStance) {
    const Eigen::Vector2d e = c - task.dcm_ref;
    const double kp_n = std::max(0.0, g.dcm_gain_across - out.kappa_intrinsic);
    const double kv_n = std::max(0.0, g.dcm_gain_across / omega - b_across / mgh);
    const double kp_u = g.dcm_gain_along, kv_u = g.dcm_gain_along / omega;
    r = task.dcm_ref + (kp_n * e.dot(n) + kv_n * v.dot(n)) * n +
        (kp_u * e.dot(u) + kv_u * v.dot(u)) * u;
  }
  r += task.cmp_offset;
  out.cmp_desired = r;

  // the CoP the support gives for it; beyond the support a capped hip strategy (B4)
  std::array<FootShare, 2> shares{};
  const Eigen::Vector2d p_star = support_cop(task, r, shares);
  out.cop_for_com = p_star;
  const Eigen::Vector2d delta = r - p_star;
  const double tilt = std::hypot(body.trunk_rpy_rad.x(), body.trunk_rpy_rad.y());
  Eigen::Vector2d m_hip = Eigen::Vector2d::Zero();
  if (delta.norm() > 1e-3 && task.hip_strategy_allowed && saturated_s_ < g.hip_strategy_max_s &&
      tilt < g.hip_strategy_max_trunk_rad) {
    m_hip = fz * ez_cross(delta);
    if (m_hip.norm() > g.hip_strategy_max_nm) m_hip *= g.hip_strategy_max_nm / m_hip.norm();
    saturated_s_ += dt_s;
    out.hip_strategy = true;
  } else {
    if (delta.norm() <= 1e-3) saturated_s_ = 0.0;
    out.hip_strategy = false;
  }
  // the CMP the trunk moment leaves: M = F_z (p - r) x e_z  =>  r = p - e_z x M / F_z
  const Eigen::Vector2d r_eff = p_star - ez_cross(m_hip) / fz;
  out.cmp_effective = r_eff;

  // B4: the trunk upright; its moment comes from the CoP off the CMP
  Eigen::Vector3d t =
      -g.trunk_kp_nm_per_rad * body.trunk_rpy_rad - g.trunk_kd_nm_s_per_rad * body.trunk_rate_radps;
  t.z() *= g.trunk_yaw_scale;
  t += task.extra_trunk_moment_nm;
  out.trunk_moment_nm = t + Eigen::Vector3d(m_hip.x(), m_hip.y(), 0.0);
  const Eigen::Vector2d p_want =
      task.trunk_through_cop ? Eigen::Vector2d(p_star + ez_cross(t.head<2>()) / fz) : p_star;
  const Eigen::Vector2d p = support_cop(task, p_want, shares);
  out.cop = p;

  // the ground force: F_z up, the horizontal part that puts the CMP at r_eff
  out.force_n =
      Eigen::Vector3d(fz * (c.x() - r_eff.x()) / height, fz * (c.y() - r_eff.y()) / height, fz);
  for (int f = 0; f < 2; ++f) {
    FootWrench& w = out.feet[f];
    w.share = task.support[f] ? shares[f].share : 0.0;
    w.force_n = w.share * out.force_n;
    w.cop_m = Eigen::Vector3d(shares[f].cop.x(), shares[f].cop.y(), 0.0);
    w.free_moment_nm = w.share * t.z();
  }
}

}  // namespace exo::sim::human
