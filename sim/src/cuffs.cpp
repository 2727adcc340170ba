// The cuffs between the person and the exoskeleton: where they strap on, and their 6-D
// spring-dampers each physics substep.
#include "simulator_impl.hpp"

namespace exo::sim {

void Simulator::Impl::strap_cuffs(const Anthropometry& a, const SimParams& p) {
  // cuffs: both frames coincide at strap-on; the points are mid-segment
  const MultiBody& h = *human_body;
  const MultiBody& e = *exo;
  cuffs[0] = {h.link("pelvis"), e.link("exo_back"), {0, 0, 0.1}, {0, 0, 0.1}};
  for (int leg = 0; leg < 2; ++leg) {
    const std::string s = leg == 0 ? "left" : "right";
    cuffs[1 + leg * 3] = {h.link(s + "_thigh"),
                          e.link("exo_" + s + "_thigh"),
                          {0, 0, -0.5 * a.thigh_length},
                          {0, 0, -0.5 * a.thigh_length}};
    cuffs[2 + leg * 3] = {h.link(s + "_shank"),
                          e.link("exo_" + s + "_shank"),
                          {0, 0, -0.5 * a.shank_length},
                          {0, 0, -0.5 * a.shank_length}};
    const Eigen::Vector3d foot(0.25 * a.foot_length, 0, -0.5 * a.ankle_height);
    cuffs[3 + leg * 3] = {h.link(s + "_foot"), e.link("exo_" + s + "_foot"), foot, foot};
  }
  for (int c = 0; c < kCuffs; ++c) cuffs[c].exo_local += p.cuffs[c].misalignment_m;
}

void Simulator::Impl::apply_cuffs(const SimParams& p, int substeps) {
  MultiBody& e = *exo;
  MultiBody& h = *human_body;
  // cuffs: 6-D spring-dampers between the strapped frames, equal and opposite
  for (int c = 0; c < kCuffs; ++c) {
    const CuffDef& d = cuffs[c];
    const CuffParams& cp = p.cuffs[c];
    const Eigen::Isometry3d th = h.link_pose(d.human_link);
    const Eigen::Isometry3d te = e.link_pose(d.exo_link);
    const Eigen::Vector3d ph = th * d.human_local;
    const Eigen::Vector3d pe = te * d.exo_local;
    Eigen::Vector3d wh, vh, we, ve;
    h.link_velocity(d.human_link, wh, vh);
    e.link_velocity(d.exo_link, we, ve);
    const Eigen::Vector3d vph = h.point_velocity(d.human_link, ph);
    const Eigen::Vector3d vpe = e.point_velocity(d.exo_link, pe);
    const Eigen::AngleAxisd err(th.linear() * te.linear().transpose());
    const Eigen::Vector3d rot = err.angle() * err.axis();
    const Eigen::Vector3d f_exo =
        cp.k_translation_n_per_m * (ph - pe) + cp.d_translation_n_s_per_m * (vph - vpe);
    const Eigen::Vector3d t_exo =
        cp.k_rotation_nm_per_rad * rot + cp.d_rotation_nm_s_per_rad * (wh - we);
    // equal and opposite at one point, the midpoint, so the pair adds no spurious couple
    const Eigen::Vector3d mid = 0.5 * (ph + pe);
    e.apply_wrench(d.exo_link, mid, f_exo, t_exo);
    h.apply_wrench(d.human_link, mid, -f_exo, -t_exo);
    cuff_sum[c].force_n += -f_exo / substeps;
    cuff_sum[c].torque_nm += -t_exo / substeps;
  }
}

}  // namespace exo::sim
