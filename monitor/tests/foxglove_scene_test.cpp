// Foxglove's frames and scene (foxglove_scene.hpp): the messages follow the JSON Schemas of npm's
// @foxglove/schemas (every key known, every type, range and constant as the schema says), the
// frames composed from "world" down each URDF chain give back every link's pose, and the scene
// places the support polygon, the CoP and DCM, the balance-loss ellipse, the steps and the push.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <random>

#include "exo/monitor/foxglove_scene.hpp"
#include "exo/sim/models.hpp"

namespace exo::monitor {
namespace {

using json = nlohmann::json;
using Eigen::Quaterniond;
using Eigen::Vector3d;

/// Where value breaks schema ("" when it does not): JSON Schema's type, properties (a key the
/// schema does not name counts as an error: a misspelt field is ignored by Foxglove), items,
/// required, minimum, maximum and oneOf of consts, the keywords @foxglove/schemas uses.
std::string violation(const json& schema, const json& value, const std::string& at) {
  if (schema.contains("oneOf")) {
    for (const json& option : schema["oneOf"])
      if (option.contains("const") && option["const"] == value) return "";
    return at + ": " + value.dump() + " is none of the schema's constants";
  }
  const std::string type = schema.value("type", "");
  if (type == "object") {
    if (!value.is_object()) return at + ": not an object";
    for (const auto& [key, v] : value.items()) {
      std::string where = at;
      where += '.';
      where += key;
      if (!schema.contains("properties") || !schema["properties"].contains(key))
        return where + ": not in the schema";
      if (auto why = violation(schema["properties"][key], v, where); !why.empty()) return why;
    }
    for (const json& r : schema.value("required", json::array()))
      if (!value.contains(r.get<std::string>())) return at + ": no " + r.get<std::string>();
  } else if (type == "array") {
    if (!value.is_array()) return at + ": not an array";
    for (std::size_t i = 0; i < value.size(); ++i)
      if (auto why = violation(schema["items"], value[i], at + "[" + std::to_string(i) + "]");
          !why.empty())
        return why;
  } else if (type == "number" || type == "integer") {
    if (!value.is_number() || (type == "integer" && !value.is_number_integer()))
      return at + ": not a " + type;
    if (schema.contains("minimum") && value.get<double>() < schema["minimum"].get<double>())
      return at + ": below the minimum";
    if (schema.contains("maximum") && value.get<double>() > schema["maximum"].get<double>())
      return at + ": above the maximum";
  } else if (type == "string") {
    if (!value.is_string()) return at + ": not a string";
  } else if (type == "boolean") {
    if (!value.is_boolean()) return at + ": not a boolean";
  }
  return "";
}

void set_pose(msg::LinkPose& l, const Vector3d& p, const Quaterniond& q) {
  l.position_m({p.x(), p.y(), p.z()});
  l.orientation_xyzw({q.x(), q.y(), q.z(), q.w()});
}

class SceneTest : public ::testing::Test {
 protected:
  SceneTest()
      : human_(sim::urdf_links(sim::human_urdf(sim::Subject{}), "human")),
        exo_(sim::urdf_links(sim::exo_urdf(sim::Subject{}), "exo")),
        scene_(human_, exo_) {
    // every link somewhere: random world poses (the frames' maths needs no joints)
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const auto random_pose = [&](msg::LinkPose& l) {
      set_pose(l, Vector3d(u(rng), u(rng), 1.0 + u(rng)),
               Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized());
    };
    poses_.human_links(static_cast<std::uint8_t>(human_.size()));
    poses_.exo_links(static_cast<std::uint8_t>(exo_.size()));
    for (std::size_t i = 0; i < human_.size(); ++i) random_pose(poses_.human()[i]);
    for (std::size_t i = 0; i < exo_.size(); ++i) random_pose(poses_.exo()[i]);
    truth_.foot_contact({true, true});
    truth_.origin_m({0.5, -0.2});
  }
  /// The human's link index by name.
  int human(const std::string& name) const {
    for (std::size_t i = 0; i < human_.size(); ++i)
      if (human_[i].name == name) return static_cast<int>(i);
    return -1;
  }
  json scene() const {
    std::string text;
    scene_.scene_update(poses_, 1'700'000'000'123'456'789ull, text);
    return json::parse(text);
  }
  /// The entity of that id.
  static json entity(const json& s, const std::string& id) {
    for (const json& e : s["entities"])
      if (e["id"] == id) return e;
    ADD_FAILURE() << "no entity " << id;
    return json::object();
  }

  std::vector<sim::UrdfLink> human_, exo_;
  FoxgloveScene scene_;
  msg::BodyPoses poses_;
  msg::SimTruth truth_;
};

TEST_F(SceneTest, TheSchemasAreFoxglovesFromNpm) {
  if (frame_transforms_schema().empty()) GTEST_SKIP() << "built without @foxglove/schemas";
  const json frames = json::parse(frame_transforms_schema());
  const json scene = json::parse(scene_update_schema());
  EXPECT_EQ(frames["title"], kFrameTransformsSchema);
  EXPECT_EQ(scene["title"], kSceneUpdateSchema);
  EXPECT_TRUE(frames["properties"]["transforms"]["items"]["properties"].contains("child_frame_id"));
  EXPECT_TRUE(scene["properties"]["entities"]["items"]["properties"].contains("arrows"));
}

TEST_F(SceneTest, TheSchemaCheckFindsWhatFoxgloveWouldNotRead) {
  if (scene_update_schema().empty()) GTEST_SKIP() << "built without @foxglove/schemas";
  const json schema = json::parse(scene_update_schema());
  scene_.truth(truth_);
  const json good = scene();
  ASSERT_EQ(violation(schema, good, "s"), "");
  // one field wrong at a time, each a kind of check
  const auto broken = [&](const std::function<void(json&)>& change) {
    json s = good;
    change(s);
    return violation(schema, s, "s");
  };
  EXPECT_NE(broken([](json& s) { s["entities"][0]["idd"] = "x"; }), "");                // key
  EXPECT_NE(broken([](json& s) { s["entities"][0]["id"] = 3; }), "");                   // type
  EXPECT_NE(broken([](json& s) { s["entities"][0]["lines"][0]["type"] = 7; }), "");     // oneOf
  EXPECT_NE(broken([](json& s) { s["entities"][0]["timestamp"]["sec"] = -1; }), "");    // minimum
  EXPECT_NE(broken([](json& s) { s["entities"][0]["timestamp"]["nsec"] = 2e9; }), "");  // maximum
  EXPECT_NE(broken([](json& s) { s["entities"][0]["lines"][0]["thickness"] = "0.5"; }), "");
  EXPECT_NE(broken([](json& s) { s["entities"][0].erase("frame_id"); }), "");            // required
  EXPECT_NE(broken([](json& s) { s["entities"][1]["spheres"] = json::object(); }), "");  // array
  EXPECT_EQ(broken([](json& s) { s["entities"][0]["lines"][0]["type"] = 2; }), "");
}

TEST_F(SceneTest, FramesFollowTheSchemaAndComposeBackToEveryLinksPose) {
  std::string text;
  scene_.frame_transforms(poses_, 1'700'000'000'123'456'789ull, text);
  const json m = json::parse(text);
  if (!frame_transforms_schema().empty()) {
    EXPECT_EQ(violation(json::parse(frame_transforms_schema()), m, "FrameTransforms"), "");
  }
  ASSERT_EQ(m["transforms"].size(), human_.size() + exo_.size());
  EXPECT_EQ(m["transforms"][0]["timestamp"]["sec"], 1'700'000'000);
  EXPECT_EQ(m["transforms"][0]["timestamp"]["nsec"], 123'456'789);
  // compose each frame from "world" down its parents
  std::map<std::string, std::pair<std::string, Eigen::Isometry3d>> tf;
  for (const json& t : m["transforms"]) {
    Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
    x.translation() = Vector3d(t["translation"]["x"], t["translation"]["y"], t["translation"]["z"]);
    x.linear() =
        Quaterniond(t["rotation"]["w"], t["rotation"]["x"], t["rotation"]["y"], t["rotation"]["z"])
            .toRotationMatrix();
    EXPECT_TRUE(tf.emplace(t["child_frame_id"], std::make_pair(t["parent_frame_id"], x)).second)
        << "two transforms of " << t["child_frame_id"];
  }
  const auto world = [&](std::string frame) {
    Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
    for (int depth = 0; frame != kWorldFrame && depth < 64; ++depth) {
      const auto& [parent, t] = tf.at(frame);
      x = t * x;
      frame = parent;
    }
    return x;
  };
  const auto check = [&](const std::vector<sim::UrdfLink>& links, const auto& poses) {
    for (std::size_t i = 0; i < links.size(); ++i) {
      const Eigen::Isometry3d x = world(links[i].name);
      const auto& p = poses[i].position_m();
      const auto& q = poses[i].orientation_xyzw();
      // (7 significant digits per number: a few um over a chain of 7 links)
      EXPECT_NEAR((x.translation() - Vector3d(p[0], p[1], p[2])).norm(), 0.0, 2e-5)
          << links[i].name;
      EXPECT_NEAR(Quaterniond(x.linear()).angularDistance(Quaterniond(q[3], q[0], q[1], q[2])), 0.0,
                  2e-5)
          << links[i].name;
    }
  };
  check(human_, poses_.human());
  check(exo_, poses_.exo());
  EXPECT_EQ(tf.at("pelvis").first, kWorldFrame);
  EXPECT_EQ(tf.at("exo_back").first, kWorldFrame);
  EXPECT_EQ(tf.at("left_thigh").first, "left_hip_flex");
}

TEST_F(SceneTest, TheSceneFollowsTheSchemaAndPlacesWhatTheRunShows) {
  // standing level: both soles flat, 0.2 m apart
  const Quaterniond level = Quaterniond::Identity();
  set_pose(poses_.human()[human("left_foot")], Vector3d(0.5, -0.1, 0.066), level);
  set_pose(poses_.human()[human("right_foot")], Vector3d(0.5, -0.3, 0.066), level);
  set_pose(poses_.human()[0], Vector3d(0.5, -0.2, 0.9), level);
  truth_.cop_m({0.52, -0.21});
  truth_.dcm_m({0.55, -0.19});
  scene_.truth(truth_);
  msg::ControllerStatus st;
  st.balance_covariance_m2({4e-4, 1e-4, 1e-4});
  st.balance_threshold(9.0);
  st.support_centre_m({0.01, 0.0});
  st.balance_mean_m({0.005, 0.002});
  st.step_active(true);
  st.step_duration_s(0.4);
  st.cop_target_m({0.3, 0.1});
  scene_.status(st);
  json s = scene();
  if (!scene_update_schema().empty()) {
    EXPECT_EQ(violation(json::parse(scene_update_schema()), s, "SceneUpdate"), "");
  }
  ASSERT_EQ(s["entities"].size(), 6u);

  // the support polygon: the corners of both soles, around both feet
  const json polygon = entity(s, "support_polygon")["lines"];
  ASSERT_EQ(polygon.size(), 1u);
  EXPECT_EQ(polygon[0]["type"], 1);  // LINE_LOOP
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const json& p : polygon[0]["points"]) {
    x0 = std::min<double>(x0, p["x"]), x1 = std::max<double>(x1, p["x"]);
    y0 = std::min<double>(y0, p["y"]), y1 = std::max<double>(y1, p["y"]);
  }
  const sim::Anthropometry a = sim::anthropometry(sim::Subject{});
  EXPECT_NEAR(x1 - x0, a.foot_length, 1e-6);
  EXPECT_NEAR(y1 - y0, 0.2 + a.foot_width, 1e-6);
  EXPECT_NEAR(x0, 0.5 + 0.25 * a.foot_length - 0.5 * a.foot_length, 1e-6);  // the heel

  const json spheres = entity(s, "cop_dcm")["spheres"];
  ASSERT_EQ(spheres.size(), 2u);
  EXPECT_DOUBLE_EQ(spheres[0]["pose"]["position"]["x"], 0.52);
  EXPECT_DOUBLE_EQ(spheres[1]["pose"]["position"]["y"], -0.19);

  // the ellipse: every point on (x - c)^T cov^-1 (x - c) = threshold, c = centre + mean + origin
  const json ellipse = entity(s, "balance_loss_ellipse")["lines"];
  ASSERT_EQ(ellipse.size(), 1u);
  Eigen::Matrix2d cov;
  cov << 4e-4, 1e-4, 1e-4, 1e-4;
  const Eigen::Vector2d c(0.015 + 0.5, 0.002 - 0.2);
  ASSERT_EQ(ellipse[0]["points"].size(), 48u);
  for (const json& p : ellipse[0]["points"]) {
    const Eigen::Vector2d d = Eigen::Vector2d(p["x"], p["y"]) - c;
    EXPECT_NEAR(d.dot(cov.inverse() * d), 9.0, 1e-3);
  }
  const json plan = entity(s, "planned_step")["cylinders"];
  ASSERT_EQ(plan.size(), 1u);
  EXPECT_NEAR(plan[0]["pose"]["position"]["x"], 0.8, 1e-6);
  EXPECT_NEAR(plan[0]["pose"]["position"]["y"], -0.1, 1e-6);
  EXPECT_TRUE(entity(s, "push")["arrows"].empty());
  EXPECT_TRUE(entity(s, "landed_steps")["cylinders"].empty());

  // the right foot lifts, then lands 0.3 m ahead: one landed step there; the polygon is the left
  // sole alone while it swings
  truth_.foot_contact({true, false});
  scene_.truth(truth_);
  s = scene();
  EXPECT_EQ(entity(s, "support_polygon")["lines"][0]["points"].size(), 4u);
  truth_.foot_contact({true, true});
  truth_.foot_centre_x_m({0.0, 0.3});
  truth_.foot_centre_y_m({0.1, -0.1});
  scene_.truth(truth_);
  s = scene();
  const json landed = entity(s, "landed_steps")["cylinders"];
  ASSERT_EQ(landed.size(), 1u);
  EXPECT_NEAR(landed[0]["pose"]["position"]["x"], 0.8, 1e-6);
  EXPECT_NEAR(landed[0]["pose"]["position"]["y"], -0.3, 1e-6);
  // the step no longer active: no plan
  st.step_active(false);
  scene_.status(st);
  EXPECT_TRUE(entity(scene(), "planned_step")["cylinders"].empty());

  // a 200 N push to the left, 0.4 m above the hips of a pelvis pitched 30 degrees forward: the
  // arrow ends at that point, along the force, 0.2 m long
  msg::PushRequest push;
  push.height_m(0.4);
  scene_.push(push);
  const Quaterniond pitch(Eigen::AngleAxisd(0.5236, Vector3d::UnitY()));
  set_pose(poses_.human()[0], Vector3d(0.5, -0.2, 0.9), pitch);
  truth_.push_force_n({0.0, 200.0, 0.0});
  scene_.truth(truth_);
  s = scene();
  const json arrows = entity(s, "push")["arrows"];
  ASSERT_EQ(arrows.size(), 1u);
  const json& pose = arrows[0]["pose"];
  const Quaterniond q(pose["orientation"]["w"], pose["orientation"]["x"], pose["orientation"]["y"],
                      pose["orientation"]["z"]);
  const double len =
      arrows[0]["shaft_length"].get<double>() + arrows[0]["head_length"].get<double>();
  EXPECT_NEAR(len, 0.2, 1e-6);
  const Vector3d tip =
      Vector3d(pose["position"]["x"], pose["position"]["y"], pose["position"]["z"]) +
      len * (q * Vector3d::UnitX());
  EXPECT_NEAR((tip - (Vector3d(0.5, -0.2, 0.9) + 0.4 * (pitch * Vector3d::UnitZ()))).norm(), 0.0,
              1e-5);
  EXPECT_NEAR((q * Vector3d::UnitX() - Vector3d::UnitY()).norm(), 0.0, 1e-5);
  if (!scene_update_schema().empty()) {
    EXPECT_EQ(violation(json::parse(scene_update_schema()), s, "SceneUpdate"), "");
  }

  // a new run forgets the steps
  scene_.reset();
  EXPECT_TRUE(entity(scene(), "landed_steps")["cylinders"].empty());
}

TEST_F(SceneTest, NotANumberIsNeverWrittenAsJsonHasNone) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  truth_.cop_m({nan, 0.1});
  truth_.push_force_n({nan, nan, nan});
  scene_.truth(truth_);
  poses_.human()[0].position_m({nan, 0.0, 1.0});
  poses_.human()[1].orientation_xyzw({nan, 0.0, 0.0, 1.0});
  std::string text;
  scene_.scene_update(poses_, 1, text);
  EXPECT_TRUE(json::accept(text)) << text.substr(0, 200);
  scene_.frame_transforms(poses_, 1, text);
  EXPECT_TRUE(json::accept(text));
  EXPECT_EQ(text.find("nan"), std::string::npos);
  // an orientation that is not a number is sent as none (the identity), not as a zero quaternion
  // Foxglove cannot use
  const json frames = json::parse(text);
  for (const json& t : frames["transforms"]) {
    const json& r = t["rotation"];
    EXPECT_NEAR(Eigen::Vector4d(r["x"], r["y"], r["z"], r["w"]).norm(), 1.0, 1e-6)
        << t["child_frame_id"];
  }
}

TEST_F(SceneTest, LinkNamesAreEscapedInTheJson) {
  std::vector<sim::UrdfLink> odd(1);
  odd[0].name = "a\"b\\c\n";
  const FoxgloveScene scene(odd, {});
  msg::BodyPoses p;
  p.human_links(1);
  std::string text;
  scene.frame_transforms(p, 1, text);
  ASSERT_TRUE(json::accept(text)) << text;
  EXPECT_EQ(json::parse(text)["transforms"][0]["child_frame_id"], "a\"b\\c\n");
}

TEST_F(SceneTest, ASampleWithFewerLinksThanTheModelSendsThoseItHas) {
  poses_.exo_links(0);
  std::string text;
  scene_.frame_transforms(poses_, 1, text);
  EXPECT_EQ(json::parse(text)["transforms"].size(), human_.size());
}

}  // namespace
}  // namespace exo::monitor
