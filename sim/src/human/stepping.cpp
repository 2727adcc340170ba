#include "exo/sim/human/stepping.hpp"

#include <algorithm>
#include <cmath>

namespace exo::sim::human {
namespace {

constexpr double kMaxStepWidthM = 0.45;
constexpr int kTouchdownTicks = 10;
constexpr double kNearTargetM = 0.06;

Eigen::Vector2d direction_or_x(const Eigen::Vector2d& v) {
  return v.norm() > 1e-9 ? Eigen::Vector2d(v.normalized()) : Eigen::Vector2d::UnitX();
}

}  // namespace

Stepping::Stepping(const HumanParams& params, double foot_length_m, double hip_half_width_m)
    : p_(params), foot_length_(foot_length_m), hip_half_width_(hip_half_width_m) {}

double Stepping::unload_cap(double time_s) const noexcept {
  if (phase_ == Phase::kSwing) return 0.0;
  if (phase_ != Phase::kPrepare) return 1.0;
  return std::clamp(1.0 - (time_s - phase_t0_) / p_.prepare_s, 0.0, 1.0);
}

double Stepping::swing_progress(double time_s) const noexcept {
  return phase_ == Phase::kSwing ? (time_s - phase_t0_) / p_.swing_duration_s : 0.0;
}

bool Stepping::captured(const StepInput& in, const std::array<bool, 2>& support,
                        double margin_m) const noexcept {
  std::array<Sole, 2> soles{};
  int n = 0;
  for (int f = 0; f < 2; ++f)
    if (support[f]) soles[n++] = in.soles[f];
  const SupportPolygon full = SupportPolygon::of(soles.data(), n, p_.sole_margin_m);
  const SupportPolygon inner = SupportPolygon::of(soles.data(), n, p_.sole_margin_m + margin_m);
  // the CoP can go no further than the support's edge: from there the DCM runs on for T_h
  const Eigen::Vector2d edge = full.project(in.dcm);
  const double horizon = p_.cns_delay_s + p_.capture_horizon_s;
  const Eigen::Vector2d predicted = edge + (in.dcm - edge) * std::exp(in.omega * horizon);
  return inner.contains(predicted);
}

StepEvents Stepping::update(const StepInput& in) noexcept {
  StepEvents ev;
  const double t = in.time_s;
  const std::array<bool, 2> both{true, true};
  switch (phase_) {
    case Phase::kStand: {
      if (!in.enabled) {
        deciding_ = false;
        return ev;
      }
      std::array<Sole, 2> soles = in.soles;
      const SupportPolygon off =
          SupportPolygon::of(soles.data(), 2, p_.sole_margin_m + p_.capture_margin_off_m);
      const bool settled = off.contains(in.dcm) && in.com_velocity.norm() < p_.capture_speed_mps;
      const bool fail = !captured(in, both, p_.capture_margin_on_m);
      if (recovering_) {
        // hysteresis: the recovery ends once the DCM has stayed well inside for a while
        if (!p_.ablation.capture_hysteresis) {
          if (!fail) recovering_ = false;
        } else if (settled) {
          if (captured_since_ < 0.0) captured_since_ = t;
          if (t - captured_since_ >= p_.capture_hold_s) recovering_ = false;
        } else {
          captured_since_ = -1.0;
        }
        if (!recovering_) steps_ = 0;
      }
      if (deciding_ && off.contains(in.dcm)) deciding_ = false;  // absorbed after all
      if (fail && !deciding_ && steps_ < p_.max_steps) {
        if (recovering_) {
          start_prepare(in, ev);
          return ev;
        }
        deciding_ = true;
        decided_at_ = t;
        ev.decided = true;
      }
      if (deciding_ && (t - decided_at_ >= p_.step_reaction_delay_s || in.cued_leg >= 0)) {
        start_prepare(in, ev);
      }
      return ev;
    }
    case Phase::kPrepare: {
      plan_target(in);
      const bool unloaded = in.load_n[swing_] < 0.05 * in.weight_n;
      const bool late = t - phase_t0_ >= p_.prepare_max_s;
      if (unloaded || late) {
        if (!unloaded) ++lifted_loaded_;
        phase_ = Phase::kSwing;
        phase_t0_ = t;
        loaded_for_ = 0;
        lift_from_ = in.soles[swing_].centre;
        ev.lift_off = true;
      }
      return ev;
    }
    case Phase::kSwing: {
      const double s = swing_progress(t);
      if (s < 0.9) plan_target(in);
      // touchdown: the foot has been on the ground (a twentieth of the weight) for 10 ms, not a
      // bounce; or the swing ran 30 % over. The load comes in LOAD_ACCEPT
      // (a foot that scuffs the ground short of its target before 90 % of the swing swings on)
      const bool near = (in.soles[swing_].centre - target_).norm() < kNearTargetM;
      loaded_for_ = s > 0.6 && (near || s > 0.9) && in.load_n[swing_] > 0.05 * in.weight_n
                        ? loaded_for_ + 1
                        : 0;
      if (loaded_for_ >= kTouchdownTicks || s > 1.3) {
        phase_ = Phase::kLoadAccept;
        phase_t0_ = t;
        landed_ = swing_;
        ++steps_;
        ++total_steps_;
        most_steps_ = std::max(most_steps_, steps_);
        ev.touchdown = true;
      }
      return ev;
    }
    case Phase::kLoadAccept: {
      if (t - phase_t0_ < p_.load_accept_s) return ev;
      const bool fail = !captured(in, both, p_.capture_margin_on_m);
      if (in.enabled && (fail || reach_limited_) && steps_ < p_.max_steps) {
        start_prepare(in, ev);
      } else {
        phase_ = Phase::kStand;
        swing_ = -1;
        captured_since_ = -1.0;
        ev.stand = true;
      }
      return ev;
    }
  }
  return ev;
}

void Stepping::start_prepare(const StepInput& in, StepEvents& ev) noexcept {
  const bool later = recovering_ && steps_ > 0;
  {
    std::array<Sole, 2> soles = in.soles;
    const SupportPolygon off =
        SupportPolygon::of(soles.data(), 2, p_.sole_margin_m + p_.capture_margin_off_m);
    least_start_distance_ = std::min(least_start_distance_, off.signed_distance(in.dcm));
  }
  recovering_ = true;
  deciding_ = false;
  captured_since_ = -1.0;
  swing_ = in.cued_leg >= 0 && !later ? in.cued_leg : choose_leg(in);
  phase_ = Phase::kPrepare;
  phase_t0_ = in.time_s;
  reach_limited_ = false;
  plan_target(in);
  ev.prepare = true;
}

// The swing leg. A later step: the trailing foot, the one furthest behind along the fall. A
// first step: a leg that can be unloaded (it does not carry the body alone) and whose step does
// not cross in front of the other foot (a side step with the leg on the side of a lateral fall);
// a crossover only when the near foot cannot be unloaded (Maki et al. 1996); then the foot behind
// along the fall, the less loaded one, the shorter step; the right leg on a tie.
int Stepping::choose_leg(const StepInput& in) const noexcept {
  const Eigen::Vector2d c0 = in.soles[0].centre, c1 = in.soles[1].centre;
  const Eigen::Vector2d u = direction_or_x(in.dcm - 0.5 * (c0 + c1));
  if (recovering_ && steps_ > 0) return u.dot(c0) < u.dot(c1) ? 0 : 1;
  std::array<double, 2> score{};
  for (int leg = 0; leg < 2; ++leg) {
    bool limited = false;
    const Eigen::Vector2d target = target_for(in, leg, limited);
    const Eigen::Vector2d stance = in.soles[1 - leg].centre;
    const double side = leg == 0 ? 1.0 : -1.0;
    const Eigen::Vector2d lateral(-in.soles[1 - leg].axis().y(), in.soles[1 - leg].axis().x());
    const bool crossing = side * (target - stance).dot(lateral) < 0.0;
    const bool carries = in.load_n[leg] > 0.85 * in.weight_n;
    const bool ahead = std::abs(u.dot(c0 - c1)) > 0.02 &&
                       u.dot(in.soles[leg].centre) > u.dot(in.soles[1 - leg].centre);
    // in order of priority: unloadable, no crossover, behind, less loaded, shorter
    score[leg] = (carries ? 100.0 : 0.0) + (crossing ? 10.0 : 0.0) + (ahead ? 1.0 : 0.0) +
                 0.5 * in.load_n[leg] / in.weight_n + 0.1 * (target - in.soles[leg].centre).norm();
  }
  return score[0] < score[1] - 1e-9 ? 0 : 1;
}

// The swing foot's target, Hof's rule (Hof 2008): the CoP under the stance foot goes to the edge
// the DCM is beyond; the DCM (CNS-delayed) is run on over the delay and the rest of the step
// (LIPM), and the foot placed beyond it by b along its motion, and outside it laterally: to the
// swing side, or for a crossover step to the side of the fall.
void Stepping::plan_target(const StepInput& in) noexcept {
  target_ = target_for(in, swing_, reach_limited_);
}

Eigen::Vector2d Stepping::target_for(const StepInput& in, int leg,
                                     bool& reach_limited) const noexcept {
  const int stance = 1 - leg;
  const Sole& st = in.soles[stance];
  const Eigen::Vector2d cs = st.centre;
  const Eigen::Vector2d cop = st.shrunk(0.015).project(in.dcm);
  double remaining = p_.cns_delay_s + p_.swing_duration_s;
  if (phase_ == Phase::kPrepare) {
    remaining += std::max(0.0, p_.prepare_s - (in.time_s - phase_t0_));
  } else if (phase_ == Phase::kSwing) {
    remaining = p_.cns_delay_s + std::max(0.0, p_.swing_duration_s - (in.time_s - phase_t0_));
  } else {
    remaining += p_.prepare_s;
  }
  const Eigen::Vector2d xi = cop + (in.dcm - cop) * std::exp(in.omega * remaining);
  const Eigen::Vector2d u = direction_or_x(xi - cop);
  const double sd = leg == 0 ? 1.0 : -1.0;
  const bool crossover = sd * (xi.y() - cs.y()) < 0.0 && std::abs(u.y()) > std::abs(u.x());
  const double out = crossover ? -sd : sd;
  Eigen::Vector2d target = xi + p_.step_margin_m * u;
  target.y() = xi.y() + out * 2.0 * p_.step_margin_m;
  if (out * (target.y() - cs.y()) > kMaxStepWidthM) target.y() = cs.y() + out * kMaxStepWidthM;
  if (crossover) {
    target.x() = std::max(target.x(), cs.x() + 0.6 * foot_length_);
  } else {
    // the feet do not cross: at least 60 % of the hip width between them
    const double min_width = 1.2 * hip_half_width_;
    if (sd * (target.y() - cs.y()) < min_width) target.y() = cs.y() + sd * min_width;
  }
  if (p_.step_length_gain != 1.0) {
    const Eigen::Vector2d from = phase_ == Phase::kSwing ? lift_from_ : in.soles[leg].centre;
    target = from + p_.step_length_gain * (target - from);
  }
  const Eigen::Vector2d v = target - cs;
  reach_limited = v.norm() > p_.max_step_length_m;
  if (reach_limited) target = cs + v * (p_.max_step_length_m / v.norm());
  return target;
}

}  // namespace exo::sim::human
