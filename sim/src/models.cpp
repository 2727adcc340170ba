#include "exo/sim/models.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace exo::sim {
namespace {

struct Box {
  double x, y, z;
};

// Solid-box inertia about the COM.
Box box_inertia(double m, const Box& d) {
  return {m * (d.y * d.y + d.z * d.z) / 12.0, m * (d.x * d.x + d.z * d.z) / 12.0,
          m * (d.x * d.x + d.y * d.y) / 12.0};
}

class Urdf {
 public:
  explicit Urdf(const std::string& name) {
    s_ << "<?xml version='1.0'?>\n<robot name='" << name << "'>\n";
  }
  /// A colour the visuals name (they are for viewers such as Foxglove's 3D panel; the simulator
  /// reads only the inertials, joints and collisions).
  void material(const std::string& name, const char* rgba) {
    s_ << "  <material name='" << name << "'><color rgba='" << rgba << "'/></material>\n";
  }
  void comment(const std::string& c) { s_ << "  <!-- " << c << " -->\n"; }
  void link(const std::string& name, double mass, double cx, double cy, double cz,
            const Box& inertia, const std::string& collision = "", const std::string& visual = "") {
    s_.precision(6);
    s_ << "  <link name='" << name << "'>\n    <inertial><origin xyz='" << cx << " " << cy << " "
       << cz << "'/><mass value='" << mass << "'/><inertia ixx='" << inertia.x << "' iyy='"
       << inertia.y << "' izz='" << inertia.z << "' ixy='0' ixz='0' iyz='0'/></inertial>\n"
       << collision << visual << "  </link>\n";
  }
  void joint(const std::string& name, const std::string& type, const std::string& parent,
             const std::string& child, double x, double y, double z, const char* axis, double lo,
             double hi, double effort) {
    s_ << "  <joint name='" << name << "' type='" << type << "'><parent link='" << parent
       << "'/><child link='" << child << "'/><origin xyz='" << x << " " << y << " " << z << "'/>";
    if (type != "fixed") {
      s_ << "<axis xyz='" << axis << "'/><limit lower='" << lo << "' upper='" << hi << "' effort='"
         << effort << "' velocity='20'/>";
    }
    s_ << "</joint>\n";
  }
  std::string box_collision(double cx, double cy, double cz, const Box& size) {
    std::ostringstream c;
    c << "    <collision><origin xyz='" << cx << " " << cy << " " << cz
      << "'/><geometry><box size='" << size.x << " " << size.y << " " << size.z
      << "'/></geometry></collision>\n";
    return c.str();
  }
  static std::string box_visual(double cx, double cy, double cz, const Box& size,
                                const char* material) {
    std::ostringstream c;
    c.precision(6);
    c << "    <visual><origin xyz='" << cx << " " << cy << " " << cz << "'/><geometry><box size='"
      << size.x << " " << size.y << " " << size.z << "'/></geometry><material name='" << material
      << "'/></visual>\n";
    return c.str();
  }
  /// A cylinder along the link's z axis.
  static std::string cylinder_visual(double cx, double cy, double cz, double radius, double length,
                                     const char* material) {
    std::ostringstream c;
    c.precision(6);
    c << "    <visual><origin xyz='" << cx << " " << cy << " " << cz
      << "'/><geometry><cylinder radius='" << radius << "' length='" << length
      << "'/></geometry><material name='" << material << "'/></visual>\n";
    return c.str();
  }
  static std::string sphere_visual(double cx, double cy, double cz, double radius,
                                   const char* material) {
    std::ostringstream c;
    c.precision(6);
    c << "    <visual><origin xyz='" << cx << " " << cy << " " << cz
      << "'/><geometry><sphere radius='" << radius << "'/></geometry><material name='" << material
      << "'/></visual>\n";
    return c.str();
  }
  std::string str() {
    s_ << "</robot>\n";
    return s_.str();
  }

 private:
  std::ostringstream s_;
};

constexpr double kDeg = M_PI / 180.0;

}  // namespace

void validate(const Subject& s) {
  if (!(s.height_m >= 1.0 && s.height_m <= 2.3)) {
    throw std::invalid_argument("height " + std::to_string(s.height_m) +
                                " m: expected 1.0 .. 2.3 m");
  }
  if (!(s.mass_kg >= 25.0 && s.mass_kg <= 200.0)) {
    throw std::invalid_argument("mass " + std::to_string(s.mass_kg) + " kg: expected 25 .. 200 kg");
  }
}

Anthropometry anthropometry(const Subject& s) {
  validate(s);
  const double h = s.height_m;
  const double m = s.mass_kg;
  Anthropometry a{};
  // Winter Table 4.1: segment lengths as fractions of height, masses as fractions of body mass
  a.thigh_length = 0.245 * h;
  a.shank_length = 0.246 * h;
  a.foot_length = 0.152 * h;
  a.foot_width = 0.055 * h;
  a.ankle_height = 0.039 * h;
  a.hip_half_width =
      0.0535 * h;  // hip joint centres ~0.107 H apart (about 0.56 of the 0.191 H hip breadth)
  a.hat_length = 0.818 * h - 0.530 * h;
  a.hat_mass = 0.678 * m;
  a.thigh_mass = 0.100 * m;
  a.shank_mass = 0.0465 * m;
  a.foot_mass = 0.0145 * m;
  a.hip_height = a.thigh_length + a.shank_length + a.ankle_height;
  return a;
}

std::string human_urdf(const Subject& s) {
  const Anthropometry a = anthropometry(s);
  Urdf u("exohil_human");
  std::ostringstream c;
  // (no "--" in an XML comment: the file stays well-formed XML for every parser)
  c << "generated by exo_model human for a subject of " << s.height_m << " m and " << s.mass_kg
    << " kg (Winter's anthropometric tables)";
  u.comment(c.str());
  u.material("human", "0.12 0.23 0.45 1");
  const double dummy = 0.01;  // massless-in-effect links that chain the multi-DoF hip and ankle
  const Box dummy_i{1e-5, 1e-5, 1e-5};
  // pelvis + head-arms-trunk: COM 0.374 of the HAT length above the hip (Winter: 0.626 from the
  // glenohumeral joint), radius of gyration 0.496 of the length; torso box for the inertia
  const double hat_com = 0.374 * a.hat_length;
  const double rg = 0.496 * a.hat_length;
  const Box hat_i{a.hat_mass * rg * rg, a.hat_mass * rg * rg,
                  a.hat_mass * (0.1 * 0.1 + 0.15 * 0.15) / 2};
  // the visuals: the trunk up to the shoulders (0.818 H) and the head (0.13 H tall, its top at H)
  const double head_r = 0.065 * s.height_m;
  u.link("pelvis", a.hat_mass, 0.0, 0.0, hat_com, hat_i,
         u.box_collision(0.0, 0.0, 0.25 * a.hat_length, Box{0.2, 0.32, 0.5 * a.hat_length}),
         Urdf::box_visual(0.0, 0.0, 0.5 * a.hat_length, Box{0.18, 0.30, a.hat_length}, "human") +
             Urdf::sphere_visual(0.0, 0.0, 0.47 * s.height_m - head_r, head_r, "human"));
  for (const char* side : {"left", "right"}) {
    const double sy = std::string(side) == "left" ? 1.0 : -1.0;
    const std::string p = std::string(side) + "_";
    // hip: abd/add (x), flex/ext (y), rotation (z); + = abduction outward, flexion forward
    u.link(p + "hip_abd", dummy, 0, 0, 0, dummy_i);
    u.joint(p + "hip_abd_add", "revolute", "pelvis", p + "hip_abd", 0.0, sy * a.hip_half_width, 0.0,
            sy > 0 ? "1 0 0" : "-1 0 0", -30 * kDeg, 45 * kDeg, 100);
    u.link(p + "hip_flex", dummy, 0, 0, 0, dummy_i);
    u.joint(p + "hip_flex_ext", "revolute", p + "hip_abd", p + "hip_flex", 0, 0, 0, "0 -1 0",
            -30 * kDeg, 120 * kDeg, 200);
    // thigh: COM 0.433 of its length from the hip, radius of gyration 0.323 L
    const double tl = a.thigh_length;
    const double trg = 0.323 * tl;
    u.link(p + "thigh", a.thigh_mass, 0, 0, -0.433 * tl,
           Box{a.thigh_mass * trg * trg, a.thigh_mass * trg * trg, a.thigh_mass * 0.06 * 0.06 / 2},
           "", Urdf::cylinder_visual(0, 0, -0.5 * tl, 0.03 * s.height_m, tl, "human"));
    u.joint(p + "hip_rotation", "revolute", p + "hip_flex", p + "thigh", 0, 0, 0,
            sy > 0 ? "0 0 1" : "0 0 -1", -40 * kDeg, 40 * kDeg, 60);
    // shank: COM 0.433 L from the knee, radius of gyration 0.302 L; knee flexion bends backward
    const double sl = a.shank_length;
    const double srg = 0.302 * sl;
    u.link(
        p + "shank", a.shank_mass, 0, 0, -0.433 * sl,
        Box{a.shank_mass * srg * srg, a.shank_mass * srg * srg, a.shank_mass * 0.045 * 0.045 / 2},
        "", Urdf::cylinder_visual(0, 0, -0.5 * sl, 0.025 * s.height_m, sl, "human"));
    u.joint(p + "knee_flex_ext", "revolute", p + "thigh", p + "shank", 0, 0, -tl, "0 1 0", 0.0,
            140 * kDeg, 200);
    // ankle: plantar/dorsiflexion (y, + = dorsiflexion: toes up), inversion/eversion (x)
    u.link(p + "ankle_pd", dummy, 0, 0, 0, dummy_i);
    u.joint(p + "ankle_plantar_dorsi", "revolute", p + "shank", p + "ankle_pd", 0, 0, -sl, "0 -1 0",
            -50 * kDeg, 30 * kDeg, 150);
    // foot: a box from the heel to the toes; the ankle sits a quarter of the foot length from the
    // heel
    const Box foot{a.foot_length, a.foot_width, a.ankle_height};
    const double fx = 0.25 * a.foot_length;
    const Box foot_i = box_inertia(a.foot_mass, foot);
    u.link(p + "foot", a.foot_mass, fx, 0, -0.5 * a.ankle_height, foot_i,
           u.box_collision(fx, 0, -0.5 * a.ankle_height, foot),
           Urdf::box_visual(fx, 0, -0.5 * a.ankle_height, foot, "human"));
    u.joint(p + "ankle_inv_ev", "revolute", p + "ankle_pd", p + "foot", 0, 0, 0,
            sy > 0 ? "-1 0 0" : "1 0 0", -30 * kDeg, 30 * kDeg, 80);
  }
  return u.str();
}

bool human_leg_ik(const Anthropometry& a, int side, const Eigen::Vector3d& ankle_from_hip,
                  double pelvis_pitch, double pelvis_roll, HumanLegAngles& out) {
  const double l1 = a.thigh_length;
  const double l2 = a.shank_length;
  const double sd = side >= 0 ? 1.0 : -1.0;
  // abduction turns the leg's sagittal plane about the pelvis x axis
  const double y = ankle_from_hip.y();
  const double z = ankle_from_hip.z();
  out.abd_add = sd * std::atan2(y, -z);
  double x = ankle_from_hip.x();
  double zs = -std::hypot(y, z);
  double d = std::hypot(x, zs);
  const double reach = 0.999 * (l1 + l2);
  const bool clamped = d > reach || d < 1e-6;
  if (d > reach) {
    x *= reach / d;
    zs *= reach / d;
    d = reach;
  }
  d = std::max(d, std::abs(l1 - l2) + 1e-6);
  // law of cosines: knee flexion, then the thigh ahead of the hip-ankle line by beta
  const double cos_knee = (l1 * l1 + l2 * l2 - d * d) / (2.0 * l1 * l2);
  out.knee = M_PI - std::acos(std::clamp(cos_knee, -1.0, 1.0));
  const double cos_beta = (l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d);
  out.flex_ext = std::atan2(x, -zs) + std::acos(std::clamp(cos_beta, -1.0, 1.0));
  // level sole: pitch of the foot = pelvis pitch - flexion + knee - dorsiflexion = 0; roll likewise
  out.ankle_pd = out.knee - out.flex_ext + pelvis_pitch;
  out.ankle_ie = out.abd_add + sd * pelvis_roll;
  return clamped;
}

bool support_region(const Eigen::Vector2d& c0, const Eigen::Vector2d& c1,
                    const Eigen::Vector2d& half, const Eigen::Vector2d& p,
                    Eigen::Vector2d& nearest) {
  // the sweep parameter whose sole is nearest in the sole-scaled max norm: that norm is convex in
  // s, so a golden-section search finds it
  const auto scaled = [&](double s) {
    const Eigen::Vector2d d = p - (c0 + s * (c1 - c0));
    return std::max(std::abs(d.x()) / half.x(), std::abs(d.y()) / half.y());
  };
  double a = 0.0, b = 1.0;
  constexpr double kGolden = 0.6180339887498949;
  for (int k = 0; k < 40; ++k) {
    const double m1 = b - kGolden * (b - a), m2 = a + kGolden * (b - a);
    if (scaled(m1) <= scaled(m2)) {
      b = m2;
    } else {
      a = m1;
    }
  }
  double s = 0.5 * (a + b);
  for (const double end : {0.0, 1.0}) {
    if (scaled(end) <= scaled(s)) s = end;  // a minimum at an end is found exactly
  }
  const Eigen::Vector2d centre = c0 + s * (c1 - c0);
  nearest = centre + (p - centre).cwiseMax(-half).cwiseMin(half);
  return scaled(s) <= 1.0 + 1e-9;
}

Eigen::Vector3d human_leg_fk(const Anthropometry& a, int side, const HumanLegAngles& q) {
  const double sd = side >= 0 ? 1.0 : -1.0;
  const double x =
      a.thigh_length * std::sin(q.flex_ext) + a.shank_length * std::sin(q.flex_ext - q.knee);
  const double z =
      -a.thigh_length * std::cos(q.flex_ext) - a.shank_length * std::cos(q.flex_ext - q.knee);
  const double ab = sd * q.abd_add;
  return {x, -z * std::sin(ab), z * std::cos(ab)};
}

double exo_total_mass() {
  const ExoMasses m;
  return m.back + 2 * (m.hip + m.thigh + m.shank + 2 * m.ankle + m.foot);
}

std::string exo_urdf(const Subject& s) {
  const Anthropometry a = anthropometry(s);
  const ExoMasses m;
  Urdf u("exohil_exo");
  std::ostringstream c;
  c << "generated by exo_model exo for a subject of " << s.height_m << " m and " << s.mass_kg
    << " kg; autonomyo-like, " << exo_total_mass() << " kg (paper: about 20 kg with batteries)";
  u.comment(c.str());
  u.material("exo", "0.88 0.48 0 1");
  // back module on the lower back: 0.15 x 0.36 x 0.35 m box, COM 0.08 m behind and 0.15 m above
  // the hip axis (assumed: a 15 cm deep module against the sacrum)
  const Box back{0.15, 0.36, 0.35};
  u.link("exo_back", m.back, -0.08, 0.0, 0.15, box_inertia(m.back, back), "",
         Urdf::box_visual(-0.08, 0.0, 0.15, back, "exo"));
  const double l0 = 0.05;  // trunk middle -> abd/add axis (models/controller.yaml legs.l0_m)
  for (const char* side : {"left", "right"}) {
    const double sy = std::string(side) == "left" ? 1.0 : -1.0;
    const std::string p = std::string("exo_") + side + "_";
    // hip abd/add about x through the back module, l0 lateral of the middle (ball screw)
    const Box hip{0.1, 0.05, 0.08};
    u.link(p + "hip", m.hip, -0.05, sy * 0.02, 0.0, box_inertia(m.hip, hip), "",
           Urdf::box_visual(-0.05, sy * 0.02, 0.0, hip, "exo"));
    u.joint(p + "hip_abd_add", "revolute", "exo_back", p + "hip", 0.0, sy * l0, 0.0,
            sy > 0 ? "1 0 0" : "-1 0 0", -20 * kDeg, 30 * kDeg, 40);
    // hip flex/ext on the human hip axis; the thigh bar runs 6 cm outside the thigh
    const double lat = a.hip_half_width - l0;  // = l1 of eq. IK
    const double tl = a.thigh_length;
    u.link(p + "thigh", m.thigh, 0.0, sy * 0.06, -0.45 * tl,
           box_inertia(m.thigh, Box{0.05, 0.03, tl}), "",
           Urdf::box_visual(0.0, sy * 0.06, -0.5 * tl, Box{0.05, 0.03, tl}, "exo"));
    u.joint(p + "hip_flex_ext", "revolute", p + "hip", p + "thigh", 0.0, sy * lat, 0.0, "0 -1 0",
            -30 * kDeg, 110 * kDeg, 60);
    const double sl = a.shank_length;
    u.link(p + "shank", m.shank, 0.0, sy * 0.05, -0.45 * sl,
           box_inertia(m.shank, Box{0.05, 0.03, sl}), "",
           Urdf::box_visual(0.0, sy * 0.05, -0.5 * sl, Box{0.05, 0.03, sl}, "exo"));
    u.joint(p + "knee_flex_ext", "revolute", p + "thigh", p + "shank", 0, 0, -tl, "0 1 0", 0.0,
            110 * kDeg, 60);
    // passive 3-DoF ankle: plantar/dorsi, inversion/eversion, abd/add (two light gimbal links)
    u.link(p + "ankle_a", m.ankle, 0, 0, 0, Box{2e-5, 2e-5, 2e-5});
    u.joint(p + "ankle_plantar_dorsi", "revolute", p + "shank", p + "ankle_a", 0, 0, -sl, "0 -1 0",
            -40 * kDeg, 30 * kDeg, 0);
    u.link(p + "ankle_b", m.ankle, 0, 0, 0, Box{2e-5, 2e-5, 2e-5});
    u.joint(p + "ankle_inv_ev", "revolute", p + "ankle_a", p + "ankle_b", 0, 0, 0,
            sy > 0 ? "-1 0 0" : "1 0 0", -25 * kDeg, 25 * kDeg, 0);
    const Box plate{a.foot_length, a.foot_width, 0.01};
    u.link(p + "foot", m.foot, 0.25 * a.foot_length, 0, -a.ankle_height + 0.005,
           box_inertia(m.foot, plate), "",
           Urdf::box_visual(0.25 * a.foot_length, 0, -a.ankle_height + 0.005, plate, "exo"));
    u.joint(p + "ankle_abd_add", "revolute", p + "ankle_b", p + "foot", 0, 0, 0,
            sy > 0 ? "0 0 1" : "0 0 -1", -20 * kDeg, 20 * kDeg, 0);
  }
  return u.str();
}

}  // namespace exo::sim
