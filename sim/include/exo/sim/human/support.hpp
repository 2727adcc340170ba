// sim/include/exo/sim/human/support.hpp
#pragma once
#include <Eigen/Core>
#include <array>

namespace exo::sim::human {

/// A sole on the ground: a rectangle of the foot's heading, world frame, m.
struct Sole {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double yaw_rad = 0.0;             ///< heading of the foot's long axis
  Eigen::Vector2d half{0.1, 0.04};  ///< half length, half width (> 0)

  [[nodiscard]] Eigen::Vector2d axis() const noexcept;  ///< unit vector along the foot
  /// The sole with each half size reduced by margin (never below 1 mm).
  [[nodiscard]] Sole shrunk(double margin_m) const noexcept;
  [[nodiscard]] bool contains(const Eigen::Vector2d& p) const noexcept;
  /// The point of the sole nearest to p (p itself when inside).
  [[nodiscard]] Eigen::Vector2d project(const Eigen::Vector2d& p) const noexcept;
  /// The corners, counter-clockwise.
  [[nodiscard]] std::array<Eigen::Vector2d, 4> corners() const noexcept;
};

/// A convex support polygon: the convex hull of one or two soles (HUMAN_MODEL.md B1), at most 8
/// vertices, counter-clockwise. Fixed size: building and querying it allocates nothing.
class SupportPolygon {
 public:
  SupportPolygon() = default;
  /// The hull of `count` (1 or 2) soles, each shrunk by margin_m first.
  static SupportPolygon of(const Sole* soles, int count, double margin_m) noexcept;

  [[nodiscard]] bool contains(const Eigen::Vector2d& p) const noexcept;
  /// The point of the polygon nearest to p (p itself when inside).
  [[nodiscard]] Eigen::Vector2d project(const Eigen::Vector2d& p) const noexcept;
  /// Distance to the boundary: negative inside, positive outside, m.
  [[nodiscard]] double signed_distance(const Eigen::Vector2d& p) const noexcept;
  [[nodiscard]] double area() const noexcept;
  [[nodiscard]] int size() const noexcept { return size_; }
  [[nodiscard]] const Eigen::Vector2d& vertex(int i) const noexcept { return v_[i]; }

 private:
  std::array<Eigen::Vector2d, 8> v_{};
  int size_ = 0;
};

/// One foot's part of a ground wrench: its share of the vertical load and its CoP, world.
struct FootShare {
  double share = 0.0;  ///< fraction of the total vertical force, 0..1
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();
};

/// The load/unload and ankle mechanisms of two-foot stance (Winter 1996; Kajita et al. 2010's
/// distributor): a net CoP target p splits into the feet's shares by its position along the line
/// between the anchors a0 -> a1 (share of foot 1 = alpha), with the same offset across that line
/// at both feet; beyond an anchor along the line the rest goes into that foot's CoP. max_share
/// caps a foot's share (a foot being unloaded before a step, or loaded after one); each CoP is
/// held inside its sole. Returns the net CoP achieved (p when nothing saturates).
Eigen::Vector2d distribute(const std::array<Sole, 2>& soles,
                           const std::array<Eigen::Vector2d, 2>& anchors, const Eigen::Vector2d& p,
                           const std::array<double, 2>& max_share,
                           std::array<FootShare, 2>& out) noexcept;

}  // namespace exo::sim::human
