#include "exo/controller/step_qp.hpp"

#include <algorithm>
#include <cmath>

namespace exo::controller {
namespace {

bool finite2(const Eigen::Vector2d& v) noexcept {
  return std::isfinite(v.x()) && std::isfinite(v.y());
}

// The reduced problem after eliminating gamma_T with eq. DCMConstraint1:
//   gamma_T = cop0 + d sigma - cop_T,  d = xi0 - cop0.
// With e = gamma_nom - cop0, the cost of eq. costStep becomes
//   J = a1 |c - c_nom|^2 + a2 |d s - c - e|^2 + a3 (s - s_nom)^2.
// For fixed s each coordinate of c minimises a 1-D quadratic: c_i*(s) = (a1 c_nom,i + a2 (d_i s -
// e_i)) / (a1 + a2), clamped to its box. g(s) = (1/2) dJ/ds at the clamped c (envelope theorem) is
// piecewise linear and non-decreasing.
double max_weight(const StepWeights& w) noexcept { return std::max({w.cop, w.offset, w.sigma}); }

struct Reduced {
  double a1, a2, a3, a;
  Eigen::Vector2d d, e, cn, lo, hi;
  double sn, smin, smax;

  // the weights are scaled by their maximum: the same minimiser, and nothing overflows
  explicit Reduced(const StepQpProblem& p) noexcept
      : a1(p.weights.cop / max_weight(p.weights)),
        a2(p.weights.offset / max_weight(p.weights)),
        a3(p.weights.sigma / max_weight(p.weights)),
        a(a1 + a2),
        d(p.xi0 - p.cop0),
        e(p.offset_nominal - p.cop0),
        cn(p.cop_nominal),
        lo(p.cop_min),
        hi(p.cop_max),
        sn(p.sigma_nominal),
        smin(p.sigma_min),
        smax(p.sigma_max) {}

  [[nodiscard]] double c_star(int i, double s) const noexcept {
    return (a1 * cn[i] + a2 * (d[i] * s - e[i])) / a;
  }

  [[nodiscard]] BoundState state_at(int i, double s) const noexcept {
    const double c = c_star(i, s);
    if (c < lo[i]) return BoundState::kLower;
    if (c > hi[i]) return BoundState::kUpper;
    return BoundState::kFree;
  }

  [[nodiscard]] double c_at(int i, double s, BoundState st) const noexcept {
    switch (st) {
      case BoundState::kLower:
        return lo[i];
      case BoundState::kUpper:
        return hi[i];
      case BoundState::kFree:
        break;
    }
    return c_star(i, s);
  }

  // g(s) with the CoP coordinates clamped.
  [[nodiscard]] double g(double s) const noexcept {
    double out = a3 * (s - sn);
    for (int i = 0; i < 2; ++i) {
      const double c = std::clamp(c_star(i, s), lo[i], hi[i]);
      out += a2 * d[i] * (d[i] * s - c - e[i]);
    }
    return out;
  }

  // The stationary sigma of g when the CoP coordinates have the given states:
  // a free coordinate contributes (a1 a2 / a) d_i (d_i s - e_i - c_nom,i), a bound one a2 d_i (d_i
  // s - e_i - b_i).
  [[nodiscard]] double stationary_sigma(BoundState sx, BoundState sy) const noexcept {
    double slope = a3;
    double rhs = a3 * sn;
    const BoundState st[2] = {sx, sy};
    for (int i = 0; i < 2; ++i) {
      double w = a2;
      double t = 0.0;
      switch (st[i]) {
        case BoundState::kLower:
          t = lo[i];
          break;
        case BoundState::kUpper:
          t = hi[i];
          break;
        case BoundState::kFree:
          w = a1 * a2 / a;
          t = cn[i];
          break;
      }
      slope += w * d[i] * d[i];
      rhs += w * d[i] * (e[i] + t);
    }
    return rhs / slope;  // slope >= a3 > 0
  }
};

// Sorts a handful of values in place (insertion sort, no allocation).
void sort_small(double* v, int n) noexcept {
  for (int i = 1; i < n; ++i) {
    const double x = v[i];
    int j = i - 1;
    while (j >= 0 && v[j] > x) {
      v[j + 1] = v[j];
      --j;
    }
    v[j + 1] = x;
  }
}

// Tries an active set; true when it yields the KKT point.
bool try_active_set(const Reduced& r, const ActiveSet& as, double& s_out) noexcept {
  double s = 0.0;
  switch (as[2]) {
    case BoundState::kLower:
      s = r.smin;
      break;
    case BoundState::kUpper:
      s = r.smax;
      break;
    case BoundState::kFree:
      s = r.stationary_sigma(as[0], as[1]);
      break;
  }
  // CoP coordinates: a free one must lie inside its box; a bound one must be pushed onto it.
  for (int i = 0; i < 2; ++i) {
    if (r.state_at(i, s) != as[i]) return false;
  }
  switch (as[2]) {
    case BoundState::kFree:
      if (s < r.smin || s > r.smax) return false;
      break;
    case BoundState::kLower:
      if (r.g(s) < 0.0) return false;
      break;
    case BoundState::kUpper:
      if (r.g(s) > 0.0) return false;
      break;
  }
  s_out = s;
  return true;
}

// Exact minimiser of the convex piecewise-quadratic reduced cost over [smin, smax].
double solve_sigma_exact(const Reduced& r) noexcept {
  if (r.g(r.smin) >= 0.0) return r.smin;
  if (r.g(r.smax) <= 0.0) return r.smax;
  // breakpoints: where c_i*(s) crosses a bound
  double pts[6];
  int n = 0;
  pts[n++] = r.smin;
  for (int i = 0; i < 2; ++i) {
    const double slope = r.a2 * r.d[i] / r.a;
    if (slope == 0.0) continue;
    const double c0 = r.c_star(i, 0.0);
    for (const double b : {r.lo[i], r.hi[i]}) {
      const double s = (b - c0) / slope;
      if (s > r.smin && s < r.smax) pts[n++] = s;
    }
  }
  pts[n++] = r.smax;
  sort_small(pts, n);
  // g(pts[0]) < 0 < g(pts[n-1]): find the piece that holds the root
  int k = 1;
  while (k < n - 1 && r.g(pts[k]) < 0.0) ++k;
  const double left = pts[k - 1];
  const double right = pts[k];
  const double mid = 0.5 * (left + right);
  const double s = r.stationary_sigma(r.state_at(0, mid), r.state_at(1, mid));
  return std::clamp(s, left, right);
}

}  // namespace

const char* to_string(QpStatus status) noexcept {
  switch (status) {
    case QpStatus::kOptimal:
      return "optimal";
    case QpStatus::kInvalidKeptLast:
      return "invalid_input_kept_last_plan";
    case QpStatus::kInvalidNominal:
      return "invalid_input_used_nominal";
    case QpStatus::kInvalidSafe:
      return "invalid_input_safe_fallback";
  }
  return "unknown";
}

const char* to_string(QpInputError error) noexcept {
  switch (error) {
    case QpInputError::kNone:
      return "none";
    case QpInputError::kNonFinite:
      return "non_finite_value";
    case QpInputError::kNonPositiveWeight:
      return "non_positive_weight";
    case QpInputError::kInvertedCopBounds:
      return "inverted_cop_bounds";
    case QpInputError::kInvertedSigmaBounds:
      return "inverted_sigma_bounds";
    case QpInputError::kNonPositiveSigma:
      return "non_positive_sigma";
  }
  return "unknown";
}

QpInputError validate(const StepQpProblem& p) noexcept {
  const bool finite = finite2(p.xi0) && finite2(p.cop0) && finite2(p.cop_nominal) &&
                      finite2(p.offset_nominal) && finite2(p.cop_min) && finite2(p.cop_max) &&
                      std::isfinite(p.sigma_nominal) && std::isfinite(p.sigma_min) &&
                      std::isfinite(p.sigma_max) && std::isfinite(p.weights.cop) &&
                      std::isfinite(p.weights.offset) && std::isfinite(p.weights.sigma);
  if (!finite) return QpInputError::kNonFinite;
  if (!(p.weights.cop > 0.0 && p.weights.offset > 0.0 && p.weights.sigma > 0.0)) {
    return QpInputError::kNonPositiveWeight;
  }
  if (!(p.cop_min.x() <= p.cop_max.x() && p.cop_min.y() <= p.cop_max.y())) {
    return QpInputError::kInvertedCopBounds;
  }
  if (!(p.sigma_min > 0.0)) return QpInputError::kNonPositiveSigma;
  if (!(p.sigma_min <= p.sigma_max)) return QpInputError::kInvertedSigmaBounds;
  return QpInputError::kNone;
}

double step_cost(const StepQpProblem& p, const Eigen::Vector2d& cop, double sigma,
                 const Eigen::Vector2d& offset) noexcept {
  const double ds = sigma - p.sigma_nominal;
  return p.weights.cop * (cop - p.cop_nominal).squaredNorm() +
         p.weights.offset * (offset - p.offset_nominal).squaredNorm() + p.weights.sigma * ds * ds;
}

void StepQp::reset() noexcept {
  has_warm_ = false;
  has_last_valid_ = false;
}

void StepQp::solve(const StepQpProblem& p, StepQpSolution& out) noexcept {
  out.input_error = validate(p);
  out.warm_start_hit = false;
  if (out.input_error != QpInputError::kNone) {
    const QpInputError error = out.input_error;
    if (has_last_valid_) {
      out = last_valid_;
      out.status = QpStatus::kInvalidKeptLast;
    } else if (finite2(p.cop_nominal) && finite2(p.offset_nominal) &&
               std::isfinite(p.sigma_nominal) && p.sigma_nominal > 0.0) {
      out.cop = p.cop_nominal;
      if (finite2(p.cop_min) && finite2(p.cop_max) && p.cop_min.x() <= p.cop_max.x() &&
          p.cop_min.y() <= p.cop_max.y()) {
        out.cop = out.cop.cwiseMax(p.cop_min).cwiseMin(p.cop_max);
      }
      out.sigma = p.sigma_nominal;
      out.offset = p.offset_nominal;
      out.active = {};
      out.status = QpStatus::kInvalidNominal;
    } else {
      out.cop = finite2(p.cop0) ? p.cop0 : Eigen::Vector2d::Zero();
      out.sigma = 1.0;
      out.offset = Eigen::Vector2d::Zero();
      out.active = {};
      out.status = QpStatus::kInvalidSafe;
    }
    out.input_error = error;
    out.warm_start_hit = false;
    out.equality_residual = 0.0;
    return;
  }

  const Reduced r(p);
  double s = 0.0;
  if (has_warm_ && try_active_set(r, warm_, s)) {
    out.warm_start_hit = true;
  } else {
    s = solve_sigma_exact(r);
  }
  ActiveSet active{};
  for (int i = 0; i < 2; ++i) {
    active[i] = r.state_at(i, s);
    out.cop[i] = r.c_at(i, s, active[i]);
  }
  active[2] =
      s <= r.smin ? BoundState::kLower : (s >= r.smax ? BoundState::kUpper : BoundState::kFree);
  if (r.smin == r.smax) active[2] = BoundState::kLower;
  out.sigma = s;
  // eq. DCMConstraint1 solved for gamma_T
  out.offset = p.cop0 + r.d * s - out.cop;
  out.equality_residual =
      (out.offset + out.cop + (p.cop0 - p.xi0) * s - p.cop0).cwiseAbs().maxCoeff();
  out.active = active;
  out.status = QpStatus::kOptimal;
  warm_ = active;
  has_warm_ = true;
  last_valid_ = out;
  has_last_valid_ = true;
}

}  // namespace exo::controller
