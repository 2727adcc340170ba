#include "exo/monitor/foxglove_scene.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "exo/sim/human/support.hpp"
#include "foxglove_schemas.hpp"

namespace exo::monitor {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr std::size_t kLandedKept = 8;

struct Rgba {
  double r, g, b, a;
};
// the dashboard's colours (monitor/web/src/scene3d.ts)
constexpr Rgba kSupport{0.17, 0.54, 0.24, 1.0};
constexpr Rgba kCop{0.94, 0.55, 0.0, 1.0};
constexpr Rgba kDcm{0.68, 0.24, 0.79, 1.0};
constexpr Rgba kEllipse{0.79, 0.16, 0.16, 1.0};
constexpr Rgba kPlan{0.17, 0.54, 0.24, 0.8};
constexpr Rgba kLanded{0.29, 0.31, 0.34, 0.8};
constexpr Rgba kPush{0.78, 0.16, 0.16, 1.0};

/// Appends JSON to a string: numbers to 7 significant digits (10 um at 10 m from the origin: for
/// viewing; the shortest exact form made the frames 1.24x longer), never NaN or infinite, which
/// JSON has not (0 instead).
class Out {
 public:
  explicit Out(std::string& s) : s_(s) {}
  Out& raw(std::string_view t) {
    s_.append(t);
    return *this;
  }
  Out& num(double v) {
    if (!std::isfinite(v)) v = 0.0;
    char b[32];
    const auto r = std::to_chars(b, b + sizeof b, v, std::chars_format::general, 7);
    s_.append(b, r.ptr);
    return *this;
  }
  Out& integer(std::uint64_t v) {
    char b[24];
    const auto r = std::to_chars(b, b + sizeof b, v);
    s_.append(b, r.ptr);
    return *this;
  }
  /// A string (a URDF's link name may hold anything XML allows).
  Out& str(std::string_view t) {
    s_.push_back('"');
    for (const char c : t) {
      if (c == '"' || c == '\\') {
        s_.push_back('\\');
        s_.push_back(c);
      } else if (static_cast<unsigned char>(c) < 0x20) {
        char u[8];
        std::snprintf(u, sizeof u, "\\u%04x", static_cast<unsigned>(c));
        s_.append(u);
      } else {
        s_.push_back(c);
      }
    }
    s_.push_back('"');
    return *this;
  }
  Out& time(std::uint64_t ns) {
    return raw("{\"sec\":")
        .integer(ns / 1'000'000'000u)
        .raw(",\"nsec\":")
        .integer(ns % 1'000'000'000u)
        .raw("}");
  }
  Out& vec(const Vector3d& v) {
    return raw("{\"x\":").num(v.x()).raw(",\"y\":").num(v.y()).raw(",\"z\":").num(v.z()).raw("}");
  }
  Out& quat(const Quaterniond& q) {
    return raw("{\"x\":")
        .num(q.x())
        .raw(",\"y\":")
        .num(q.y())
        .raw(",\"z\":")
        .num(q.z())
        .raw(",\"w\":")
        .num(q.w())
        .raw("}");
  }
  Out& pose(const Vector3d& p, const Quaterniond& q = Quaterniond::Identity()) {
    return raw("{\"position\":").vec(p).raw(",\"orientation\":").quat(q).raw("}");
  }
  Out& colour(const Rgba& c) {
    return raw("{\"r\":")
        .num(c.r)
        .raw(",\"g\":")
        .num(c.g)
        .raw(",\"b\":")
        .num(c.b)
        .raw(",\"a\":")
        .num(c.a)
        .raw("}");
  }

 private:
  std::string& s_;
};

/// One link's world pose from a sample.
void link_pose(const msg::LinkPose& l, Vector3d& p, Quaterniond& q) {
  p = Vector3d(l.position_m()[0], l.position_m()[1], l.position_m()[2]);
  q = Quaterniond(l.orientation_xyzw()[3], l.orientation_xyzw()[0], l.orientation_xyzw()[1],
                  l.orientation_xyzw()[2]);
  if (!(q.norm() > 1e-9)) q = Quaterniond::Identity();  // none, or not a number
  q.normalize();
}

void entity_open(Out& o, bool& first, std::uint64_t time_ns, const char* id) {
  o.raw(first ? "" : ",").raw("{\"timestamp\":").time(time_ns).raw(",\"frame_id\":");
  o.str(kWorldFrame).raw(",\"id\":").str(id);
  o.raw(",\"lifetime\":{\"sec\":0,\"nsec\":0},\"frame_locked\":false,\"metadata\":[]");
  first = false;
}

/// The primitive arrays an entity has not written yet, then its end.
void entity_close(Out& o, std::initializer_list<const char*> written) {
  for (const char* key :
       {"arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"})
    if (std::find_if(written.begin(), written.end(),
                     [&](const char* w) { return std::string_view(w) == key; }) == written.end())
      o.raw(",\"").raw(key).raw("\":[]");
  o.raw("}");
}

void sphere(Out& o, const Vector3d& at, double diameter, const Rgba& c) {
  o.raw("{\"pose\":").pose(at).raw(",\"size\":").vec(Vector3d::Constant(diameter));
  o.raw(",\"color\":").colour(c).raw("}");
}

void disc(Out& o, const Vector3d& at, double diameter, const Rgba& c) {
  o.raw("{\"pose\":").pose(at).raw(",\"size\":").vec(Vector3d(diameter, diameter, 0.004));
  o.raw(",\"bottom_scale\":1,\"top_scale\":1,\"color\":").colour(c).raw("}");
}

void line_loop(Out& o, const std::vector<Vector3d>& points, const Rgba& c) {
  o.raw("{\"type\":1,\"pose\":").pose(Vector3d::Zero());
  o.raw(",\"thickness\":0.006,\"scale_invariant\":false,\"points\":[");
  for (std::size_t i = 0; i < points.size(); ++i) o.raw(i ? "," : "").vec(points[i]);
  o.raw("],\"color\":").colour(c).raw(",\"colors\":[],\"indices\":[]}");
}

}  // namespace

FoxgloveScene::FoxgloveScene(std::vector<sim::UrdfLink> human, std::vector<sim::UrdfLink> exo)
    : human_(std::move(human)), exo_(std::move(exo)) {
  for (std::size_t i = 0; i < human_.size(); ++i) {
    const std::string& n = human_[i].name;
    if (human_[i].boxes.empty() || n.find("foot") == std::string::npos) continue;
    if (n.find("left") != std::string::npos) soles_[0] = static_cast<int>(i);
    if (n.find("right") != std::string::npos) soles_[1] = static_cast<int>(i);
  }
  landed_.reserve(kLandedKept + 1);
}

void FoxgloveScene::reset() {
  have_truth_ = have_status_ = false;
  contact_ = {true, true};
  landed_.clear();
  push_height_m_ = 0.3;
}

void FoxgloveScene::truth(const msg::SimTruth& m) {
  for (int f = 0; f < 2; ++f) {
    // a touchdown: the foot's place (relative to the support centre at t = 0, made world)
    if (m.foot_contact()[f] && !contact_[f] && have_truth_) {
      landed_.push_back(
          {m.foot_centre_x_m()[f] + m.origin_m()[0], m.foot_centre_y_m()[f] + m.origin_m()[1]});
      if (landed_.size() > kLandedKept) landed_.erase(landed_.begin());
    }
    contact_[f] = m.foot_contact()[f];
  }
  truth_ = m;
  have_truth_ = true;
}

void FoxgloveScene::status(const msg::ControllerStatus& m) {
  status_ = m;
  have_status_ = true;
}

void FoxgloveScene::push(const msg::PushRequest& m) {
  if (std::isfinite(m.height_m())) push_height_m_ = m.height_m();
}

void FoxgloveScene::frame_transforms(const msg::BodyPoses& m, std::uint64_t time_ns,
                                     std::string& out) const {
  out.clear();
  Out o(out);
  o.raw("{\"transforms\":[");
  bool first = true;
  const auto body = [&](const std::vector<sim::UrdfLink>& links, const auto& poses, int n) {
    n = std::min<int>(n, static_cast<int>(std::min<std::size_t>(links.size(), poses.size())));
    for (int i = 0; i < n; ++i) {
      Vector3d p;
      Quaterniond q;
      link_pose(poses[i], p, q);
      const int parent = links[i].parent;
      if (parent >= 0 && parent < n) {
        // in the parent's frame: T = P_parent^-1 P_child
        Vector3d pp;
        Quaterniond qp;
        link_pose(poses[parent], pp, qp);
        p = qp.conjugate() * (p - pp);
        q = qp.conjugate() * q;
      }
      o.raw(first ? "{" : ",{").raw("\"timestamp\":").time(time_ns).raw(",\"parent_frame_id\":");
      o.str(parent >= 0 && parent < n ? links[parent].name : kWorldFrame);
      o.raw(",\"child_frame_id\":").str(links[i].name);
      o.raw(",\"translation\":").vec(p).raw(",\"rotation\":").quat(q.normalized()).raw("}");
      first = false;
    }
  };
  body(human_, m.human(), m.human_links());
  body(exo_, m.exo(), m.exo_links());
  o.raw("]}");
}

void FoxgloveScene::scene_update(const msg::BodyPoses& m, std::uint64_t time_ns,
                                 std::string& out) const {
  out.clear();
  Out o(out);
  o.raw("{\"deletions\":[],\"entities\":[");
  bool first = true;
  constexpr double kFloor = 0.003;  // just above the floor, under the feet

  // the support polygon: the hull of the soles of the feet in contact (the human model's own,
  // sim/human/support.hpp), each sole its foot box's footprint under the foot's heading
  entity_open(o, first, time_ns, "support_polygon");
  o.raw(",\"lines\":[");
  std::array<sim::human::Sole, 2> soles{};
  int n_soles = 0;
  for (int f = 0; f < 2; ++f) {
    const int s = soles_[f];
    if (s < 0 || s >= m.human_links() || !have_truth_ || !truth_.foot_contact()[f]) continue;
    Vector3d p;
    Quaterniond q;
    link_pose(m.human()[s], p, q);
    const sim::UrdfLink::Box& b = human_[s].boxes.front();
    const Vector3d centre = p + q * b.centre, along = q * Vector3d::UnitX();
    soles[n_soles].centre = centre.head<2>();
    soles[n_soles].yaw_rad = std::atan2(along.y(), along.x());
    soles[n_soles].half = 0.5 * b.size.head<2>();
    ++n_soles;
  }
  const sim::human::SupportPolygon polygon =
      sim::human::SupportPolygon::of(soles.data(), n_soles, 0.0);
  if (polygon.size() >= 3) {
    std::vector<Vector3d> outline;
    outline.reserve(static_cast<std::size_t>(polygon.size()));
    for (int i = 0; i < polygon.size(); ++i)
      outline.emplace_back(polygon.vertex(i).x(), polygon.vertex(i).y(), kFloor);
    line_loop(o, outline, kSupport);
  }
  o.raw("]");
  entity_close(o, {"lines"});

  // the CoP and the DCM (sim/truth: world)
  entity_open(o, first, time_ns, "cop_dcm");
  o.raw(",\"spheres\":[");
  if (have_truth_) {
    sphere(o, Vector3d(truth_.cop_m()[0], truth_.cop_m()[1], kFloor), 0.03, kCop);
    o.raw(",");
    sphere(o, Vector3d(truth_.dcm_m()[0], truth_.dcm_m()[1], kFloor), 0.044, kDcm);
  }
  o.raw("]");
  entity_close(o, {"spheres"});

  const double ox = have_truth_ ? truth_.origin_m()[0] : 0.0;
  const double oy = have_truth_ ? truth_.origin_m()[1] : 0.0;
  // the balance-loss ellipse (x - c)^T cov^-1 (x - c) = threshold, c the support centre plus the
  // calibrated sway mean (exo/status: relative to the support centre at t = 0)
  entity_open(o, first, time_ns, "balance_loss_ellipse");
  o.raw(",\"lines\":[");
  if (have_status_) {
    const double a = status_.balance_covariance_m2()[0], b = status_.balance_covariance_m2()[1],
                 d = status_.balance_covariance_m2()[2], thr = status_.balance_threshold();
    if (a > 0 && d > 0 && thr > 0 && std::isfinite(a + b + d + thr)) {
      const double cx = status_.support_centre_m()[0] + status_.balance_mean_m()[0] + ox;
      const double cy = status_.support_centre_m()[1] + status_.balance_mean_m()[1] + oy;
      const double tr = a + d, det = a * d - b * b;
      const double disc2 = std::sqrt(std::max(0.0, tr * tr / 4 - det));
      const double l1 = tr / 2 + disc2, l2 = std::max(0.0, tr / 2 - disc2);
      const double ang = std::atan2(l1 - a, b != 0.0 ? b : 1e-12);
      constexpr int kPoints = 48;
      std::vector<Vector3d> outline;
      outline.reserve(kPoints);
      for (int k = 0; k < kPoints; ++k) {
        const double s = 2 * std::numbers::pi * k / kPoints;
        const double u = std::sqrt(thr * l1) * std::cos(s), v = std::sqrt(thr * l2) * std::sin(s);
        outline.emplace_back(cx + u * std::cos(ang) - v * std::sin(ang),
                             cy + u * std::sin(ang) + v * std::cos(ang), kFloor);
      }
      line_loop(o, outline, kEllipse);
    }
  }
  o.raw("]");
  entity_close(o, {"lines"});

  // the planned step (while a step is under way) and the landed ones
  entity_open(o, first, time_ns, "planned_step");
  o.raw(",\"cylinders\":[");
  if (have_status_ && status_.step_active() && status_.step_duration_s() > 0)
    disc(o, Vector3d(status_.cop_target_m()[0] + ox, status_.cop_target_m()[1] + oy, kFloor), 0.08,
         kPlan);
  o.raw("]");
  entity_close(o, {"cylinders"});
  entity_open(o, first, time_ns, "landed_steps");
  o.raw(",\"cylinders\":[");
  for (std::size_t i = 0; i < landed_.size(); ++i) {
    o.raw(i ? "," : "");
    disc(o, Vector3d(landed_[i][0], landed_[i][1], kFloor), 0.07, kLanded);
  }
  o.raw("]");
  entity_close(o, {"cylinders"});

  // the push: an arrow ending at its point of application, height_m above the hips on the
  // pelvis' z axis, 0.1 m per 100 N (as the dashboard draws it)
  entity_open(o, first, time_ns, "push");
  o.raw(",\"arrows\":[");
  const Vector3d force = have_truth_ ? Vector3d(truth_.push_force_n()[0], truth_.push_force_n()[1],
                                                truth_.push_force_n()[2])
                                     : Vector3d::Zero();
  if (force.norm() > 1.0 && m.human_links() > 0 && std::isfinite(force.norm())) {
    Vector3d pelvis;
    Quaterniond q;
    link_pose(m.human()[0], pelvis, q);
    const Vector3d at = pelvis + push_height_m_ * (q * Vector3d::UnitZ());
    const double len = force.norm() / 1000.0;
    const Vector3d dir = force.normalized();
    const double head = std::min(0.1, 0.4 * len);
    o.raw("{\"pose\":").pose(at - len * dir, Quaterniond::FromTwoVectors(Vector3d::UnitX(), dir));
    o.raw(",\"shaft_length\":").num(len - head).raw(",\"shaft_diameter\":0.02");
    o.raw(",\"head_length\":").num(head).raw(",\"head_diameter\":0.05,\"color\":").colour(kPush);
    o.raw("}");
  }
  o.raw("]");
  entity_close(o, {"arrows"});
  o.raw("]}");
}

std::string_view frame_transforms_schema() noexcept { return kFoxgloveFrameTransformsJsonSchema; }
std::string_view scene_update_schema() noexcept { return kFoxgloveSceneUpdateJsonSchema; }

}  // namespace exo::monitor
