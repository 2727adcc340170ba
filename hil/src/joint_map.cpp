// hil/src/joint_map.cpp
#include "exo/hil/joint_map.hpp"

#include <cmath>
#include <cstdio>

#include "exo/common/yaml_reader.hpp"

namespace exo::hil {

using common::ConfigError;
using common::kInf;
using common::Section;

JointMap load_joint_map(const std::string& path,
                        const std::array<const char*, kMapJoints>& joint_names, bool every_joint) {
  Section root = Section::load(path);
  JointMap m;
  m.source = path;
  m.master.rate_hz = root.number("rate_hz", 1.0, 10000.0, true);
  m.load_limit = root.number_or("bus_load_limit", 0.8, 0.0, 1.0, true);
  if (root.has("master")) {
    Section s = root.section("master");
    if (s.has("node")) m.master.master_node = static_cast<std::uint8_t>(s.integer("node", 1, 127));
    // the drives watch it for 3 periods, in the 16-bit time field of 0x1016
    const auto ms = [&](const char* key, std::chrono::milliseconds def) {
      return s.has(key) ? std::chrono::milliseconds(s.integer(key, 1, 60000)) : def;
    };
    if (s.has("heartbeat_ms"))
      m.master.master_heartbeat_ms =
          static_cast<std::uint16_t>(s.integer("heartbeat_ms", 0, 10000));
    if (s.has("drive_watchdog_ms"))
      m.master.drive_watchdog_ms =
          static_cast<std::uint16_t>(s.integer("drive_watchdog_ms", 0, 65535));
    // 0 (not given): each drive profile's own
    m.master.boot_timeout = ms("boot_timeout_ms", m.master.boot_timeout);
    if (s.has("boot_tries")) m.master.boot_tries = s.integer("boot_tries", 1, 100);
    m.master.sdo_timeout = ms("sdo_timeout_ms", m.master.sdo_timeout);
    m.master.enable_timeout = ms("enable_timeout_ms", m.master.enable_timeout);
    m.master.mode_timeout = ms("mode_timeout_ms", m.master.mode_timeout);
    m.master.stop_timeout = ms("stop_timeout_ms", m.master.stop_timeout);
    if (s.has("pdo_timeout_cycles"))
      m.master.pdo_timeout_cycles = s.integer("pdo_timeout_cycles", 1, 1000);
    // the drives must see at least two heartbeats inside their watch
    if (m.master.drive_watchdog_ms > 0 &&
        (m.master.master_heartbeat_ms == 0 ||
         m.master.drive_watchdog_ms < 2 * m.master.master_heartbeat_ms))
      s.fail("drive_watchdog_ms", YAML::Node(static_cast<int>(m.master.drive_watchdog_ms)),
             "at least 2 x master.heartbeat_ms (" + std::to_string(m.master.master_heartbeat_ms) +
                 " ms), or 0 for no watch");
    s.done();
  }
  for (Section& b : root.list("buses")) {
    BusConfig c;
    c.name = b.text("name");
    c.interface = b.text("interface");
    c.bitrate_bps = b.number_or("bitrate_bps", 1e6, 10e3, 1e6);
    if (b.has("protocol")) {
      const std::string name = b.text("protocol");
      if (!parse_drive_protocol(name, c.protocol))
        b.fail("protocol", YAML::Node(name),
               "canopen (or, not built yet, cubemars_mit, odrive_cansimple, ethercat_coe)");
      if (!built(c.protocol))
        b.fail("protocol", YAML::Node(name),
               "canopen: exohil has no back-end for " + name +
                   " yet, and such drives need a bus of their own (docs/can.md, \"Other drive "
                   "protocols\")");
    }
    const auto colon = c.interface.find(':');
    const std::string kind = c.interface.substr(0, colon);
    if (colon == std::string::npos || (kind != "socketcan" && kind != "udp" && kind != "hub"))
      b.fail("interface", YAML::Node(c.interface),
             "socketcan:IFACE (e.g. socketcan:can0), udp:PORT or hub:NAME");
    for (const BusConfig& o : m.buses)
      if (o.name == c.name) b.fail("name", YAML::Node(c.name), "a bus name not used before");
    b.done();
    m.buses.push_back(c);
  }
  if (m.buses.empty()) throw ConfigError(path + ": key 'buses': expected at least one bus");
  for (Section& j : root.list("joints")) {
    AxisConfig a;
    a.joint = j.text("joint");
    for (int i = 0; i < kMapJoints; ++i)
      if (a.joint == joint_names[static_cast<std::size_t>(i)]) a.joint_index = i;
    if (a.joint_index < 0) {
      std::string names;
      for (const char* n : joint_names) names += (names.empty() ? "" : ", ") + std::string(n);
      j.fail("joint", YAML::Node(a.joint), "one of " + names);
    }
    if (m.axis_of_joint[static_cast<std::size_t>(a.joint_index)] >= 0)
      j.fail("joint", YAML::Node(a.joint), "each joint once");
    const std::string bus = j.text("bus");
    bool found = false;
    for (std::size_t b = 0; b < m.buses.size(); ++b) {
      if (m.buses[b].name == bus) {
        a.bus = b;
        found = true;
      }
    }
    if (!found) j.fail("bus", YAML::Node(bus), "the name of a bus under 'buses'");
    a.node = static_cast<std::uint8_t>(j.integer("node", 1, 127));
    if (a.node == m.master.master_node)
      j.fail("node", YAML::Node(static_cast<int>(a.node)),
             "a node id other than the master's (" + std::to_string(m.master.master_node) + ")");
    for (const AxisConfig& o : m.axes)
      if (o.bus == a.bus && o.node == a.node)
        j.fail("node", YAML::Node(static_cast<int>(a.node)),
               "a node id not used on bus " + bus + " already (by " + o.joint + ")");
    a.gear_ratio = j.number("gear_ratio", 0.0, 100000.0, true);
    a.torque_constant_nm_per_a = j.number("torque_constant_nm_per_a", 0.0, 100.0, true);
    a.rated_torque_nm = j.number("rated_torque_nm", 0.0, 1000.0, true);
    a.encoder_counts_per_rev = j.number("encoder_counts_per_rev", 1.0, 1e9);
    a.max_torque_nm = j.number("max_torque_nm", 0.0, 1000.0, true);
    if (j.has("position_limits_rad")) {
      const std::vector<double> lim = j.numbers("position_limits_rad", 2, -100.0, 100.0);
      if (lim[0] >= lim[1])
        throw ConfigError(path + ": key '" + j.full("position_limits_rad") +
                          "': expected [lower, upper] with lower < upper");
      a.min_position_rad = lim[0];
      a.max_position_rad = lim[1];
    }
    a.heartbeat_ms = static_cast<std::uint16_t>(j.integer("heartbeat_ms", 0, 65535));
    a.velocity_pdo = j.has("velocity_pdo") ? j.boolean("velocity_pdo") : false;
    if (j.has("profile")) {
      const std::string name = j.text("profile");
      const DriveProfile* p = find_drive_profile(name);
      if (!p) j.fail("profile", YAML::Node(name), "one of " + drive_profile_names());
      a.profile = p->id;
    }
    if (j.has("direction")) {
      a.direction = j.integer("direction", -1, 1);
      if (a.direction == 0)
        j.fail("direction", YAML::Node(0),
               "1, or -1 where the drive's positive torque turns the joint the negative way");
    }
    if (j.has("position_offset_rad") && j.has("home_position_rad"))
      j.fail("home_position_rad", YAML::Node(j.number("home_position_rad", -100.0, 100.0)),
             "either position_offset_rad or home_position_rad (homing at power-on), not both");
    a.position_offset_rad = j.number_or("position_offset_rad", 0.0, -100.0, 100.0);
    if (j.has("home_position_rad")) {
      a.home_at_power_on = true;
      a.home_position_rad = j.number("home_position_rad", -100.0, 100.0);
    }
    if (j.has("velocity_unit")) {
      const std::string unit = j.text("velocity_unit");
      VelocityUnit u{};
      if (!parse_velocity_unit(unit, u))
        j.fail("velocity_unit", YAML::Node(unit), "counts_per_s, rpm or 0.1_counts_per_s");
      a.velocity_counts_per_unit = counts_per_s_per_unit(u, a.encoder_counts_per_rev);
    }
    if (j.has("velocity_factor")) {
      if (j.has("velocity_unit"))
        j.fail("velocity_factor", YAML::Node(j.number("velocity_factor", 0.0, 1e9, true)),
               "either velocity_unit or velocity_factor, not both");
      a.velocity_counts_per_unit = j.number("velocity_factor", 0.0, 1e9, true);
    }
    a.sync_watchdog = j.has("sync_watchdog") ? j.boolean("sync_watchdog") : false;
    // a torque command the drive cannot express in per mille of its rated torque
    if (a.max_torque_nm > 32.767 * a.rated_torque_nm * a.gear_ratio)
      j.fail("max_torque_nm", YAML::Node(a.max_torque_nm),
             "at most 32.767 x rated_torque_nm x gear_ratio (the int16 per mille range of 0x6071)");
    j.done();
    m.axis_of_joint[static_cast<std::size_t>(a.joint_index)] = static_cast<int>(m.axes.size());
    m.axes.push_back(a);
  }
  root.done();
  if (m.axes.empty()) throw ConfigError(path + ": key 'joints': expected at least one joint");
  if (every_joint) {
    std::string missing;
    for (int i = 0; i < kMapJoints; ++i)
      if (m.axis_of_joint[static_cast<std::size_t>(i)] < 0)
        missing +=
            (missing.empty() ? "" : ", ") + std::string(joint_names[static_cast<std::size_t>(i)]);
    if (!missing.empty())
      throw ConfigError(path + ": --hardware can needs a drive for every joint; missing: " +
                        missing + " (use --hardware mixed to simulate them)");
  }
  return m;
}

std::string describe(const BusConfig& bus, const BusLoad& l) {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "bus %s (%s, %.0f kbit/s): %d drive%s at %.0f Hz, %.1f frames per cycle, %.0f bits "
                "(%.1f %%) nominal, %.0f bits (%.1f %%) with worst-case bit stuffing",
                bus.name.c_str(), bus.interface.c_str(), bus.bitrate_bps / 1000.0, l.drives,
                l.drives == 1 ? "" : "s", l.rate_hz, l.frames_per_cycle, l.bits_nominal,
                100.0 * l.load_nominal, l.bits_worst, 100.0 * l.load_worst);
  return buf;
}

std::vector<BusLoad> check_bus_load(const JointMap& m) {
  std::vector<BusLoad> out;
  for (std::size_t b = 0; b < m.buses.size(); ++b) {
    std::vector<const AxisConfig*> drives;
    for (const AxisConfig& a : m.axes)
      if (a.bus == b) drives.push_back(&a);
    const BusLoad l = bus_load(drives, m.master.rate_hz, m.buses[b].bitrate_bps,
                               m.master.master_heartbeat_ms, m.load_limit);
    if (l.load_worst > m.load_limit) {
      char buf[400];
      std::snprintf(buf, sizeof buf,
                    "%s: %s: above the limit of %.0f %%; this bus fits %d such drive%s at %.0f Hz, "
                    "or these %d at up to %.0f Hz; put the others on another bus (e.g. one bus "
                    "per leg)",
                    m.source.c_str(), describe(m.buses[b], l).c_str(), 100.0 * m.load_limit,
                    l.max_drives, l.max_drives == 1 ? "" : "s", l.rate_hz, l.drives,
                    std::floor(l.max_rate_hz));
      throw common::ConfigError(buf);
    }
    out.push_back(l);
  }
  return out;
}

}  // namespace exo::hil
