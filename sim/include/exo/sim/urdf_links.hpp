// sim/include/exo/sim/urdf_links.hpp: a URDF's links as viewers and loggers need them (names,
// parents, collision boxes), in MultiBody's order; without Bullet, for the monitor's use.
#pragma once
#include <Eigen/Core>
#include <stdexcept>
#include <string>
#include <vector>

namespace exo::sim {

/// Thrown on a URDF that cannot be built; names the file, link or joint.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The link names of a URDF in MultiBody's order (the root first, then depth-first: the order of
/// MultiBody::link_names and of Simulator::poses). Throws ModelError naming source.
[[nodiscard]] std::vector<std::string> urdf_link_names(const std::string& urdf_text,
                                                       const std::string& source);

/// A URDF link as a viewer needs it: its parent's index in the same order (-1: the root) and its
/// collision boxes in the link frame (e.g. the soles, whose corners outline the support polygon).
struct UrdfLink {
  struct Box {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    Eigen::Vector3d size = Eigen::Vector3d::Zero();
  };
  std::string name;
  int parent = -1;
  std::vector<Box> boxes;
};

/// The links of a URDF in the order of urdf_link_names. Throws ModelError naming source.
[[nodiscard]] std::vector<UrdfLink> urdf_links(const std::string& urdf_text,
                                               const std::string& source);

}  // namespace exo::sim
