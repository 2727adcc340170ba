// apps/monitor_setup.hpp: exo_monitor's set-up before it watches the loop: its options, the
// bodies' URDFs (and a replayed run's files) it serves, the hello message that tells the dashboard
// the topics, enums and links, and the pushes it takes from the page.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "exo/dds/participant.hpp"
#include "exo/monitor/server.hpp"
#include "exo/sim/urdf_links.hpp"
#include "exo_msgsPubSubTypes.h"
#include "scenario.hpp"

namespace exo::apps {

/// The link names of the bodies' URDFs (served at /models/), in the order of sim/poses, and the
/// links themselves (their parents and boxes, for Foxglove's frames and support polygon).
struct MonitorLinks {
  std::vector<std::string> human, exo;
  std::vector<exo::sim::UrdfLink> human_tree, exo_tree;
};

struct MonitorOptions {
  monitor::ServerOptions server;
  int domain = 0;
  std::string mcap, csv;
  std::string replay;        ///< --replay DIR or FILE: its name (its files are in server.files)
  bool replay_mcap = false;  ///< --replay FILE.mcap
  MonitorLinks links;
  std::optional<Scenario> scenario;
  double duration_s = 0.0;
  int nice = 0;
};

/// The dashboard's first message: topics and their signals, the enums' names, the joints, cuffs
/// and links, and what is replayed (replay: its name, or empty).
[[nodiscard]] std::string hello_json(const MonitorLinks& links, const std::string& replay,
                                     bool replay_mcap);

/// A push asked for by a dashboard client: {"op": "push", "force_n", "direction_deg",
/// "duration_s", optional "profile" (half_sine | step | ramp), "height_m", "delay_s"}; the
/// limits of exo_push.
/// Returns the push_result message for the page; sends the push on writer when it is valid,
/// authorized and a simulator listens (simulators: how many).
[[nodiscard]] std::string push_command(
    const std::string& text, bool authorized,
    dds::Writer<msg::PushRequest, msg::PushRequestPubSubType>& writer, int simulators,
    std::uint64_t& pushes);

/// The bodies' URDFs at /models/ (the scenario's subject, else the default one; a replayed run's
/// own) and, with --replay DIR, the run's files at /replay/. A folder that is not a run with poses
/// is a UsageError naming what is missing.
void serve_models(MonitorOptions& o, const std::optional<std::string>& replay);

}  // namespace exo::apps
