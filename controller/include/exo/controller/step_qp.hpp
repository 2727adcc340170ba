// controller/include/exo/controller/step_qp.hpp
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>

namespace exo::controller {

/// Weights of the step cost (eq. costStep): alpha1 (next CoP), alpha2 (DCM offset),
/// alpha3 (sigma). All must be finite and > 0.
struct StepWeights {
  double cop = 1.0;     ///< alpha1, 1/m^2
  double offset = 1.0;  ///< alpha2, 1/m^2
  double sigma = 1.0;   ///< alpha3, dimensionless
};

/// One step-adaptation problem (paper Sec. II-C). Horizontal world frame, m.
/// Variables: cop_T (2), sigma = e^{omega T_remaining} (1), gamma_T (2);
/// equality eq. DCMConstraint1: gamma_T + cop_T + (cop0 - xi0) sigma = cop0;
/// bounds cop_min <= cop_T <= cop_max, sigma_min <= sigma <= sigma_max; gamma_T free.
struct StepQpProblem {
  Eigen::Vector2d xi0 = Eigen::Vector2d::Zero();   ///< current DCM
  Eigen::Vector2d cop0 = Eigen::Vector2d::Zero();  ///< current CoP (stance foot)
  StepWeights weights;
  Eigen::Vector2d cop_nominal = Eigen::Vector2d::Zero();     ///< cop_{T,nom}
  Eigen::Vector2d offset_nominal = Eigen::Vector2d::Zero();  ///< gamma_nom
  double sigma_nominal = 1.0;                                ///< e^{omega T_nom}
  Eigen::Vector2d cop_min = Eigen::Vector2d::Zero();
  Eigen::Vector2d cop_max = Eigen::Vector2d::Zero();
  double sigma_min = 1.0;  ///< > 0
  double sigma_max = 1.0;  ///< >= sigma_min
};

/// Which bound a variable sits on.
enum class BoundState : std::uint8_t { kFree = 0, kLower = 1, kUpper = 2 };

/// Active set over the three reduced variables (cop_x, cop_y, sigma).
using ActiveSet = std::array<BoundState, 3>;

enum class QpStatus : std::uint8_t {
  kOptimal = 0,          ///< exact optimum of a valid problem
  kInvalidKeptLast = 1,  ///< invalid input: the last valid plan was returned
  kInvalidNominal = 2,   ///< invalid input, no valid plan yet: nominal (clamped) returned
  kInvalidSafe = 3,      ///< invalid input and unusable nominal: the CoP stays at cop0, sigma 1
};

[[nodiscard]] const char* to_string(QpStatus status) noexcept;

/// What the solver says about an invalid problem (first problem found).
enum class QpInputError : std::uint8_t {
  kNone = 0,
  kNonFinite,
  kNonPositiveWeight,
  kInvertedCopBounds,
  kInvertedSigmaBounds,
  kNonPositiveSigma,
};

[[nodiscard]] const char* to_string(QpInputError error) noexcept;

struct StepQpSolution {
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();     ///< cop_T, m
  double sigma = 1.0;                                ///< e^{omega T_remaining}
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  ///< gamma_T, m
  QpStatus status = QpStatus::kInvalidSafe;
  QpInputError input_error = QpInputError::kNone;
  ActiveSet active{};              ///< bound state of cop_x, cop_y, sigma
  double equality_residual = 0.0;  ///< max-norm of eq. DCMConstraint1, m
  bool warm_start_hit = false;     ///< the previous active set was optimal
};

/// First problem with the input, or kNone.
[[nodiscard]] QpInputError validate(const StepQpProblem& problem) noexcept;

/// Cost J of eq. costStep at a point (gamma_T given explicitly). For tests and reports.
[[nodiscard]] double step_cost(const StepQpProblem& problem, const Eigen::Vector2d& cop,
                               double sigma, const Eigen::Vector2d& offset) noexcept;

/// Exact solver for the step-adaptation QP. gamma_T is eliminated through the equality, leaving
/// a strictly convex 3-variable box-constrained QP. Given sigma, the two CoP coordinates decouple
/// and are clamped projections; the reduced cost in sigma is convex and piecewise quadratic with
/// at most four breakpoints, so its minimiser is found exactly. The last active set is tried
/// first (warm start) and accepted when it satisfies the KKT conditions.
/// Never allocates, never throws, never returns a non-finite value.
class StepQp {
 public:
  /// Solves and writes the solution. Invalid input gives a fallback and a non-kOptimal status.
  void solve(const StepQpProblem& problem, StepQpSolution& solution) noexcept;

  /// Forgets the warm start and the last valid plan (a new step begins).
  void reset() noexcept;

  [[nodiscard]] const ActiveSet& warm_active_set() const noexcept { return warm_; }

 private:
  ActiveSet warm_{};
  bool has_warm_ = false;
  bool has_last_valid_ = false;
  StepQpSolution last_valid_{};
};

}  // namespace exo::controller
