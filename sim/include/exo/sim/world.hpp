// sim/include/exo/sim/world.hpp
#pragma once
#include <btBulletDynamicsCommon.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

namespace exo::sim {

/// Collision groups: everything collides with the ground only (human and exo overlap in space and
/// are coupled by the cuffs, not by contact).
inline constexpr int kGroupGround = 1;
inline constexpr int kGroupHuman = 2;
inline constexpr int kGroupExo = 4;

struct WorldParams {
  double gravity_m_per_s2 = 9.81;
  double ground_friction = 1.0;
  int solver_iterations = 10;
  bool ground = true;
  /// Static friction holds a contact where it was made: Bullet's friction anchors keep the point
  /// while its friction stays inside the Coulomb cone and pull back the slip of each step. Without
  /// them the iterative solver leaves a little slip every step and planted feet creep.
  bool friction_anchors = true;
};

/// One Bullet multibody world (double precision) with a ground plane at z = 0.
class World {
 public:
  explicit World(const WorldParams& params = {});
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// One physics step of dt seconds (forces and torques added before it apply to it only).
  void step(double dt_s);

  [[nodiscard]] btMultiBodyDynamicsWorld& bullet() { return *world_; }
  [[nodiscard]] const WorldParams& params() const { return params_; }

  /// Keeps a shape alive as long as the world.
  btCollisionShape* own(std::unique_ptr<btCollisionShape> shape);
  btMultiBodyLinkCollider* own(std::unique_ptr<btMultiBodyLinkCollider> collider);
  btMultiBody* own(std::unique_ptr<btMultiBody> body);
  /// Adds the constraint to the world and keeps it until the world goes.
  btMultiBodyConstraint* own(std::unique_ptr<btMultiBodyConstraint> constraint);

 private:
  WorldParams params_;
  std::unique_ptr<btDefaultCollisionConfiguration> config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btDbvtBroadphase> broadphase_;
  std::unique_ptr<btMultiBodyConstraintSolver> solver_;
  std::unique_ptr<btMultiBodyDynamicsWorld> world_;
  std::unique_ptr<btCollisionShape> ground_shape_;
  std::unique_ptr<btCollisionObject> ground_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders_;
  std::vector<std::unique_ptr<btMultiBody>> bodies_;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints_;
};

inline Eigen::Vector3d to_eigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
inline btVector3 to_bt(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
inline Eigen::Matrix3d to_eigen(const btMatrix3x3& m) {
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = m[r][c];
  return out;
}

}  // namespace exo::sim
