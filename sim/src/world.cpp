#include "exo/sim/world.hpp"

namespace exo::sim {

World::World(const WorldParams& params)
    : params_(params),
      config_(std::make_unique<btDefaultCollisionConfiguration>()),
      dispatcher_(std::make_unique<btCollisionDispatcher>(config_.get())),
      broadphase_(std::make_unique<btDbvtBroadphase>()),
      solver_(std::make_unique<btMultiBodyConstraintSolver>()),
      world_(std::make_unique<btMultiBodyDynamicsWorld>(dispatcher_.get(), broadphase_.get(),
                                                        solver_.get(), config_.get())) {
  world_->setGravity(btVector3(0, 0, -params.gravity_m_per_s2));
  world_->getSolverInfo().m_numIterations = params.solver_iterations;
  if (params.ground) {
    ground_shape_ = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0.0);
    ground_ = std::make_unique<btCollisionObject>();
    ground_->setCollisionShape(ground_shape_.get());
    ground_->setFriction(params.ground_friction);
    // no spinning (torsional) friction: a box sole touches the plane at up to four corners, whose
    // lateral friction already resists turning with their lever arms. Bullet 3.24's per-point
    // spinning friction (combined as spin_a x friction_b + spin_b x friction_a) would add a solver
    // row per point on top: the 1.0 shipped before 2026-12-18 made 1.027 m x the normal force per
    // point, a foot that could not turn (docs/human_model.md, "Torsional friction")
    ground_->setRestitution(0.0);
    // anchors on the ground's side mark every contact with it (Bullet flags a contact when either
    // object asks); measured without them (docs/human_model.md, "Static friction"): quiet
    // standing feet crept 2-5 mm a minute at 2 kHz and 4-9 mm at 1 kHz, where a box sole creeping
    // off a corner point also lost its whole load for a step
    if (params.friction_anchors)
      ground_->setCollisionFlags(ground_->getCollisionFlags() |
                                 btCollisionObject::CF_HAS_FRICTION_ANCHOR);
    world_->addCollisionObject(ground_.get(), kGroupGround, kGroupHuman | kGroupExo);
  }
}

World::~World() {
  for (auto& c : constraints_) world_->removeMultiBodyConstraint(c.get());
  for (auto& c : colliders_) world_->removeCollisionObject(c.get());
  for (auto& b : bodies_) world_->removeMultiBody(b.get());
  if (ground_) world_->removeCollisionObject(ground_.get());
}

void World::step(double dt_s) { world_->stepSimulation(dt_s, 0, dt_s); }

btCollisionShape* World::own(std::unique_ptr<btCollisionShape> shape) {
  shapes_.push_back(std::move(shape));
  return shapes_.back().get();
}
btMultiBodyLinkCollider* World::own(std::unique_ptr<btMultiBodyLinkCollider> collider) {
  colliders_.push_back(std::move(collider));
  return colliders_.back().get();
}
btMultiBody* World::own(std::unique_ptr<btMultiBody> body) {
  bodies_.push_back(std::move(body));
  return bodies_.back().get();
}
btMultiBodyConstraint* World::own(std::unique_ptr<btMultiBodyConstraint> constraint) {
  constraint->finalizeMultiDof();
  world_->addMultiBodyConstraint(constraint.get());
  constraints_.push_back(std::move(constraint));
  return constraints_.back().get();
}

}  // namespace exo::sim
