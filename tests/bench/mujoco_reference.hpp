// tests/bench/mujoco_reference.hpp: MuJoCo (Debian's libmujoco-dev, a benchmark dependency only)
// stepping exohil's own human, for exo_sim_bench's reference figure: models/human.urdf as MuJoCo's
// compiler converts it (its collision boxes: the trunk and the two feet; the visuals dropped, as
// MuJoCo does for a URDF), given a floating base and a floor plane, at exohil's 2 kHz physics
// step, standing on its box feet with a spring-damper in every joint holding the pose (MuJoCo's
// own joint stiffness and damping, the damping implicit in its Euler integrator: an explicit PD
// made the light foot links unstable within 5 s). The human model's own controller is not in
// MuJoCo.
#pragma once
#include <mujoco/mujoco.h>

#include <unistd.h>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>

#include "exo/sim/models.hpp"

namespace exo::bench {

class MujocoHuman {
 public:
  /// The default subject's human (as models/human.urdf), standing; std::runtime_error with
  /// MuJoCo's message when it cannot load it.
  MujocoHuman() {
    // MuJoCo's warnings to stderr, not to a MUJOCO_LOG.TXT in the working directory
    mju_user_warning = [](const char* message) { std::fprintf(stderr, "MuJoCo: %s\n", message); };
    namespace fs = std::filesystem;
    const fs::path dir =
        fs::temp_directory_path() / ("exohil_mujoco_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const sim::Subject subject;
    const std::string urdf_text = sim::human_urdf(subject);
    std::ofstream(dir / "human.urdf") << urdf_text;
    char error[1000] = "";
    mjModel* urdf = mj_loadXML((dir / "human.urdf").c_str(), nullptr, error, sizeof error);
    if (urdf == nullptr)
      throw std::runtime_error(std::string("MuJoCo cannot load the URDF: ") + error);
    mj_saveLastXML((dir / "converted.xml").c_str(), urdf, error, sizeof error);
    mj_deleteModel(urdf);
    std::ostringstream text;
    text << std::ifstream(dir / "converted.xml").rdbuf();
    std::string xml = text.str();
    // a floating pelvis and a floor, which URDF cannot say: MuJoCo welds a URDF's root link to
    // the world (its geoms in the worldbody, its inertial dropped), so everything in the
    // worldbody goes into a body "pelvis" with a free joint and the root link's inertial
    const std::string open = "<worldbody>", close = "</worldbody>";
    const auto world = xml.find(open), end = xml.find(close);
    const std::smatch inertial = root_inertial(urdf_text);
    if (world == std::string::npos || end == std::string::npos || inertial.empty())
      throw std::runtime_error(
          "MuJoCo's conversion of the URDF has no worldbody, or the URDF's "
          "root link no inertial");
    const double standing = sim::anthropometry(subject).hip_height + 0.001;  // soles on the floor
    xml.insert(end, "</body>");
    xml.insert(world + open.size(),
               "<geom name=\"floor\" type=\"plane\" size=\"20 20 0.1\"/><body name=\"pelvis\" "
               "pos=\"0 0 " +
                   std::to_string(standing) + "\"><freejoint/><inertial pos=\"" +
                   inertial[1].str() + "\" mass=\"" + inertial[2].str() + "\" diaginertia=\"" +
                   inertial[3].str() + " " + inertial[4].str() + " " + inertial[5].str() + "\"/>");
    std::ofstream(dir / "standing.xml") << xml;
    model_ = mj_loadXML((dir / "standing.xml").c_str(), nullptr, error, sizeof error);
    fs::remove_all(dir);
    if (model_ == nullptr) throw std::runtime_error(std::string("MuJoCo: ") + error);
    model_->opt.timestep = 0.0005;  // exohil's physics step (2 kHz)
    for (int j = 0; j < model_->njnt; ++j) {
      if (model_->jnt_type[j] != mjJNT_HINGE) continue;
      model_->jnt_stiffness[j] = kStiffness;  // toward the standing pose (qpos_spring = 0)
      model_->dof_damping[model_->jnt_dofadr[j]] = kDamping;
    }
    data_ = mj_makeData(model_);
    mj_forward(model_, data_);
  }
  ~MujocoHuman() {
    mj_deleteData(data_);
    mj_deleteModel(model_);
  }
  MujocoHuman(const MujocoHuman&) = delete;
  MujocoHuman& operator=(const MujocoHuman&) = delete;

  /// One 1 ms tick: two physics steps.
  void tick() {
    mj_step(model_, data_);
    mj_step(model_, data_);
  }

  [[nodiscard]] double pelvis_height() const { return data_->qpos[2]; }
  [[nodiscard]] int contacts() const { return data_->ncon; }
  [[nodiscard]] int bodies() const { return model_->nbody; }
  [[nodiscard]] int dofs() const { return model_->nv; }
  /// Times MuJoCo found the simulation unstable (and reset it): 0 for a figure worth quoting.
  [[nodiscard]] int instabilities() const { return data_->warning[mjWARN_BADQACC].number; }

 private:
  /// The root link's inertial in the URDF: origin xyz, mass, ixx, iyy, izz.
  static std::smatch root_inertial(const std::string& urdf) {
    static const std::regex kInertial(
        "<inertial><origin xyz='([^']*)'/><mass value='([^']*)'/><inertia ixx='([^']*)' "
        "iyy='([^']*)' izz='([^']*)'");
    std::smatch m;
    std::regex_search(urdf, m, kInertial);
    return m;
  }
  // stiffer than the body's toppling gradient m g h (about 660 N m/rad at the ankles): it stands
  static constexpr double kStiffness = 2000.0, kDamping = 40.0;  // N m/rad, N m s/rad
  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
};

}  // namespace exo::bench
