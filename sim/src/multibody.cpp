#include "exo/sim/multibody.hpp"

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include "exo/sim/end_stop.hpp"

#include <cmath>
#include <functional>
#include <tuple>

namespace exo::sim {
namespace {

Eigen::Isometry3d to_iso(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  t.linear() = Eigen::Quaterniond(w, x, y, z).toRotationMatrix();
  return t;
}

btQuaternion to_btq(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}

std::unique_ptr<btCollisionShape> shape_of(const urdf::Geometry& g, const std::string& where) {
  switch (g.type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(g);
      return std::make_unique<btBoxShape>(btVector3(b.dim.x / 2, b.dim.y / 2, b.dim.z / 2));
    }
    case urdf::Geometry::SPHERE:
      return std::make_unique<btSphereShape>(static_cast<const urdf::Sphere&>(g).radius);
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(g);
      return std::make_unique<btCylinderShapeZ>(btVector3(c.radius, c.radius, c.length / 2));
    }
    default:
      throw ModelError(where + ": collision geometry type not supported (box, sphere, cylinder)");
  }
}

// The links in MultiBody's order: parents before children, depth-first from the root.
std::vector<urdf::LinkConstSharedPtr> depth_first(const urdf::LinkConstSharedPtr& root) {
  std::vector<urdf::LinkConstSharedPtr> order;
  std::function<void(const urdf::LinkConstSharedPtr&)> visit =
      [&](const urdf::LinkConstSharedPtr& l) {
        order.push_back(l);
        for (const auto& c : l->child_links) visit(c);
      };
  visit(root);
  return order;
}

}  // namespace

std::vector<std::string> urdf_link_names(const std::string& urdf_text, const std::string& source) {
  std::vector<std::string> names;
  for (UrdfLink& l : urdf_links(urdf_text, source)) names.push_back(std::move(l.name));
  return names;
}

std::vector<UrdfLink> urdf_links(const std::string& urdf_text, const std::string& source) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(urdf_text);
  if (!model) throw ModelError(source + ": not a valid URDF (urdfdom could not parse it)");
  if (!model->getRoot()) throw ModelError(source + ": URDF has no root link");
  const std::vector<urdf::LinkConstSharedPtr> order = depth_first(model->getRoot());
  std::map<std::string, int> index;
  std::vector<UrdfLink> links;
  for (const urdf::LinkConstSharedPtr& l : order) {
    UrdfLink out;
    out.name = l->name;
    if (const auto p = l->getParent()) out.parent = index.at(p->name);
    for (const auto& c : l->collision_array) {
      if (!c || !c->geometry || c->geometry->type != urdf::Geometry::BOX) continue;
      const auto& b = static_cast<const urdf::Box&>(*c->geometry);
      const urdf::Vector3& o = c->origin.position;
      out.boxes.push_back(
          {Eigen::Vector3d(o.x, o.y, o.z), Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z)});
    }
    index[l->name] = static_cast<int>(links.size());
    links.push_back(std::move(out));
  }
  return links;
}

MultiBody::MultiBody(World& world, const std::string& urdf_text, const std::string& source,
                     const BuildOptions& options) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(urdf_text);
  if (!model) throw ModelError(source + ": not a valid URDF (urdfdom could not parse it)");
  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) throw ModelError(source + ": URDF has no root link");

  const std::vector<urdf::LinkConstSharedPtr> order = depth_first(root);
  const int n_links = static_cast<int>(order.size()) - 1;
  for (int i = 0; i <= n_links; ++i) {
    links_[order[i]->name] = i - 1;
    link_names_.push_back(order[i]->name);
  }

  auto inertial = [&](const urdf::LinkConstSharedPtr& l, double& mass, btVector3& inertia,
                      Eigen::Vector3d& com) {
    const std::string where = source + ": link '" + l->name + "'";
    if (!l->inertial)
      throw ModelError(where + ": no <inertial> (every link needs mass and inertia)");
    const auto& in = *l->inertial;
    mass = in.mass;
    if (!(mass > 0.0) || !std::isfinite(mass)) {
      throw ModelError(where + ": mass " + std::to_string(mass) + " kg: expected > 0");
    }
    const Eigen::Isometry3d o = to_iso(in.origin);
    if (!o.linear().isIdentity(1e-12)) {
      throw ModelError(where + ": inertial origin rpy must be 0 (inertia in the link frame)");
    }
    if (std::abs(in.ixy) + std::abs(in.ixz) + std::abs(in.iyz) >
        1e-12 * (in.ixx + in.iyy + in.izz)) {
      throw ModelError(where + ": off-diagonal inertia is not supported");
    }
    if (!(in.ixx > 0 && in.iyy > 0 && in.izz > 0))
      throw ModelError(where + ": inertia must be > 0");
    inertia = btVector3(in.ixx, in.iyy, in.izz);
    com = o.translation();
  };

  double base_mass = 0.0;
  btVector3 base_inertia;
  com_offset_.resize(order.size());
  inertial(root, base_mass, base_inertia, com_offset_[0]);
  total_mass_ = base_mass;
  auto body =
      std::make_unique<btMultiBody>(n_links, base_mass, base_inertia, options.fixed_base, false);

  std::vector<std::tuple<int, double, double>> limited;  // link, lower, upper
  for (int i = 1; i <= n_links; ++i) {
    const auto& l = order[i];
    const urdf::JointConstSharedPtr j = l->parent_joint;
    const int parent = links_.at(l->getParent()->name);
    double mass = 0.0;
    btVector3 inertia;
    inertial(l, mass, inertia, com_offset_[i]);
    total_mass_ += mass;
    const Eigen::Isometry3d t = to_iso(j->parent_to_joint_origin_transform);
    const btQuaternion rot_parent_to_this = to_btq(t.linear().transpose());
    const Eigen::Vector3d pivot_from_parent_com = t.translation() - com_offset_[parent + 1];
    const btVector3 pivot_offset(pivot_from_parent_com.x(), pivot_from_parent_com.y(),
                                 pivot_from_parent_com.z());
    const btVector3 com_offset(com_offset_[i].x(), com_offset_[i].y(), com_offset_[i].z());
    const std::string where = source + ": joint '" + j->name + "'";
    switch (j->type) {
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS: {
        const btVector3 axis(j->axis.x, j->axis.y, j->axis.z);
        if (axis.length() < 1e-9) throw ModelError(where + ": zero joint axis");
        body->setupRevolute(i - 1, mass, inertia, parent, rot_parent_to_this, axis.normalized(),
                            pivot_offset, com_offset, true);
        joints_[j->name] = i - 1;
        if (options.joint_limits && j->type == urdf::Joint::REVOLUTE && j->limits &&
            j->limits->lower < j->limits->upper) {
          limited.emplace_back(i - 1, j->limits->lower, j->limits->upper);
        }
        joint_names_.push_back(j->name);
        joint_links_.push_back(i - 1);
        break;
      }
      case urdf::Joint::FIXED:
        body->setupFixed(i - 1, mass, inertia, parent, rot_parent_to_this, pivot_offset,
                         com_offset);
        break;
      default:
        throw ModelError(where + ": joint type not supported (revolute, continuous, fixed)");
    }
  }
  body->finalizeMultiDof();
  body->setLinearDamping(0.0);
  body->setAngularDamping(0.0);
  body->setUseGyroTerm(true);
  body->setMaxCoordinateVelocity(1000.0);
  body->setMaxAppliedImpulse(1000.0);
  body->setHasSelfCollision(false);
  body->setCanSleep(false);
  body_ = world.own(std::move(body));
  for (const auto& [link, lower, upper] : limited) {
    if (options.end_stops.soft) {
      auto stop = std::make_unique<SoftEndStop>(body_, link, lower, upper, options.end_stops);
      end_stops_.emplace_back(link, stop.get());
      world.own(std::move(stop));
    } else {
      auto stop = std::make_unique<HardEndStop>(body_, link, lower, upper);
      end_stops_.emplace_back(link, stop.get());
      world.own(std::move(stop));
    }
  }
  world.bullet().addMultiBody(body_);

  // collision shapes, relative to the COM frame of each link
  for (int i = 0; i <= n_links; ++i) {
    const auto& l = order[i];
    if (l->collision_array.empty()) continue;
    auto compound = std::make_unique<btCompoundShape>();
    for (const auto& c : l->collision_array) {
      if (!c->geometry) continue;
      btCollisionShape* s = world.own(shape_of(*c->geometry, source + ": link '" + l->name + "'"));
      Eigen::Isometry3d local = to_iso(c->origin);
      local.translation() -= com_offset_[i];
      btTransform bt;
      bt.setOrigin(to_bt(local.translation()));
      bt.setBasis(btMatrix3x3(to_btq(local.linear())));
      compound->addChildShape(bt, s);
    }
    btCollisionShape* shape = world.own(std::move(compound));
    btMultiBodyLinkCollider* col =
        world.own(std::make_unique<btMultiBodyLinkCollider>(body_, i - 1));
    col->setCollisionShape(shape);
    col->setFriction(options.friction);
    col->setRestitution(0.0);
    world.bullet().addCollisionObject(col, options.collision_group,
                                      options.collides ? kGroupGround : 0);
    if (i == 0) {
      body_->setBaseCollider(col);
    } else {
      body_->getLink(i - 1).m_collider = col;
    }
  }
  // Bullet solves a multibody's constraints (the end stops, JointDamper rows) in the island of its
  // colliders and skips a body without any: a body with no collision geometry gets one on its
  // base, a point that touches nothing
  bool any = body_->getBaseCollider() != nullptr;
  for (int i = 0; i < n_links; ++i) any = any || body_->getLink(i).m_collider != nullptr;
  if (!any) {
    btCollisionShape* point = world.own(std::make_unique<btSphereShape>(1e-3));
    btMultiBodyLinkCollider* col = world.own(std::make_unique<btMultiBodyLinkCollider>(body_, -1));
    col->setCollisionShape(point);
    world.bullet().addCollisionObject(col, options.collision_group, 0);
    body_->setBaseCollider(col);
  }
  update_kinematics();
}

int MultiBody::link(const std::string& name) const {
  const auto it = links_.find(name);
  if (it == links_.end()) throw ModelError("no link named '" + name + "'");
  return it->second;
}

int MultiBody::joint(const std::string& name) const {
  const auto it = joints_.find(name);
  if (it == joints_.end()) throw ModelError("no revolute joint named '" + name + "'");
  return it->second;
}

void MultiBody::set_root_pose(const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d com = pose * com_offset_[0];
  body_->setBasePos(to_bt(com));
  body_->setWorldToBaseRot(to_btq(pose.linear()).inverse());
  body_->setBaseVel(btVector3(0, 0, 0));
  body_->setBaseOmega(btVector3(0, 0, 0));
  for (int i = 0; i < body_->getNumLinks(); ++i) body_->setJointVel(i, 0.0);
  update_kinematics();
}

void MultiBody::set_joint_position(int link, double q) {
  body_->setJointPos(link, q);
  update_kinematics();
}

void MultiBody::update_kinematics() {
  body_->forwardKinematics(scratch_q_, scratch_v_);
  body_->updateCollisionObjectWorldTransforms(scratch_q_, scratch_v_);
  omega_.resize(body_->getNumLinks() + 1);
  vel_.resize(body_->getNumLinks() + 1);
  body_->compTreeLinkVelocities(&omega_[0], &vel_[0]);
}

Eigen::Isometry3d MultiBody::link_pose(int link) const {
  Eigen::Isometry3d com_frame = Eigen::Isometry3d::Identity();
  if (link < 0) {
    com_frame.translation() = to_eigen(body_->getBasePos());
    com_frame.linear() = to_eigen(btMatrix3x3(body_->getWorldToBaseRot().inverse()));
  } else {
    const btTransform& t = body_->getLink(link).m_cachedWorldTransform;
    com_frame.translation() = to_eigen(t.getOrigin());
    com_frame.linear() = to_eigen(t.getBasis());
  }
  Eigen::Isometry3d out = com_frame;
  out.translation() = com_frame * (-com_offset_[link + 1]);
  return out;
}

Eigen::Vector3d MultiBody::link_com(int link) const {
  if (link < 0) return to_eigen(body_->getBasePos());
  return to_eigen(body_->getLink(link).m_cachedWorldTransform.getOrigin());
}

void MultiBody::add_armature(int link, double inertia_kg_m2) {
  if (link < 0 || link >= body_->getNumLinks() || !(inertia_kg_m2 >= 0.0)) {
    throw ModelError("add_armature: link " + std::to_string(link) + ", inertia " +
                     std::to_string(inertia_kg_m2) + ": expected a joint and a value >= 0");
  }
  btMultibodyLink& l = body_->getLink(link);
  const btVector3 axis = l.getAxisTop(0);  // the joint axis in the link (COM) frame, unit
  l.m_inertiaLocal += inertia_kg_m2 * axis * axis;
}

double MultiBody::link_mass(int link) const {
  return link < 0 ? body_->getBaseMass() : body_->getLink(link).m_mass;
}

Eigen::Vector3d MultiBody::com() const {
  Eigen::Vector3d sum = link_com(-1) * link_mass(-1);
  for (int i = 0; i < body_->getNumLinks(); ++i) sum += link_com(i) * link_mass(i);
  return sum / total_mass_;
}

void MultiBody::link_velocity(int link, Eigen::Vector3d& omega, Eigen::Vector3d& v) const {
  // compTreeLinkVelocities gives each link's angular and COM velocity in its own frame
  const Eigen::Matrix3d r = link_pose(link).linear();
  omega = r * to_eigen(omega_[link + 1]);
  v = r * to_eigen(vel_[link + 1]);
}

Eigen::Vector3d MultiBody::com_velocity() const {
  Eigen::Vector3d w, v;
  link_velocity(-1, w, v);
  Eigen::Vector3d sum = v * link_mass(-1);
  for (int i = 0; i < body_->getNumLinks(); ++i) {
    link_velocity(i, w, v);
    sum += v * link_mass(i);
  }
  return sum / total_mass_;
}

Eigen::Vector3d MultiBody::point_velocity(int link, const Eigen::Vector3d& p) const {
  Eigen::Vector3d w, v;
  link_velocity(link, w, v);
  return v + w.cross(p - link_com(link));
}

void MultiBody::apply_wrench(int link, const Eigen::Vector3d& p, const Eigen::Vector3d& f,
                             const Eigen::Vector3d& torque) {
  const Eigen::Vector3d tau = torque + (p - link_com(link)).cross(f);
  if (link < 0) {
    body_->addBaseForce(to_bt(f));
    body_->addBaseTorque(to_bt(tau));
  } else {
    body_->addLinkForce(link, to_bt(f));
    body_->addLinkTorque(link, to_bt(tau));
  }
}

}  // namespace exo::sim
