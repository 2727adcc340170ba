// sim/include/exo/sim/human/human.hpp
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include "exo/sim/human/balance.hpp"
#include "exo/sim/human/params.hpp"
#include "exo/sim/human/statics.hpp"
#include "exo/sim/human/stepping.hpp"
#include "exo/sim/joint_damper.hpp"
#include "exo/sim/models.hpp"
#include "exo/sim/multibody.hpp"

namespace exo::sim::human {

inline constexpr int kJoints = 12;  ///< per leg (left, then right): the six JointGroup joints
using JointVec = std::array<double, kJoints>;

/// What the body senses at one control tick, undelayed (the human delays it).
struct Senses {
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();  ///< of everything the person carries
  Eigen::Vector3d com_velocity_mps = Eigen::Vector3d::Zero();
  std::array<double, 2> foot_load_n{};  ///< vertical ground force under each foot
  /// the force each thigh cuff puts on the human thigh (zero without an exoskeleton)
  std::array<Eigen::Vector3d, 2> thigh_cuff_force_n{};
  bool exo = false;
};

/// Fixed-size delay line of samples taken once per control tick.
template <class T>
class DelayLine {
 public:
  DelayLine(int length, const T& initial)
      : buffer_(static_cast<std::size_t>(length < 0 ? 1 : length + 1), initial) {}
  void push(const T& v) noexcept {
    head_ = (head_ + 1) % buffer_.size();
    buffer_[head_] = v;
  }
  void fill(const T& v) {
    for (T& b : buffer_) b = v;
  }
  [[nodiscard]] const T& delayed() const noexcept { return buffer_[(head_ + 1) % buffer_.size()]; }
  /// Visits the samples from the oldest (the delayed one) to the newest.
  template <class F>
  void oldest_first(F&& f) const {
    for (std::size_t k = 1; k <= buffer_.size(); ++k) f(buffer_[(head_ + k) % buffer_.size()]);
  }

 private:
  std::vector<T> buffer_;
  std::size_t head_ = 0;
};

/// The virtual human, version 2 (HUMAN_MODEL.md): its muscles (intrinsic impedance plus a
/// delayed, activation-filtered, strength-limited active torque), the balance layer that holds
/// any two-foot stance (B1-B4) and the stepping state machine (B5). Built on the human multibody;
/// allocates nothing after construction.
class Human {
 public:
  /// seed: of the sway (motor noise), from the scenario's seed
  Human(const HumanParams& params, const Subject& subject, World& world, MultiBody& body,
        double control_dt_s, std::uint64_t seed);

  /// Puts the body standing over the stance: feet flat (0.1 mm into the ground), legs by inverse
  /// kinematics, the CoM over the middle of the foot line, trunk upright. Zero velocities.
  void stand(const Stance& stance);
  /// The person carries system_mass_kg in all (with an exoskeleton: its mass too) and its legs
  /// carry extra_leg_mass_kg per segment (thigh, shank, foot: an exoskeleton's legs). Restarts
  /// the delay lines from the present pose; call after stand() and after the exo is in place.
  void carry(double system_mass_kg, const std::array<double, kLegSegments>& extra_leg_mass_kg,
             const Senses& now);
  /// Balance only, no stepping (the settling before t = 0). When it ends, the feet are held
  /// where they settled.
  void set_settling(bool settling) noexcept;

  /// One control tick: delays, stepping, balance, references, activation.
  void control(double time_s, const Senses& senses) noexcept;
  /// One physics substep: the muscle torques (intrinsic + active, strength-limited, plus the
  /// passive range-of-motion springs) onto the body; adds them to the tick's mean.
  void apply_muscles(int substeps) noexcept;
  /// After the physics substep: adds what the implicit dampers applied in it to the tick's mean
  /// (HumanParams::implicit_damping; nothing otherwise).
  void after_substep(int substeps) noexcept;

  /// Test hook (T4): a weight shift until the right foot carries alpha (0..1) of the load: the
  /// CoM reference moves (0.25 m/s) to where that share holds statically, then the distribution
  /// keeps the share at alpha; nullopt: free.
  void set_load_share(std::optional<double> alpha) noexcept { load_share_ = alpha; }

  [[nodiscard]] const JointVec& muscle_torque_nm() const noexcept { return muscle_mean_; }
  /// The joint references of the intrinsic impedance (the posture the springs pull to), rad.
  [[nodiscard]] const JointVec& references_rad() const noexcept { return q_ref_; }
  /// The pelvis target of the standing posture (B1), world.
  [[nodiscard]] const Eigen::Vector3d& pelvis_target() const noexcept { return pelvis_target_; }
  /// Where a planted foot is held (its ankle, world; z at the ankle height).
  [[nodiscard]] const Eigen::Vector3d& held_ankle(int foot) const noexcept {
    return held_[foot].ankle;
  }
  [[nodiscard]] const JointVec& active_torque_nm() const noexcept { return u_cns_; }
  [[nodiscard]] Phase phase() const noexcept { return stepping_.phase(); }
  [[nodiscard]] int swing_leg() const noexcept { return stepping_.swing_leg(); }
  [[nodiscard]] const Eigen::Vector2d& step_target() const noexcept { return stepping_.target(); }
  [[nodiscard]] const Stepping& stepping() const noexcept { return stepping_; }
  [[nodiscard]] const BalanceOutput& balance() const noexcept { return balance_out_; }
  [[nodiscard]] const Eigen::Vector2d& com_ref() const noexcept { return com_ref_; }
  /// whether a commanded weight shift has arrived (its CoM reference where the share holds)
  [[nodiscard]] bool load_share_reached() const noexcept;
  /// A foot's ankle (the foot link's origin), world.
  [[nodiscard]] Eigen::Vector3d ankle(int foot) const {
    return body_.link_pose(foot_link_[foot]).translation();
  }
  /// Sole centre of a foot (a quarter foot length ahead of the ankle), world.
  [[nodiscard]] Eigen::Vector2d foot_centre(int foot) const;
  [[nodiscard]] const Anthropometry& anthropometry() const noexcept { return anthro_; }
  /// One leg's joints and segments now (what the statics use).
  [[nodiscard]] LegFrames leg_frames(int leg) const noexcept;
  [[nodiscard]] int foot_link(int foot) const noexcept { return foot_link_[foot]; }
  [[nodiscard]] int pelvis_link() const noexcept { return pelvis_; }
  [[nodiscard]] int joint_link(int joint) const noexcept { return joint_link_[joint]; }
  [[nodiscard]] double system_mass_kg() const noexcept { return mass_; }

 private:
  struct Held {  ///< a planted foot: where its ankle is held, and its heading
    Eigen::Vector3d ankle = Eigen::Vector3d::Zero();
    double yaw = 0.0;
  };
  [[nodiscard]] Sole sole_at(const Held& h) const noexcept;
  [[nodiscard]] Held held_now(int foot) const noexcept;
  [[nodiscard]] Eigen::Vector2d anchor(const Held& h) const noexcept;
  [[nodiscard]] int exo_cue(const Senses& s, const Eigen::Vector2d& dcm) const noexcept;
  /// the posture of B1 for both legs on their held feet (pressed press_m into the ground): the
  /// pelvis upright over com_ref_ less its offset, as high as both feet reach with the standing
  /// knee flexion; returns that pelvis pose
  Eigen::Isometry3d posture_target(JointVec& q, double press_m) const noexcept;
  /// one leg's references that put its ankle at a world point, sole level, for the pelvis now
  void leg_to(int leg, const Eigen::Vector3d& ankle_world, JointVec& q) const noexcept;
  /// a planted leg's references for a pelvis pose: its foot flat where it is held (pressed press_m
  /// into the ground), its heading kept by the hip rotation
  void planted_from(const Eigen::Isometry3d& pelvis, int leg, const Held& held, double press_m,
                    JointVec& q) const noexcept;
  /// ... for a given pelvis pose
  void leg_from(const Eigen::Isometry3d& pelvis, int leg, const Eigen::Vector3d& ankle_world,
                JointVec& q) const noexcept;
  void lunge(double s) noexcept;
  void on_events(const StepEvents& ev, const Eigen::Vector2d& dcm) noexcept;
  /// The body now as the CNS predicts it (its internal model): the delayed CoM run on over the
  /// delay as a linear inverted pendulum on the CMPs it commanded since (HUMAN_MODEL.md B2).
  [[nodiscard]] SensedBody predicted(const SensedBody& delayed, double omega) const noexcept;

  HumanParams p_;
  Anthropometry anthro_{};
  double body_scale_ = 1.0;  ///< mass x height relative to the reference subject
  double dt_ = 1e-3;
  MultiBody& body_;
  int pelvis_ = -1;
  std::array<int, kJoints> joint_link_{};
  std::array<JointDamper*, kJoints> damper_{};  ///< the world's (implicit_damping), else null
  std::array<int, 2> foot_link_{};
  std::array<std::array<int, kLegSegments>, 2> segment_link_{};
  std::array<double, kLegSegments> extra_leg_mass_{};
  double mass_ = 0.0;
  bool settling_ = true;

  DelayLine<JointVec> q_delay_, qd_delay_;
  DelayLine<SensedBody> cns_delay_;
  DelayLine<std::array<double, 2>> load_delay_;
  DelayLine<Eigen::Vector2d> cmp_history_;  ///< the CMPs commanded over the CNS delay
  JointVec q_ref_{}, q_ref_prev_{}, qd_ref_{}, activation_{}, u_cns_{}, muscle_mean_{};
  double cocontraction_ = 1.0;
  std::array<double, 2> unloaded_{};  ///< how unloaded each planted foot is (0..1, filtered)
  bool first_tick_ = true;

  Stepping stepping_;
  Balance balance_;
  BalanceOutput balance_out_;
  std::array<Held, 2> held_{};
  Eigen::Vector2d com_ref_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d pelvis_offset_ = Eigen::Vector2d::Zero();  ///< CoM - pelvis, horizontal
  Eigen::Vector3d swing_ankle0_ = Eigen::Vector3d::Zero();
  std::array<double, kLegJoints> lunge_q0_{};
  double lunge_dk_ = 0.0;
  bool swing_contact_ = false;
  Eigen::Vector3d pelvis_target_ =
      Eigen::Vector3d::Zero();  ///< the swing foot has touched the ground
  std::optional<double> load_share_;
  std::mt19937_64 sway_rng_;
  std::normal_distribution<double> sway_normal_{0.0, 1.0};
  Eigen::Vector2d sway_ = Eigen::Vector2d::Zero();  ///< the CMP's motor noise now, m
};

}  // namespace exo::sim::human
