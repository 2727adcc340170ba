// apps/step_metrics.hpp: the steps a person took after a push, as the performance indicators
// of the Eurobench push-recovery protocols (step length, width and time, number of steps), and
// their files in the Eurobench YAML form (type: scalar | vector, value).
#pragma once
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <vector>

namespace exo::apps {

/// One landed step: a foot off the ground, then back on it (world frame, x forward).
struct LandedStep {
  int leg = 0;  ///< 0 left, 1 right
  double lift_off_s = 0.0;
  double touchdown_s = 0.0;
  Eigen::Vector2d landed_m = Eigen::Vector2d::Zero();
};

/// Per step taken after the perturbation, in order.
struct StepMetrics {
  double after_s = 0.0;  ///< the perturbation's start (steps lifting off before it are not counted)
  std::vector<double> length_m;  ///< landed foot ahead of the other foot (x; negative: behind)
  std::vector<double> width_m;   ///< lateral distance between the feet at touchdown (|y|)
  std::vector<double> time_s;    ///< from the previous touchdown (the first: from after_s)
};

/// The metrics of the steps lifting off at or after `after_s`; the feet start at feet0_m (left,
/// right) and each landed step moves its foot.
[[nodiscard]] StepMetrics step_metrics(const std::vector<LandedStep>& steps,
                                       const std::array<Eigen::Vector2d, 2>& feet0_m,
                                       double after_s);

/// Writes dir/pi_step_length.yaml, pi_step_width.yaml, pi_step_time.yaml (type: vector) and
/// pi_number_of_steps.yaml (type: scalar). Throws std::runtime_error when a file cannot be written.
void write_eurobench(const std::filesystem::path& dir, const StepMetrics& m);

}  // namespace exo::apps
