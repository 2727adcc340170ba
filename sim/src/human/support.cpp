#include "exo/sim/human/support.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace exo::sim::human {
namespace {

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

Eigen::Vector2d nearest_on_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                   const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = b - a;
  const double l2 = d.squaredNorm();
  const double s = l2 > 0.0 ? std::clamp((p - a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return a + s * d;
}

}  // namespace

Eigen::Vector2d Sole::axis() const noexcept { return {std::cos(yaw_rad), std::sin(yaw_rad)}; }

Sole Sole::shrunk(double margin_m) const noexcept {
  Sole s = *this;
  s.half = (half.array() - margin_m).cwiseMax(1e-3);
  return s;
}

bool Sole::contains(const Eigen::Vector2d& p) const noexcept {
  const Eigen::Vector2d ax = axis();
  const Eigen::Vector2d d = p - centre;
  const double along = d.dot(ax), across = cross(ax, d);
  return std::abs(along) <= half.x() + 1e-12 && std::abs(across) <= half.y() + 1e-12;
}

Eigen::Vector2d Sole::project(const Eigen::Vector2d& p) const noexcept {
  const Eigen::Vector2d ax = axis();
  const Eigen::Vector2d side(-ax.y(), ax.x());
  const Eigen::Vector2d d = p - centre;
  const double along = std::clamp(d.dot(ax), -half.x(), half.x());
  const double across = std::clamp(d.dot(side), -half.y(), half.y());
  return centre + along * ax + across * side;
}

std::array<Eigen::Vector2d, 4> Sole::corners() const noexcept {
  const Eigen::Vector2d ax = axis() * half.x();
  const Eigen::Vector2d side = Eigen::Vector2d(-axis().y(), axis().x()) * half.y();
  return {centre - ax - side, centre + ax - side, centre + ax + side, centre - ax + side};
}

SupportPolygon SupportPolygon::of(const Sole* soles, int count, double margin_m) noexcept {
  // Andrew's monotone chain over the soles' corners
  std::array<Eigen::Vector2d, 8> pts{};
  int n = 0;
  for (int i = 0; i < std::clamp(count, 0, 2); ++i) {
    for (const Eigen::Vector2d& c : soles[i].shrunk(margin_m).corners()) pts[n++] = c;
  }
  const auto before = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  };
  for (std::size_t i = 1; i < static_cast<std::size_t>(n); ++i) {  // insertion sort: n <= 8
    for (std::size_t j = i; j > 0 && before(pts[j], pts[j - 1]); --j) std::swap(pts[j], pts[j - 1]);
  }
  SupportPolygon h;
  std::array<Eigen::Vector2d, 16> hull{};
  int k = 0;
  for (int i = 0; i < n; ++i) {
    while (k >= 2 && cross(hull[k - 1] - hull[k - 2], pts[i] - hull[k - 2]) <= 1e-14) --k;
    hull[k++] = pts[i];
  }
  for (int i = n - 2, lower = k + 1; i >= 0; --i) {
    while (k >= lower && cross(hull[k - 1] - hull[k - 2], pts[i] - hull[k - 2]) <= 1e-14) --k;
    hull[k++] = pts[i];
  }
  h.size_ = std::min(std::max(k - 1, 0), 8);
  for (int i = 0; i < h.size_; ++i) h.v_[i] = hull[i];
  return h;
}

bool SupportPolygon::contains(const Eigen::Vector2d& p) const noexcept {
  if (size_ < 3) return false;
  for (int i = 0; i < size_; ++i) {
    if (cross(v_[(i + 1) % size_] - v_[i], p - v_[i]) < -1e-12) return false;
  }
  return true;
}

Eigen::Vector2d SupportPolygon::project(const Eigen::Vector2d& p) const noexcept {
  if (contains(p) || size_ == 0) return p;
  Eigen::Vector2d best = v_[0];
  double best_d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < size_; ++i) {
    const Eigen::Vector2d q = nearest_on_segment(v_[i], v_[(i + 1) % size_], p);
    const double d = (q - p).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = q;
    }
  }
  return best;
}

double SupportPolygon::signed_distance(const Eigen::Vector2d& p) const noexcept {
  if (size_ == 0) return std::numeric_limits<double>::infinity();
  if (!contains(p)) return (project(p) - p).norm();
  double d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < size_; ++i) {
    d = std::min(d, (nearest_on_segment(v_[i], v_[(i + 1) % size_], p) - p).norm());
  }
  return -d;
}

double SupportPolygon::area() const noexcept {
  double a = 0.0;
  for (int i = 0; i < size_; ++i) a += cross(v_[i], v_[(i + 1) % size_]);
  return 0.5 * a;
}

Eigen::Vector2d distribute(const std::array<Sole, 2>& soles,
                           const std::array<Eigen::Vector2d, 2>& anchors, const Eigen::Vector2d& p,
                           const std::array<double, 2>& max_share,
                           std::array<FootShare, 2>& out) noexcept {
  const Eigen::Vector2d line = anchors[1] - anchors[0];
  const double length = std::max(line.norm(), 1e-6);
  const Eigen::Vector2d u = line / length;
  const Eigen::Vector2d n(-u.y(), u.x());
  const double lambda = (p - anchors[0]).dot(u) / length;
  const double across = (p - anchors[0]).dot(n);
  // load/unload: the share of foot 1 by the target's place along the line, within the caps
  double alpha = std::clamp(lambda, 0.0, 1.0);
  alpha = std::clamp(alpha, 1.0 - std::clamp(max_share[0], 0.0, 1.0),
                     std::max(std::clamp(max_share[1], 0.0, 1.0), 1.0 - max_share[0]));
  out[0].share = 1.0 - alpha;
  out[1].share = alpha;
  // ankle mechanism: the same offset across the line at both feet
  out[0].cop = anchors[0] + across * n;
  out[1].cop = anchors[1] + across * n;
  // what the shares leave of the target along the line goes to the more loaded foot's CoP
  const Eigen::Vector2d net = out[0].share * out[0].cop + out[1].share * out[1].cop;
  const int big = alpha > 0.5 ? 1 : 0;
  out[big].cop += (p - net) / std::max(out[big].share, 1e-6);
  for (int f = 0; f < 2; ++f) out[f].cop = soles[f].project(out[f].cop);
  return out[0].share * out[0].cop + out[1].share * out[1].cop;
}

}  // namespace exo::sim::human
