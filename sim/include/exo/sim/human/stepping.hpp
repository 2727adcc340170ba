// sim/include/exo/sim/human/stepping.hpp
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "exo/sim/human/params.hpp"
#include "exo/sim/human/support.hpp"

namespace exo::sim::human {

/// The stepping state machine's states (HUMAN_MODEL.md B5); the numbers are those of the logs.
enum class Phase : std::uint8_t {
  kStand = 0,       ///< both feet down, balance in the stance (B1-B4)
  kPrepare = 1,     ///< unloading the swing foot
  kSwing = 2,       ///< single support, the swing foot on its way
  kLoadAccept = 3,  ///< the new foot taking its share
};

/// What the state machine sees at one control tick (the CNS's delayed view).
struct StepInput {
  double time_s = 0.0;
  Eigen::Vector2d dcm = Eigen::Vector2d::Zero();
  Eigen::Vector2d com = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_velocity = Eigen::Vector2d::Zero();
  double omega = 3.3;
  std::array<Sole, 2> soles{};     ///< where the feet stand (or the swing foot is), full size
  std::array<double, 2> load_n{};  ///< the feet's loads as the load receptors report them
  double weight_n = 700.0;
  int cued_leg = -1;    ///< a leg the exoskeleton leads, or -1
  bool enabled = true;  ///< false while settling or with stepping off
};

/// What happened this tick.
struct StepEvents {
  bool decided = false;    ///< the capture test failed: a step is decided
  bool prepare = false;    ///< unloading began
  bool lift_off = false;   ///< the swing began
  bool touchdown = false;  ///< the swing foot landed
  bool stand = false;      ///< back to two-foot stance
};

/// Decides when to step, with which leg and where; paces prepare, swing and load acceptance.
/// A capture test with a CoP delay decides (Hof & Curtze 2016), with hysteresis; a second, third
/// and fourth step follow without any refractory time while the DCM is not captured.
class Stepping {
 public:
  Stepping(const HumanParams& params, double foot_length_m, double hip_half_width_m);

  StepEvents update(const StepInput& in) noexcept;

  [[nodiscard]] Phase phase() const noexcept { return phase_; }
  [[nodiscard]] int swing_leg() const noexcept { return swing_; }
  [[nodiscard]] int stance_leg() const noexcept { return swing_ < 0 ? -1 : 1 - swing_; }
  /// the swing foot's cap on its share of the load while it is unloaded (1 -> 0)
  [[nodiscard]] double unload_cap(double time_s) const noexcept;
  /// progress of the swing, 0 at lift-off, 1 at its planned end
  [[nodiscard]] double swing_progress(double time_s) const noexcept;
  /// the swing foot's target (sole centre), world
  [[nodiscard]] const Eigen::Vector2d& target() const noexcept { return target_; }
  /// the leg that lands (last touchdown), or -1
  [[nodiscard]] int landed_leg() const noexcept { return landed_; }
  [[nodiscard]] bool recovering() const noexcept { return recovering_; }
  [[nodiscard]] int steps_in_recovery() const noexcept { return steps_; }
  [[nodiscard]] int lifted_loaded() const noexcept { return lifted_loaded_; }
  /// touchdowns since construction, and the most in one recovery
  [[nodiscard]] int total_steps() const noexcept { return total_steps_; }
  [[nodiscard]] int most_steps_in_a_recovery() const noexcept { return most_steps_; }
  /// the smallest distance of the DCM outside the support shrunk by capture_margin_off_m at the
  /// start of a step (negative: a step began with the DCM inside it), m; +inf before any step
  [[nodiscard]] double least_start_distance_m() const noexcept { return least_start_distance_; }
  /// The capture test (0-step, with the CoP's delay): whether xi, run on from the CoP nearest to it
  /// for T_h, stays inside the support shrunk by margin_m.
  [[nodiscard]] bool captured(const StepInput& in, const std::array<bool, 2>& support,
                              double margin_m) const noexcept;

 private:
  [[nodiscard]] int choose_leg(const StepInput& in) const noexcept;
  void plan_target(const StepInput& in) noexcept;
  /// where the swing foot of leg would go (Hof's rule), and whether its reach limits it
  [[nodiscard]] Eigen::Vector2d target_for(const StepInput& in, int leg,
                                           bool& reach_limited) const noexcept;
  void start_prepare(const StepInput& in, StepEvents& ev) noexcept;

  HumanParams p_;
  double foot_length_;
  double hip_half_width_;
  Phase phase_ = Phase::kStand;
  int swing_ = -1;
  int landed_ = -1;
  bool deciding_ = false;
  bool recovering_ = false;
  bool reach_limited_ = false;
  int steps_ = 0;
  int lifted_loaded_ = 0;
  int loaded_for_ = 0;  ///< ticks the swing foot has carried load
  int total_steps_ = 0;
  int most_steps_ = 0;
  double least_start_distance_ = 1e9;
  double decided_at_ = 0.0;
  double phase_t0_ = 0.0;
  double captured_since_ = -1.0;
  Eigen::Vector2d lift_from_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d target_ = Eigen::Vector2d::Zero();
};

}  // namespace exo::sim::human
