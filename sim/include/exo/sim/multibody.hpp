// sim/include/exo/sim/multibody.hpp
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "exo/sim/end_stop.hpp"
#include "exo/sim/urdf_links.hpp"
#include "exo/sim/world.hpp"

namespace exo::sim {

struct BuildOptions {
  bool fixed_base = false;
  int collision_group = kGroupHuman;
  double friction = 1.0;
  /// enforce the URDF's revolute joint limits with Bullet joint-limit constraints (implicit).
  /// Bullet solves a constraint only in an island of colliders: a body without collision geometry
  /// gets a point collider on its base that touches nothing, and the limits name the island of
  /// the body's colliders (Bullet's own name their joint's link's and its parent's only)
  bool joint_limits = false;
  EndStopModel end_stops{};  ///< how the joint limits are solved (hard: Bullet's)
  /// touch the ground; false keeps the colliders in the world with an empty collision mask
  bool collides = true;
};

/// A URDF model built as one btMultiBody (Featherstone, revolute and fixed joints). Links are
/// numbered depth-first from the root (the base, index -1); every link frame is the URDF link frame
/// and the Bullet link is placed at its centre of mass.
class MultiBody {
 public:
  /// Parses URDF text (urdfdom) and adds the multibody to the world. source names the origin.
  MultiBody(World& world, const std::string& urdf_text, const std::string& source,
            const BuildOptions& options = {});

  [[nodiscard]] btMultiBody& bullet() { return *body_; }
  [[nodiscard]] const btMultiBody& bullet() const { return *body_; }

  /// Index of a link by URDF name (-1 for the root), throws ModelError when unknown.
  [[nodiscard]] int link(const std::string& name) const;
  /// Bullet link index of the child of a revolute joint, throws ModelError when unknown.
  [[nodiscard]] int joint(const std::string& name) const;
  [[nodiscard]] const std::vector<std::string>& joint_names() const { return joint_names_; }
  /// Every link's URDF name, the root first: link_names()[i + 1] is link i.
  [[nodiscard]] const std::vector<std::string>& link_names() const { return link_names_; }
  [[nodiscard]] const std::vector<int>& joint_links() const { return joint_links_; }
  /// The enforced joint limits (BuildOptions::joint_limits): each one's link and its count of
  /// steps at or beyond a bound.
  [[nodiscard]] const std::vector<std::pair<int, const EndStopCount*>>& end_stops() const {
    return end_stops_;
  }
  [[nodiscard]] double total_mass() const { return total_mass_; }

  /// Places the root link frame in the world and zeroes every velocity.
  void set_root_pose(const Eigen::Isometry3d& pose);
  void set_joint_position(int link, double q_rad);

  /// World pose of a URDF link frame (not the COM frame).
  [[nodiscard]] Eigen::Isometry3d link_pose(int link) const;
  /// World position of the link's centre of mass.
  [[nodiscard]] Eigen::Vector3d link_com(int link) const;
  /// Whole-body centre of mass, world.
  [[nodiscard]] Eigen::Vector3d com() const;
  /// Whole-body linear momentum / mass = CoM velocity, world.
  [[nodiscard]] Eigen::Vector3d com_velocity() const;
  /// Angular and linear velocity of the link's COM, world.
  void link_velocity(int link, Eigen::Vector3d& omega, Eigen::Vector3d& v_com) const;
  /// Velocity of a world point attached to the link.
  [[nodiscard]] Eigen::Vector3d point_velocity(int link, const Eigen::Vector3d& world_point) const;

  /// Force at a world point on a link plus a torque, both world, for the next step.
  void apply_wrench(int link, const Eigen::Vector3d& world_point, const Eigen::Vector3d& force,
                    const Eigen::Vector3d& torque);

  /// Adds a rotor's reflected inertia (armature, J_rotor x ratio^2) to a revolute joint: the
  /// joint's child link gains this inertia about the joint axis. Exact for the joint's own
  /// dynamics when the parent does not rotate about that axis; otherwise it also resists the
  /// parent's rotation, which for an exo hung on a 12 kg back module is small.
  void add_armature(int link, double inertia_kg_m2);

  [[nodiscard]] double link_mass(int link) const;
  /// Offset of the COM from the link frame, in the link frame.
  [[nodiscard]] const Eigen::Vector3d& com_offset(int link) const { return com_offset_[link + 1]; }

  /// Recomputes link transforms and velocities after the state changed (called by World users
  /// after each step).
  void update_kinematics();

 private:
  btMultiBody* body_ = nullptr;
  std::map<std::string, int> links_;
  std::map<std::string, int> joints_;
  std::vector<std::string> joint_names_;
  std::vector<std::string> link_names_;
  std::vector<int> joint_links_;
  std::vector<std::pair<int, const EndStopCount*>> end_stops_;
  std::vector<Eigen::Vector3d> com_offset_;  // per link + 1
  double total_mass_ = 0.0;
  mutable btAlignedObjectArray<btVector3> omega_, vel_;
  btAlignedObjectArray<btQuaternion> scratch_q_;
  btAlignedObjectArray<btVector3> scratch_v_;
};

}  // namespace exo::sim
