#include "exo/controller/swing_trajectory.hpp"

#include <algorithm>

namespace exo::controller {

Quintic::Quintic(double t0_s, double duration_s, const Pva& start, const Pva& end) noexcept
    : t0_(t0_s), duration_(duration_s > 0.0 ? duration_s : 0.0), end_(end) {
  if (duration_ <= 0.0) {
    c_ = {end.p, 0.0, 0.0, 0.0, 0.0, 0.0};
    return;
  }
  // boundary conditions p, v, a at tau = 0 and tau = T
  const double T = duration_;
  const double T2 = T * T;
  const double T3 = T2 * T;
  const double T4 = T3 * T;
  const double T5 = T4 * T;
  const double h = end.p - start.p;
  c_[0] = start.p;
  c_[1] = start.v;
  c_[2] = 0.5 * start.a;
  c_[3] =
      (20.0 * h - (8.0 * end.v + 12.0 * start.v) * T - (3.0 * start.a - end.a) * T2) / (2.0 * T3);
  c_[4] = (-30.0 * h + (14.0 * end.v + 16.0 * start.v) * T + (3.0 * start.a - 2.0 * end.a) * T2) /
          (2.0 * T4);
  c_[5] = (12.0 * h - 6.0 * (end.v + start.v) * T + (end.a - start.a) * T2) / (2.0 * T5);
}

Pva Quintic::eval(double t_s) const noexcept {
  double tau = t_s - t0_;
  if (tau >= duration_) return end_;
  if (tau < 0.0) tau = 0.0;
  const auto& c = c_;
  Pva out;
  out.p = c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))));
  out.v = c[1] + tau * (2.0 * c[2] + tau * (3.0 * c[3] + tau * (4.0 * c[4] + tau * 5.0 * c[5])));
  out.a = 2.0 * c[2] + tau * (6.0 * c[3] + tau * (12.0 * c[4] + tau * 20.0 * c[5]));
  return out;
}

void SwingTrajectory::start(const Eigen::Vector2d& lift_off_m, const Eigen::Vector2d& target_m,
                            double duration_s) noexcept {
  duration_ = duration_s;
  target_ = target_m;
  for (int i = 0; i < 2; ++i) {
    plane_[i] = Quintic(0.0, duration_s, Pva{lift_off_m[i], 0.0, 0.0}, Pva{target_m[i], 0.0, 0.0});
  }
  const double t_apex = params_.apex_fraction * duration_s;
  rise_ = Quintic(0.0, t_apex, Pva{0.0, 0.0, 0.0}, Pva{params_.apex_height_m, 0.0, 0.0});
  fall_ = Quintic(t_apex, duration_s - t_apex, Pva{params_.apex_height_m, 0.0, 0.0}, Pva{});
}

bool SwingTrajectory::replan(double t_s, const Eigen::Vector2d& target_m,
                             double duration_s) noexcept {
  if (duration_s - t_s < kMinSegmentS) return false;
  const FootState now = eval(t_s);
  duration_ = std::max(duration_s, t_s);
  target_ = target_m;
  const double remaining = duration_ - t_s;
  for (int i = 0; i < 2; ++i) {
    plane_[i] =
        Quintic(t_s, remaining, Pva{now.p[i], now.v[i], now.a[i]}, Pva{target_m[i], 0.0, 0.0});
  }
  const Pva z{now.p.z(), now.v.z(), now.a.z()};
  const double t_apex = params_.apex_fraction * duration_;
  if (t_s < rise_.t1() && t_s + kMinSegmentS < t_apex) {
    // still rising: reach the apex at the new apex time, then come down
    rise_ = Quintic(t_s, t_apex - t_s, z, Pva{params_.apex_height_m, 0.0, 0.0});
    fall_ = Quintic(t_apex, duration_ - t_apex, Pva{params_.apex_height_m, 0.0, 0.0}, Pva{});
  } else {
    // past the apex (or the new apex time has gone by): come down from where the foot is
    rise_ = Quintic(t_s, 0.0, z, z);
    fall_ = Quintic(t_s, remaining, z, Pva{});
  }
  return true;
}

FootState SwingTrajectory::eval(double t_s) const noexcept {
  FootState out;
  for (int i = 0; i < 2; ++i) {
    const Pva s = plane_[i].eval(t_s);
    out.p[i] = s.p;
    out.v[i] = s.v;
    out.a[i] = s.a;
  }
  const Pva z = t_s < fall_.t0() ? rise_.eval(t_s) : fall_.eval(t_s);
  out.p.z() = z.p;
  out.v.z() = z.v;
  out.a.z() = z.a;
  return out;
}

}  // namespace exo::controller
