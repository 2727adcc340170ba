// monitor/include/exo/monitor/foxglove_scene.hpp: what Foxglove's 3D panel draws of a run, as the
// JSON messages of Foxglove's own schemas (foxglove.FrameTransforms and foxglove.SceneUpdate, the
// JSON Schemas of npm's @foxglove/schemas, built into foxglove_schemas.hpp):
//  - the frames: every link of the human and of the exoskeleton in its URDF parent's frame, each
//    body's root in "world", from sim/poses; with the URDFs exo_monitor serves at /models/ (a URDF
//    layer of the panel), the panel draws both bodies;
//  - the scene in "world": the support polygon (the soles in contact), the CoP, the DCM, the
//    balance-loss ellipse, the planned step, the last 8 landed steps and the push as an arrow at
//    its point of application; from sim/truth, exo/status and sim/perturbation.
// Not on the control path: exo_monitor builds them in its poll, for its Foxglove clients and MCAP.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "exo/sim/urdf_links.hpp"
#include "exo_msgs.h"

namespace exo::monitor {

/// The topic names and schema names of the two channels (Foxglove's 3D panel takes any topic of
/// these schemas).
inline constexpr const char* kFramesTopic = "sim/frames";
inline constexpr const char* kSceneTopic = "sim/scene";
inline constexpr const char* kFrameTransformsSchema = "foxglove.FrameTransforms";
inline constexpr const char* kSceneUpdateSchema = "foxglove.SceneUpdate";
/// The frame the scene and the bodies' roots are in (x forward, y left, z up).
inline constexpr const char* kWorldFrame = "world";

class FoxgloveScene {
 public:
  /// The bodies' links (sim::urdf_links of the URDFs served; exo: empty without one).
  FoxgloveScene(std::vector<sim::UrdfLink> human, std::vector<sim::UrdfLink> exo);

  /// The newest ground truth (CoP, DCM, contacts, the push's force); a foot that touches down
  /// adds a landed step.
  void truth(const msg::SimTruth& m);
  /// The controller's newest state (the balance-loss ellipse, the planned step).
  void status(const msg::ControllerStatus& m);
  /// A push sent: its height above the hips places the arrow.
  void push(const msg::PushRequest& m);
  /// A new run: no landed steps, no status, no push height yet.
  void reset();

  /// A foxglove.FrameTransforms message (JSON, into out) of one poses sample; time: the stamp of
  /// every transform (ns since the epoch, as the receive time of the message).
  void frame_transforms(const msg::BodyPoses& m, std::uint64_t time_ns, std::string& out) const;
  /// A foxglove.SceneUpdate message (JSON, into out) of the newest truth and status, the soles and
  /// the push's point placed by m. Every entity is sent each time (empty when there is nothing to
  /// show), so that one replaces the last by its id.
  void scene_update(const msg::BodyPoses& m, std::uint64_t time_ns, std::string& out) const;

  /// The landed steps kept (world x, y), oldest first.
  [[nodiscard]] const std::vector<std::array<double, 2>>& landed() const noexcept {
    return landed_;
  }

 private:
  std::vector<sim::UrdfLink> human_, exo_;
  std::array<int, 2> soles_{-1, -1};  ///< the human's left and right foot link (with a box)
  msg::SimTruth truth_{};
  msg::ControllerStatus status_{};
  bool have_truth_ = false, have_status_ = false;
  std::array<bool, 2> contact_{true, true};
  std::vector<std::array<double, 2>> landed_;
  double push_height_m_ = 0.3;  ///< exo_push's and the dashboard's default
};

/// The JSON Schemas of the two messages, from npm's @foxglove/schemas (empty when the build had
/// no monitor/web/node_modules: then the channels are not offered).
[[nodiscard]] std::string_view frame_transforms_schema() noexcept;
[[nodiscard]] std::string_view scene_update_schema() noexcept;

}  // namespace exo::monitor
