#include "exo/controller/step_qp.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>

#include "exo/controller/config.hpp"
#include "exo/controller/step_planner.hpp"

namespace exo::controller {
namespace {

// ---- reference solver: exhaustive active-set enumeration of the full 5-variable problem --------
// z = (cop_x, cop_y, sigma, gamma_x, gamma_y); min 1/2 z'Hz + f'z, A z = b (eq. DCMConstraint1),
// box bounds on the first three. Every one of the 3^3 active sets is solved as an equality-
// constrained QP through its KKT system; the one that is primal and dual feasible is the optimum.
struct Reference {
  Eigen::Matrix<double, 5, 1> z;
  double cost;
  bool found;
};

Reference enumerate(const StepQpProblem& p) {
  Eigen::Matrix<double, 5, 5> H = Eigen::Matrix<double, 5, 5>::Zero();
  H.diagonal() << 2 * p.weights.cop, 2 * p.weights.cop, 2 * p.weights.sigma, 2 * p.weights.offset,
      2 * p.weights.offset;
  Eigen::Matrix<double, 5, 1> f;
  f << -2 * p.weights.cop * p.cop_nominal, -2 * p.weights.sigma * p.sigma_nominal,
      -2 * p.weights.offset * p.offset_nominal;
  Eigen::Matrix<double, 2, 5> A;
  A << 1, 0, p.cop0.x() - p.xi0.x(), 1, 0,  //
      0, 1, p.cop0.y() - p.xi0.y(), 0, 1;
  const Eigen::Vector2d b = p.cop0;
  const double lo[3] = {p.cop_min.x(), p.cop_min.y(), p.sigma_min};
  const double hi[3] = {p.cop_max.x(), p.cop_max.y(), p.sigma_max};

  Reference best{Eigen::Matrix<double, 5, 1>::Zero(), std::numeric_limits<double>::infinity(),
                 false};
  for (int code = 0; code < 27; ++code) {
    int state[3] = {code % 3, (code / 3) % 3, code / 9};  // 0 free, 1 lower, 2 upper
    int n_act = 0;
    for (int s : state) n_act += s != 0;
    const int m = 2 + n_act;
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(5 + m, 5 + m);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(5 + m);
    K.topLeftCorner(5, 5) = H;
    rhs.head(5) = -f;
    K.block(5, 0, 2, 5) = A;
    K.block(0, 5, 5, 2) = A.transpose();
    rhs(5) = b.x();  // element-wise: GCC 12 mis-warns on a fixed-into-dynamic segment copy
    rhs(6) = b.y();
    int row = 7;
    for (int i = 0; i < 3; ++i) {
      if (state[i] == 0) continue;
      K(row, i) = 1.0;
      K(i, row) = 1.0;
      rhs(row) = state[i] == 1 ? lo[i] : hi[i];
      ++row;
    }
    const Eigen::VectorXd sol = K.fullPivLu().solve(rhs);
    const Eigen::Matrix<double, 5, 1> z = sol.head(5);
    // primal feasibility of the free variables
    bool ok = true;
    const double tol = 1e-12 * (1.0 + z.cwiseAbs().maxCoeff());
    for (int i = 0; i < 3; ++i) {
      if (state[i] == 0 && (z(i) < lo[i] - tol || z(i) > hi[i] + tol)) ok = false;
    }
    // dual feasibility: with K [z; nu] = rhs, H z + f + A'nu_eq + e_i nu_i = 0, so a lower bound
    // needs nu_i <= 0 and an upper bound nu_i >= 0
    row = 7;
    for (int i = 0; i < 3; ++i) {
      if (state[i] == 0) continue;
      const double nu = sol(row++);
      if (state[i] == 1 && nu > 1e-9) ok = false;
      if (state[i] == 2 && nu < -1e-9) ok = false;
    }
    if (!ok) continue;
    const double cost = 0.5 * z.dot(H * z) + f.dot(z);
    if (cost < best.cost) best = {z, cost, true};
  }
  return best;
}

// ---- KKT residual of a solution in the reduced variables -------------------------------------
struct Kkt {
  double stationarity;  // worst violation of the sign conditions on the gradient
  double feasibility;   // worst bound violation
};

Kkt kkt(const StepQpProblem& p, const StepQpSolution& s) {
  const Eigen::Vector2d d = p.xi0 - p.cop0;
  const Eigen::Vector2d r = (p.cop0 + d * s.sigma - s.cop) - p.offset_nominal;  // gamma - gamma_nom
  double g[3];
  for (int i = 0; i < 2; ++i) {
    g[i] = 2 * p.weights.cop * (s.cop[i] - p.cop_nominal[i]) - 2 * p.weights.offset * r[i];
  }
  g[2] = 2 * p.weights.offset * d.dot(r) + 2 * p.weights.sigma * (s.sigma - p.sigma_nominal);
  const double x[3] = {s.cop.x(), s.cop.y(), s.sigma};
  const double lo[3] = {p.cop_min.x(), p.cop_min.y(), p.sigma_min};
  const double hi[3] = {p.cop_max.x(), p.cop_max.y(), p.sigma_max};
  Kkt out{0.0, 0.0};
  for (int i = 0; i < 3; ++i) {
    out.feasibility = std::max({out.feasibility, lo[i] - x[i], x[i] - hi[i]});
    double v = 0.0;
    if (x[i] <= lo[i]) {
      v = std::max(0.0, -g[i]);  // at a lower bound the gradient may only push outward (g >= 0)
    } else if (x[i] >= hi[i]) {
      v = std::max(0.0, g[i]);
    } else {
      v = std::abs(g[i]);
    }
    out.stationarity = std::max(out.stationarity, v);
  }
  return out;
}

StepQpProblem random_problem(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> logw(-2.0, 2.0);
  std::uniform_real_distribution<double> omega_d(2.5, 4.5);
  std::uniform_real_distribution<double> t_d(0.0, 1.0);
  StepQpProblem p;
  p.cop0 = {0.2 * u(rng), 0.2 * u(rng)};
  p.xi0 = p.cop0 + Eigen::Vector2d(0.4 * u(rng), 0.4 * u(rng));
  p.weights = {std::pow(10.0, logw(rng)), std::pow(10.0, logw(rng)), std::pow(10.0, logw(rng))};
  p.cop_nominal = p.cop0 + Eigen::Vector2d(0.5 * u(rng), 0.5 * u(rng));
  p.offset_nominal = {0.1 * u(rng), 0.1 * u(rng)};
  const double omega = omega_d(rng);
  const double t_min = 0.2 + 0.3 * t_d(rng);
  const double t_max = t_min + 0.05 + 0.6 * t_d(rng);
  p.sigma_min = std::exp(omega * t_min);
  p.sigma_max = std::exp(omega * t_max);
  p.sigma_nominal = std::exp(omega * (0.1 + 0.9 * t_d(rng)));
  // boxes from tight to loose around the stance foot, sometimes not holding the nominal point
  const Eigen::Vector2d c = p.cop0 + Eigen::Vector2d(0.3 * u(rng), 0.3 * u(rng));
  const Eigen::Vector2d half(0.01 + 0.4 * t_d(rng), 0.01 + 0.4 * t_d(rng));
  p.cop_min = c - half;
  p.cop_max = c + half;
  return p;
}

TEST(StepQp, RandomInstancesSatisfyKktAndMatchEnumeration) {
  std::mt19937_64 rng(20261213);
  StepQp warm;  // re-used across instances: exercises the warm-start path
  int active_counts[4] = {0, 0, 0, 0};
  int warm_hits = 0;
  constexpr int kInstances = 20000;
  for (int n = 0; n < kInstances; ++n) {
    const StepQpProblem p = random_problem(rng);
    StepQpSolution s;
    warm.solve(p, s);
    StepQp cold;
    StepQpSolution sc;
    cold.solve(p, sc);
    ASSERT_EQ(s.status, QpStatus::kOptimal);
    warm_hits += s.warm_start_hit;
    const Kkt k = kkt(p, s);
    ASSERT_LE(k.feasibility, 0.0) << "instance " << n;
    ASSERT_LT(k.stationarity, 1e-9) << "instance " << n;
    ASSERT_LT(s.equality_residual, 1e-12);
    const Reference ref = enumerate(p);
    ASSERT_TRUE(ref.found) << "instance " << n;
    EXPECT_NEAR(s.cop.x(), ref.z(0), 1e-9) << "instance " << n;
    EXPECT_NEAR(s.cop.y(), ref.z(1), 1e-9) << "instance " << n;
    EXPECT_NEAR(s.sigma, ref.z(2), 1e-9 * std::max(1.0, ref.z(2))) << "instance " << n;
    EXPECT_NEAR(s.offset.x(), ref.z(3), 1e-9) << "instance " << n;
    EXPECT_NEAR(s.offset.y(), ref.z(4), 1e-9) << "instance " << n;
    // warm and cold starts give the same optimum
    EXPECT_NEAR(s.sigma, sc.sigma, 1e-12 * std::max(1.0, sc.sigma));
    EXPECT_NEAR((s.cop - sc.cop).norm(), 0.0, 1e-12);
    int n_active = 0;
    for (const auto a : s.active) n_active += a != BoundState::kFree;
    ++active_counts[n_active];
  }
  // the generator covers every number of active bounds
  for (int c : active_counts) EXPECT_GT(c, kInstances / 50);
  RecordProperty("warm_start_hits", warm_hits);
}

TEST(StepQp, WarmStartHitsOnASlowlyChangingProblem) {
  std::mt19937_64 rng(7);
  StepQpProblem p = random_problem(rng);
  p.cop_min = {-10, -10};
  p.cop_max = {10, 10};
  StepQp qp;
  StepQpSolution s;
  qp.solve(p, s);
  EXPECT_FALSE(s.warm_start_hit);
  int hits = 0;
  for (int i = 0; i < 100; ++i) {
    p.xi0.x() += 1e-4;
    qp.solve(p, s);
    hits += s.warm_start_hit;
    EXPECT_LT(kkt(p, s).stationarity, 1e-9);
  }
  EXPECT_EQ(hits, 100);
}

// With no bound active the optimum is the weighted projection of the nominal point
// (c_nom, sigma_nom, gamma_nom) onto the plane of eq. DCMConstraint1:
// z* = z_n - W^-1 A' (A W^-1 A')^-1 (A z_n - b), W = diag(a1, a1, a3, a2, a2).
TEST(StepQp, UnconstrainedOptimumIsTheWeightedProjection) {
  std::mt19937_64 rng(11);
  int checked = 0;
  for (int n = 0; n < 400; ++n) {
    StepQpProblem p = random_problem(rng);
    p.cop_min = {-100, -100};
    p.cop_max = {100, 100};
    p.sigma_min = 1e-6;
    p.sigma_max = 1e6;
    Eigen::Matrix<double, 5, 1> zn;
    zn << p.cop_nominal, p.sigma_nominal, p.offset_nominal;
    Eigen::Matrix<double, 5, 1> winv;
    winv << 1 / p.weights.cop, 1 / p.weights.cop, 1 / p.weights.sigma, 1 / p.weights.offset,
        1 / p.weights.offset;
    Eigen::Matrix<double, 2, 5> A;
    A << 1, 0, p.cop0.x() - p.xi0.x(), 1, 0, 0, 1, p.cop0.y() - p.xi0.y(), 0, 1;
    const Eigen::Matrix<double, 5, 2> wa = winv.asDiagonal() * A.transpose();
    const Eigen::Matrix2d m = A * wa;
    const Eigen::Matrix<double, 5, 1> z = zn - wa * m.inverse() * (A * zn - p.cop0);
    if (z(2) <= p.sigma_min) continue;  // sigma > 0 is a bound of its own: not this case
    ++checked;
    StepQp qp;
    StepQpSolution s;
    qp.solve(p, s);
    ASSERT_EQ(s.status, QpStatus::kOptimal);
    for (const auto a : s.active) EXPECT_EQ(a, BoundState::kFree);
    EXPECT_NEAR(s.cop.x(), z(0), 1e-10);
    EXPECT_NEAR(s.cop.y(), z(1), 1e-10);
    EXPECT_NEAR(s.sigma, z(2), 1e-10 * std::max(1.0, z(2)));
    EXPECT_NEAR(s.offset.x(), z(3), 1e-10);
    EXPECT_NEAR(s.offset.y(), z(4), 1e-10);
  }
  EXPECT_GT(checked, 200);
}

TEST(StepQp, HandCheckedCaseWithNoBoundActive) {
  // xi0 = cop0: the DCM is already captured, sigma is free of the offset term, so the optimum is
  // the nominal duration; with cop_nom = cop0 + gamma stuff the CoP is the a1/a2 weighted mean of
  // c_nom and cop0 - gamma_nom.
  StepQpProblem p;
  p.xi0 = {0.0, 0.0};
  p.cop0 = {0.0, 0.0};
  p.weights = {1.0, 3.0, 2.0};
  p.cop_nominal = {0.4, 0.0};
  p.offset_nominal = {0.0, 0.0};
  p.sigma_nominal = 4.0;
  p.cop_min = {-1, -1};
  p.cop_max = {1, 1};
  p.sigma_min = 1.0;
  p.sigma_max = 10.0;
  StepQp qp;
  StepQpSolution s;
  qp.solve(p, s);
  // gamma = -cop: J = 1 (c - 0.4)^2 + 3 c^2 -> c = 0.1
  EXPECT_NEAR(s.cop.x(), 0.1, 1e-15);
  EXPECT_NEAR(s.cop.y(), 0.0, 1e-15);
  EXPECT_NEAR(s.sigma, 4.0, 1e-15);
  EXPECT_NEAR(s.offset.x(), -0.1, 1e-15);
}

TEST(StepQp, HandCheckedCaseWithBoundsActive) {
  // the DCM runs away forward; the CoP is capped at 0.3 and sigma pinned at its minimum
  StepQpProblem p;
  p.xi0 = {0.2, 0.0};
  p.cop0 = {0.0, 0.0};
  p.weights = {1.0, 100.0, 0.01};
  p.cop_nominal = {0.3, 0.0};
  p.offset_nominal = {0.0, 0.0};
  p.sigma_nominal = 4.0;
  p.cop_min = {-0.3, -0.3};
  p.cop_max = {0.3, 0.3};
  p.sigma_min = 2.0;
  p.sigma_max = 10.0;
  StepQp qp;
  StepQpSolution s;
  qp.solve(p, s);
  EXPECT_EQ(s.active[0], BoundState::kUpper);
  EXPECT_EQ(s.active[2], BoundState::kLower);
  EXPECT_DOUBLE_EQ(s.cop.x(), 0.3);
  EXPECT_DOUBLE_EQ(s.sigma, 2.0);
  // gamma = xi_T - cop_T = 0.2 * 2 - 0.3
  EXPECT_NEAR(s.offset.x(), 0.1, 1e-15);
}

StepQpProblem valid_problem() {
  StepQpProblem p;
  p.xi0 = {0.15, 0.0};
  p.cop0 = {0.05, -0.09};
  p.weights = {1, 1, 1};
  p.cop_nominal = {0.35, 0.09};
  p.sigma_nominal = 4.0;
  p.cop_min = {-0.25, 0.03};
  p.cop_max = {0.65, 0.41};
  p.sigma_min = 2.5;
  p.sigma_max = 13.0;
  return p;
}

void expect_finite(const StepQpSolution& s) {
  EXPECT_TRUE(s.cop.allFinite());
  EXPECT_TRUE(s.offset.allFinite());
  EXPECT_TRUE(std::isfinite(s.sigma));
  EXPECT_GT(s.sigma, 0.0);
}

TEST(StepQp, InvalidInputWithoutHistoryFallsBackToClampedNominal) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    const char* name;
    void (*edit)(StepQpProblem&);
    QpInputError error;
  };
  const Case cases[] = {
      {"nan dcm", [](StepQpProblem& p) { p.xi0.x() = std::numeric_limits<double>::quiet_NaN(); },
       QpInputError::kNonFinite},
      {"inf bound",
       [](StepQpProblem& p) { p.cop_max.y() = std::numeric_limits<double>::infinity(); },
       QpInputError::kNonFinite},
      {"zero weight", [](StepQpProblem& p) { p.weights.cop = 0.0; },
       QpInputError::kNonPositiveWeight},
      {"negative weight", [](StepQpProblem& p) { p.weights.sigma = -1.0; },
       QpInputError::kNonPositiveWeight},
      {"inverted cop", [](StepQpProblem& p) { std::swap(p.cop_min.x(), p.cop_max.x()); },
       QpInputError::kInvertedCopBounds},
      {"inverted sigma", [](StepQpProblem& p) { std::swap(p.sigma_min, p.sigma_max); },
       QpInputError::kInvertedSigmaBounds},
      {"zero sigma", [](StepQpProblem& p) { p.sigma_min = 0.0; }, QpInputError::kNonPositiveSigma},
  };
  (void)nan;
  for (const auto& c : cases) {
    StepQpProblem p = valid_problem();
    c.edit(p);
    StepQp qp;
    StepQpSolution s;
    qp.solve(p, s);
    EXPECT_EQ(s.input_error, c.error) << c.name;
    expect_finite(s);
    if (c.error == QpInputError::kInvertedCopBounds || c.error == QpInputError::kNonFinite) {
      EXPECT_NE(s.status, QpStatus::kOptimal) << c.name;
    } else {
      EXPECT_EQ(s.status, QpStatus::kInvalidNominal) << c.name;
      EXPECT_DOUBLE_EQ(s.sigma, p.sigma_nominal) << c.name;
      EXPECT_TRUE(s.cop.isApprox(p.cop_nominal.cwiseMax(p.cop_min).cwiseMin(p.cop_max))) << c.name;
    }
  }
}

TEST(StepQp, InvalidInputKeepsTheLastValidPlan) {
  StepQp qp;
  StepQpSolution good, s;
  qp.solve(valid_problem(), good);
  ASSERT_EQ(good.status, QpStatus::kOptimal);
  StepQpProblem bad = valid_problem();
  bad.xi0.y() = std::numeric_limits<double>::infinity();
  qp.solve(bad, s);
  EXPECT_EQ(s.status, QpStatus::kInvalidKeptLast);
  EXPECT_EQ(s.input_error, QpInputError::kNonFinite);
  EXPECT_EQ(s.cop, good.cop);
  EXPECT_EQ(s.sigma, good.sigma);
  // and a valid problem afterwards is solved normally
  qp.solve(valid_problem(), s);
  EXPECT_EQ(s.status, QpStatus::kOptimal);
}

TEST(StepQp, EverythingNonFiniteGivesTheSafeFallback) {
  StepQpProblem p;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  p.xi0 = {nan, nan};
  p.cop0 = {0.1, -0.1};
  p.cop_nominal = {nan, 0.0};
  p.sigma_nominal = nan;
  StepQp qp;
  StepQpSolution s;
  qp.solve(p, s);
  EXPECT_EQ(s.status, QpStatus::kInvalidSafe);
  EXPECT_EQ(s.cop, p.cop0);
  EXPECT_EQ(s.sigma, 1.0);
  expect_finite(s);
}

TEST(StepPlanner, SigmaBoundsShrinkWithTheRemainingTime) {
  const double w = 3.2;
  const SigmaBounds b0 = remaining_sigma_bounds(w, 0.45, 0.3, 0.8, 0.0, 0.0);
  EXPECT_NEAR(b0.min, std::exp(w * 0.3), 1e-12);
  EXPECT_NEAR(b0.max, std::exp(w * 0.8), 1e-12);
  EXPECT_NEAR(b0.nominal, std::exp(w * 0.45), 1e-12);
  const SigmaBounds b1 = remaining_sigma_bounds(w, 0.45, 0.3, 0.8, 0.2, 0.0);
  EXPECT_NEAR(b1.min, std::exp(w * 0.1), 1e-12);
  EXPECT_NEAR(b1.max, std::exp(w * 0.6), 1e-12);
  EXPECT_NEAR(b1.nominal, std::exp(w * 0.25), 1e-12);
  // past T_min the lower bound is e^0 = 1 unless a minimum remaining time is asked for
  const SigmaBounds b2 = remaining_sigma_bounds(w, 0.45, 0.3, 0.8, 0.5, 0.0);
  EXPECT_DOUBLE_EQ(b2.min, 1.0);
  EXPECT_DOUBLE_EQ(b2.nominal, 1.0);
  const SigmaBounds b3 = remaining_sigma_bounds(w, 0.45, 0.3, 0.8, 0.5, 0.1);
  EXPECT_NEAR(b3.min, std::exp(w * 0.1), 1e-12);
  // past T_max the bounds meet instead of inverting
  const SigmaBounds b4 = remaining_sigma_bounds(w, 0.45, 0.3, 0.8, 0.9, 0.05);
  EXPECT_NEAR(b4.min, std::exp(w * 0.05), 1e-12);
  EXPECT_DOUBLE_EQ(b4.max, b4.min);
  EXPECT_NEAR(step_duration_from_sigma(w, b1.max, 0.2), 0.8, 1e-12);
}

ControllerConfig shipped_config() {
  return load_controller_config(std::string(EXO_MODELS_DIR) + "/controller.yaml");
}

TEST(StepPlanner, LateralPushPicksTheLateralLegAndALateralStep) {
  const ControllerConfig c = shipped_config();
  for (const double sign : {1.0, -1.0}) {
    const auto plan = plan_standing_push(c, c.step.weights, {0.0, sign * 0.4});
    ASSERT_EQ(plan.solution.status, QpStatus::kOptimal);
    EXPECT_EQ(plan.context.swing_leg, sign > 0 ? Leg::kLeft : Leg::kRight);
    const Eigen::Vector2d step = plan.solution.cop - plan.context.swing_start_m;
    EXPECT_GT(sign * step.y(), 0.15) << "a side step of a useful width";
    EXPECT_LT(std::abs(step.x()), 0.02) << "no forward component for a pure side push";
    EXPECT_GT(sign * (plan.solution.cop.y() - plan.context.stance_centre_m.y()),
              c.step.min_width_m);
  }
}

// The person steps with the far leg because the near one carries the body (a crossover): with
// step.crossover the far leg's target crosses in front of the stance foot toward the fall; the
// paper's bounds keep it on its own side, inward at the minimum width.
TEST(StepPlanner, ACrossoverStepGoesInFrontOfTheStanceFootTowardTheFall) {
  for (const bool crossover : {true, false}) {
    ControllerConfig c = shipped_config();
    c.step.crossover = crossover;
    const auto feet = standing_foot_centres(c);
    StepContext ctx;
    ctx.swing_leg = Leg::kRight;  // the far leg of a push to the left
    ctx.stance_centre_m = feet[0];
    ctx.swing_start_m = feet[1];
    ctx.support_centre_m = 0.5 * (feet[0] + feet[1]);
    ctx.dcm_m = feet[0] + Eigen::Vector2d(0.05, 0.12);  // beyond the left foot, to the left
    const StepQpProblem p = make_step_problem(c.step, 3.3, ctx);
    StepQp qp;
    StepQpSolution sol;
    qp.solve(p, sol);
    ASSERT_EQ(sol.status, QpStatus::kOptimal);
    if (crossover) {
      EXPECT_GT(sol.cop.y(), feet[0].y()) << "beyond the stance foot, toward the fall";
      EXPECT_GE(sol.cop.x(), feet[0].x() + c.step.crossover_ahead_m - 1e-9) << "in front of it";
    } else {
      EXPECT_NEAR(sol.cop.y(), feet[0].y() - c.step.min_width_m, 1e-6) << "inward, at the bound";
    }
  }
}

TEST(StepPlanner, ForwardPushStepsForwardFurtherForAStrongerPush) {
  const ControllerConfig c = shipped_config();
  const auto weak = plan_standing_push(c, c.step.weights, {0.3, 0.0});
  const auto strong = plan_standing_push(c, c.step.weights, {0.6, 0.0});
  EXPECT_GT(weak.solution.cop.x(), weak.context.swing_start_m.x() + 0.1);
  EXPECT_GT(strong.solution.cop.x(), weak.solution.cop.x());
}

TEST(StepPlanner, PresetW3GivesShorterStepsAndLongerDurationsThanW1) {
  const ControllerConfig c = shipped_config();
  for (const double v : {0.3, 0.45, 0.6}) {
    const auto w1 = plan_standing_push(c, find_weight_preset(c.step, "w1"), {v, 0.0});
    const auto w2 = plan_standing_push(c, find_weight_preset(c.step, "w2"), {v, 0.0});
    const auto w3 = plan_standing_push(c, find_weight_preset(c.step, "w3"), {v, 0.0});
    const double l1 = (w1.solution.cop - w1.context.swing_start_m).norm();
    const double l2 = (w2.solution.cop - w2.context.swing_start_m).norm();
    const double l3 = (w3.solution.cop - w3.context.swing_start_m).norm();
    EXPECT_LT(l3, l2 - 0.05) << "v=" << v;
    EXPECT_LE(l2, l1 + 1e-12) << "v=" << v;  // both may reach the forward bound
    EXPECT_GT(w3.duration_s, w1.duration_s + 0.01) << "v=" << v;
    EXPECT_GT(w3.duration_s, w2.duration_s) << "v=" << v;
    // w1 chases the DCM offset: along the push it ends far closer to capture than w3
    EXPECT_LT(std::abs(w1.solution.offset.x()), 0.5 * std::abs(w3.solution.offset.x()))
        << "v=" << v;
  }
}

}  // namespace
}  // namespace exo::controller
