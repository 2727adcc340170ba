// sim/include/exo/sim/models.hpp
#pragma once
#include <Eigen/Core>
#include <string>

namespace exo::sim {

/// A subject, for the anthropometric tables.
struct Subject {
  double height_m = 1.68;  ///< the paper's mean subject (168.3 +- 3.8 cm)
  double mass_kg = 67.7;   ///< ... and 67.67 +- 5.51 kg
};

/// Throws std::invalid_argument unless 1.0 <= height <= 2.3 m and 25 <= mass <= 200 kg.
void validate(const Subject& subject);

/// Segment dimensions of a subject from Winter's anthropometric tables (Winter, Biomechanics and
/// Motor Control of Human Movement, 4th ed., Table 4.1), m and kg.
struct Anthropometry {
  double thigh_length, shank_length, foot_length, foot_width, ankle_height;
  double hip_half_width;  ///< half the distance between the hip joint centres
  double hat_length;      ///< greater trochanter -> glenohumeral joint
  double hat_mass, thigh_mass, shank_mass, foot_mass;
  double hip_height;  ///< hip joint centre above the ground, standing
};

[[nodiscard]] Anthropometry anthropometry(const Subject& subject);

/// URDF of the virtual human: a floating pelvis carrying the head-arms-trunk; per leg hip
/// abd/add, flex/ext and rotation, knee flex/ext, ankle plantar/dorsiflexion and
/// inversion/eversion, a box foot. Link frames sit on the joints; at zero angles the subject stands
/// upright.
[[nodiscard]] std::string human_urdf(const Subject& subject);

/// Joint angles of one leg of the virtual human (hip rotation held at zero), radians, in the
/// conventions of human_urdf: + = abduction, flexion, knee flexion, dorsiflexion, and the
/// inversion/eversion that keeps the sole level.
struct HumanLegAngles {
  double abd_add = 0.0, flex_ext = 0.0, knee = 0.0, ankle_pd = 0.0, ankle_ie = 0.0;
};

/// Analytic inverse kinematics of the virtual human's leg: the ankle at `ankle_from_hip` (pelvis
/// frame, from the hip joint centre), the knee bending backward, the sole level in the world for
/// a pelvis tilted by `pelvis_pitch` (about +y, + = leaning forward) and `pelvis_roll` (about +x).
/// `side` is +1 for the left leg, -1 for the right. A target out of reach is pulled in to 99.9 %
/// of the leg length along the same direction; the return value says whether that happened.
bool human_leg_ik(const Anthropometry& a, int side, const Eigen::Vector3d& ankle_from_hip,
                  double pelvis_pitch, double pelvis_roll, HumanLegAngles& out);

/// Forward kinematics of the same chain: the ankle relative to the hip joint centre, pelvis frame.
[[nodiscard]] Eigen::Vector3d human_leg_fk(const Anthropometry& a, int side,
                                           const HumanLegAngles& q);

/// The support polygon of two soles of one heading, each its centre +- `half` (x: half length,
/// y: half width, already shrunk by any margin): the segment between the centres swept by the
/// sole, which is the convex hull of the two soles. `nearest` is the point of the region nearest
/// to p in the sole-scaled max norm (p itself when inside); returns whether p is inside.
bool support_region(const Eigen::Vector2d& c0, const Eigen::Vector2d& c1,
                    const Eigen::Vector2d& half, const Eigen::Vector2d& p,
                    Eigen::Vector2d& nearest);

/// URDF of an autonomyo-like exoskeleton (paper Sec. III-A) fitted to the subject: a back module
/// with batteries and electronics; per leg actuated hip abd/add, hip flex/ext and knee flex/ext, a
/// passive 3-DoF ankle and a foot plate. About 20 kg. Same pelvis frame as the human.
[[nodiscard]] std::string exo_urdf(const Subject& subject);

/// Exoskeleton mass distribution (kg) and the reasoning behind it.
struct ExoMasses {
  double back = 12.6;   ///< back module: 6 actuators (paper: "mainly placed in the back modules"),
                        ///< batteries, BeagleBone
  double hip = 0.6;     ///< abd/add link (ball-screw housing)
  double thigh = 1.2;   ///< carbon/aluminium thigh bar with cable pulleys and torque sensor
  double shank = 1.0;   ///< shank bar with the knee pulley
  double ankle = 0.05;  ///< passive ankle gimbal parts (each of two)
  double foot = 0.75;   ///< foot plate with the foot cuff
};

[[nodiscard]] double exo_total_mass();

}  // namespace exo::sim
