#include "exo/sim/simulator.hpp"

#include <algorithm>
#include <cmath>

#include "exo/sim/human/human.hpp"
#include "simulator_impl.hpp"

namespace exo::sim {

const std::array<const char*, kExoJoints> kExoJointNames = {
    "left_hip_abd_add",  "left_hip_flex_ext",  "left_knee_flex_ext",
    "right_hip_abd_add", "right_hip_flex_ext", "right_knee_flex_ext"};
const std::array<const char*, kHumanJoints> kHumanJointNames = {
    "left_hip_abd_add",    "left_hip_flex_ext",         "left_hip_rotation",
    "left_knee_flex_ext",  "left_ankle_plantar_dorsi",  "left_ankle_inv_ev",
    "right_hip_abd_add",   "right_hip_flex_ext",        "right_hip_rotation",
    "right_knee_flex_ext", "right_ankle_plantar_dorsi", "right_ankle_inv_ev"};
const std::array<const char*, kCuffs> kCuffNames = {
    "trunk", "left_thigh", "left_shank", "left_foot", "right_thigh", "right_shank", "right_foot"};

double Push::profile_at(double t) const noexcept {
  const double s = t - start_s;
  if (s < 0.0 || s > duration_s || duration_s <= 0.0) return 0.0;
  switch (profile) {
    case PushProfile::kStep:
      return 1.0;
    case PushProfile::kRamp:
      return s / duration_s;
    case PushProfile::kHalfSine:
      return std::sin(M_PI * s / duration_s);
  }
  return 0.0;
}

double Push::magnitude(double t) const noexcept { return force_n * profile_at(t); }

namespace {

/// roll (about x), pitch (about y, + = leaning forward) and yaw of a body's orientation
Eigen::Vector3d tilt(const Eigen::Matrix3d& r) {
  return {std::atan2(-r(1, 2), r(2, 2)), std::atan2(r(0, 2), r(2, 2)),
          std::atan2(r(1, 0), r(0, 0))};
}

}  // namespace

Simulator::Simulator(const SimParams& params) : params_(params) {
  const double dt_ctrl = 1.0 / params.control_rate_hz;
  impl_ = std::make_unique<Impl>(params);
  Impl& m = *impl_;
  m.pushes.reserve(kMaxPushes);  // a push sent to a running simulator allocates nothing
  const Anthropometry a = anthropometry(params.subject);
  m.anthro = a;
  BuildOptions human_options;
  human_options.collision_group = kGroupHuman;
  human_options.friction = 1.0;
  m.human_body = std::make_unique<MultiBody>(m.world, human_urdf(params.subject), "human model",
                                             human_options);
  m.human = std::make_unique<human::Human>(params.human, params.subject, m.world, *m.human_body,
                                           dt_ctrl, params.seed);
  human::Human& person = *m.human;
  MultiBody& hb = *m.human_body;
  person.stand(params.stance);
  const Eigen::Isometry3d pelvis_pose = hb.link_pose(person.pelvis_link());
  stand_pelvis_z_ = pelvis_pose.translation().z();
  m.total_mass = hb.total_mass();
  std::array<double, human::kLegSegments> exo_leg{};

  if (params.with_exo) {
    BuildOptions exo_options;
    exo_options.collision_group = kGroupExo;
    exo_options.joint_limits = true;  // the exo's mechanical end stops (URDF limits)
    exo_options.end_stops = params.exo_end_stops;
    exo_options.collides = false;  // its feet ride on the human's shoes: only those touch ground
    m.exo =
        std::make_unique<MultiBody>(m.world, exo_urdf(params.subject), "exo model", exo_options);
    for (int i = 0; i < kExoJoints; ++i)
      m.exo_joint[i] = m.exo->joint(std::string("exo_") + kExoJointNames[i]);
    for (const char* side : {"left", "right"}) {
      for (const char* j : {"ankle_plantar_dorsi", "ankle_inv_ev", "ankle_abd_add"}) {
        m.exo_passive.push_back(m.exo->joint(std::string("exo_") + side + "_" + j));
      }
    }
    // the motors' reflected inertia on the actuated joints (armature: exact for the joint's own
    // dynamics, see MultiBody::add_armature)
    for (int i = 0; i < kExoJoints; ++i)
      m.exo->add_armature(m.exo_joint[i], params.actuators[i % 3].reflected_inertia_kg_m2);
    if (params.implicit_coulomb) {
      for (int i = 0; i < kExoJoints; ++i)
        m.coulomb[i] = static_cast<JointDamper*>(
            m.world.own(std::make_unique<JointDamper>(&m.exo->bullet(), m.exo_joint[i])));
    }
    // strapped on in the human's pose: the same hip, knee and ankle angles
    m.exo->set_root_pose(pelvis_pose);
    for (int leg = 0; leg < 2; ++leg) {
      const auto q = [&](int g) {
        return hb.bullet().getJointPos(person.joint_link(leg * human::kLegJoints + g));
      };
      m.exo->bullet().setJointPos(m.exo_joint[leg * 3 + 0], q(human::kHipAbdAdd));
      m.exo->bullet().setJointPos(m.exo_joint[leg * 3 + 1], q(human::kHipFlexExt));
      m.exo->bullet().setJointPos(m.exo_joint[leg * 3 + 2], q(human::kKnee));
      m.exo->bullet().setJointPos(m.exo_passive[leg * 3 + 0], q(human::kAnklePlantarDorsi));
      m.exo->bullet().setJointPos(m.exo_passive[leg * 3 + 1], q(human::kAnkleInvEv));
    }
    m.exo->update_kinematics();
    m.total_mass += m.exo->total_mass();
    // what the exo's legs hang on the human's (per human segment: thigh, shank, foot)
    const auto mass = [&](const char* l) { return m.exo->link_mass(m.exo->link(l)); };
    exo_leg = {mass("exo_left_hip") + mass("exo_left_thigh"), mass("exo_left_shank"),
               mass("exo_left_ankle_a") + mass("exo_left_ankle_b") + mass("exo_left_foot")};
    m.strap_cuffs(a, params);
  }
  person.carry(m.total_mass, exo_leg, m.senses());
  m.omega = std::sqrt(9.81 / m.system_com().z());

  // settle into the loaded standing equilibrium (balance only), then start the clock
  const ExoCommand none{};
  ExoSensors s;
  Truth t;
  person.set_settling(true);
  const long settle_ticks = std::lround(params.settle_s * params.control_rate_hz);
  for (long k = 0; k < settle_ticks; ++k) step(none, s, t);
  time_s_ = 0.0;
  m.tick = 0;
  person.set_settling(false);
  m.exo_work = 0.0;
  m.origin = 0.5 * (person.foot_centre(0) + person.foot_centre(1));
}

Simulator::~Simulator() = default;

bool Simulator::add_push(const Push& push) {
  if (impl_->pushes.size() >= kMaxPushes) return false;
  impl_->pushes.push_back(push);
  return true;
}

double Simulator::total_mass_kg() const { return impl_->total_mass; }

const std::vector<std::string>& Simulator::human_links() const {
  return impl_->human_body->link_names();
}

const std::vector<std::string>& Simulator::exo_links() const {
  static const std::vector<std::string> none;
  return impl_->exo ? impl_->exo->link_names() : none;
}

void Simulator::poses(BodyPoses& out) const {
  const auto fill = [](const MultiBody* body, std::vector<LinkPose>& poses) {
    const std::size_t n = body != nullptr ? body->link_names().size() : 0;
    poses.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Isometry3d pose = body->link_pose(static_cast<int>(i) - 1);
      poses[i].position_m = pose.translation();
      poses[i].orientation = Eigen::Quaterniond(pose.linear());
    }
  };
  out.tick = static_cast<std::uint64_t>(impl_->tick);
  out.time_s = time_s_;
  fill(impl_->human_body.get(), out.human);
  fill(impl_->exo.get(), out.exo);
}
human::Human& Simulator::human() { return *impl_->human; }
const human::Human& Simulator::human() const { return *impl_->human; }

void Simulator::foot_ground_wrench(int foot, Eigen::Vector3d& force_n,
                                   Eigen::Vector3d& cop_m) const {
  const Impl& m = *impl_;
  force_n = m.foot_force_vec[foot];
  const double fz = m.foot_force[foot];
  cop_m = fz > 1.0 ? Eigen::Vector3d(m.foot_moment[foot].x() / fz, m.foot_moment[foot].y() / fz, 0)
                   : Eigen::Vector3d::Zero();
}

void Simulator::Impl::apply_pushes(double t, int substeps) {
  MultiBody& body = *human_body;
  human::Human& person = *human;
  // pushes on the trunk, each at its own height above the hips
  Eigen::Vector3d push = Eigen::Vector3d::Zero();
  const int pelvis = person.pelvis_link();
  for (const Push& p : pushes) {
    const double shape = p.profile_at(t);
    if (shape == 0.0) continue;
    const double dir = p.direction_deg * M_PI / 180.0;
    const Eigen::Vector3d d(std::cos(dir), std::sin(dir), 0.0);
    const Eigen::Vector3d force = shape * p.force_n * d;
    const Eigen::Vector3d moment = shape * p.torque_nm * Eigen::Vector3d::UnitZ().cross(d);
    body.apply_wrench(pelvis, body.link_pose(pelvis) * Eigen::Vector3d(0, 0, p.height_m), force,
                      moment);
    push += force;
  }
  push_force += push / substeps;
}

void Simulator::Impl::sum_ground_reactions(double dt, int substeps) {
  MultiBody& body = *human_body;
  human::Human& person = *human;
  // ground reaction under the human's feet
  btDispatcher* disp = world.bullet().getDispatcher();
  for (int k = 0; k < disp->getNumManifolds(); ++k) {
    const btPersistentManifold* man = disp->getManifoldByIndexInternal(k);
    for (int f = 0; f < 2; ++f) {
      const btCollisionObject* foot = body.bullet().getLink(person.foot_link(f)).m_collider;
      if (man->getBody0() != foot && man->getBody1() != foot) continue;
      // the impulses act on body 0 along the normal on body 1 (and friction directions)
      const double sign = man->getBody0() == foot ? 1.0 : -1.0;
      for (int c = 0; c < man->getNumContacts(); ++c) {
        const btManifoldPoint& pt = man->getContactPoint(c);
        const double fz = pt.getAppliedImpulse() / dt;
        const btVector3 p = pt.getPositionWorldOnB();
        foot_force[f] += fz / substeps;
        foot_moment[f] += Eigen::Vector2d(p.x(), p.y()) * fz / substeps;
        foot_force_vec[f] += sign *
                             (to_eigen(pt.m_normalWorldOnB) * pt.getAppliedImpulse() +
                              to_eigen(pt.m_lateralFrictionDir1) * pt.m_appliedImpulseLateral1 +
                              to_eigen(pt.m_lateralFrictionDir2) * pt.m_appliedImpulseLateral2) /
                             (dt * substeps);
      }
    }
  }
}

void Simulator::step(const ExoCommand& command, ExoSensors& sensors, Truth& truth) {
  Impl& m = *impl_;
  const double dt_ctrl = 1.0 / params_.control_rate_hz;
  const int substeps =
      std::max(1, static_cast<int>(std::lround(params_.physics_rate_hz / params_.control_rate_hz)));
  const double dt = dt_ctrl / substeps;
  MultiBody& human = *m.human_body;
  human::Human& person = *m.human;

  // --- the virtual human's delayed layers, once per control tick
  person.control(time_s_, m.senses());
  m.command = command.torque_nm;
  m.measured = command.measured;

  // --- physics substeps
  m.foot_force = {0.0, 0.0};
  m.foot_force_vec = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  m.foot_moment = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  for (auto& w : m.cuff_sum) w = Wrench{};
  m.exo_torque_sum.fill(0.0);
  m.push_force.setZero();
  for (int sub = 0; sub < substeps; ++sub) {
    const double t = time_s_ + static_cast<double>(sub) * dt;
    person.apply_muscles(substeps);
    m.apply_pushes(t, substeps);
    if (m.exo) {
      m.apply_actuators(params_, dt, substeps);
      m.apply_cuffs(params_, substeps);
    }
    m.world.step(dt);
    person.after_substep(substeps);
    if (m.exo) m.after_actuators_step(substeps);
    human.update_kinematics();
    if (m.exo) m.exo->update_kinematics();
    m.sum_ground_reactions(dt, substeps);
  }
  ++m.tick;
  time_s_ = static_cast<double>(m.tick) * dt_ctrl;

  // --- truth
  truth.time_s = time_s_;
  truth.com_m = m.system_com();
  truth.com_velocity_mps = m.system_com_velocity();
  truth.dcm_m = truth.com_m.head<2>() + truth.com_velocity_mps.head<2>() / m.omega;
  const double fz = m.foot_force[0] + m.foot_force[1];
  truth.cop_m = fz > 1.0 ? Eigen::Vector2d((m.foot_moment[0] + m.foot_moment[1]) / fz)
                         : truth.com_m.head<2>();
  for (int i = 0; i < kHumanJoints; ++i)
    truth.human_q_rad[i] = human.bullet().getJointPos(person.joint_link(i));
  truth.muscle_torque_nm = person.muscle_torque_nm();
  truth.cuff_on_human = m.cuff_sum;
  truth.exo_torque_nm = m.exo_torque_sum;
  truth.push_force_n = m.push_force;
  const Eigen::Isometry3d pelvis_pose = human.link_pose(person.pelvis_link());
  truth.pelvis_height_m = pelvis_pose.translation().z();
  truth.pelvis_rpy_rad = tilt(pelvis_pose.linear());
  truth.foot_contact = {m.foot_force[0] > 20.0, m.foot_force[1] > 20.0};
  truth.diverged = truth.diverged || !truth.com_m.allFinite() ||
                   !truth.com_velocity_mps.allFinite() || truth.pelvis_height_m > 3.0 ||
                   truth.com_velocity_mps.norm() > 50.0;
  truth.fell = truth.fell || truth.diverged ||
               !(truth.pelvis_height_m > params_.fall_height_fraction * stand_pelvis_z_);
  for (int f = 0; f < 2; ++f) {
    truth.foot_centre_m[f] = person.foot_centre(f) - m.origin;
    truth.foot_force_n[f] = m.foot_force[f];
    truth.foot_cop_m[f] = m.foot_force[f] > 1.0
                              ? Eigen::Vector2d(m.foot_moment[f] / m.foot_force[f] - m.origin)
                              : truth.foot_centre_m[f];
  }
  truth.origin_m = m.origin;
  truth.exo_positive_work_j = m.exo_work;
  truth.human_com_ref_m = person.com_ref() - m.origin;
  truth.human_step_phase = static_cast<int>(person.phase());
  truth.human_swing_leg = person.swing_leg();
  truth.human_step_target_m = person.step_target() - m.origin;

  m.read_sensors(params_, dt_ctrl, time_s_, sensors, truth);
}

}  // namespace exo::sim
