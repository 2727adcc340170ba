// apps/monitor_setup.cpp: exo_monitor's set-up (monitor_setup.hpp).
#include "monitor_setup.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "cli.hpp"
#include "exo/controller/controller.hpp"
#include "exo/controller/step_qp.hpp"
#include "exo/hil/master.hpp"
#include "exo/monitor/topics.hpp"
#include "exo/sim/simulator.hpp"

namespace exo::apps {

namespace msg = exo::msg;
using json = nlohmann::json;

std::string hello_json(const MonitorLinks& links, const std::string& replay, bool replay_mcap) {
  json topics = json::array();
  for (const monitor::Topic t : monitor::kAllTopics)
    topics.push_back({{"id", static_cast<int>(t)},
                      {"name", monitor::topic_name(t)},
                      {"type", monitor::type_name(t)},
                      {"signals", monitor::signal_names(t)}});
  json modes = json::array(), reasons = json::array(), qp = json::array(), drive = json::array(),
       faults = json::array();
  for (int i = 0; i <= 2; ++i)
    modes.push_back(controller::to_string(static_cast<controller::Mode>(i)));
  for (int i = 0; i <= 6; ++i)
    reasons.push_back(controller::to_string(static_cast<controller::Reason>(i)));
  for (int i = 0; i <= 5; ++i)
    qp.push_back(controller::to_string(static_cast<controller::QpStatus>(i)));
  drive.push_back("sim");
  for (int i = 0; i < hil::kAxisStates; ++i)
    drive.push_back(hil::to_string(static_cast<hil::AxisState>(i)));
  for (int i = 0; i < hil::kAxisFaults; ++i)
    faults.push_back(hil::to_string(static_cast<hil::AxisFault>(i)));
  return json{{"op", "hello"},
              {"version", 1},
              {"topics", topics},
              {"enums",
               {{"mode", modes},
                {"reason", reasons},
                {"qp_status", qp},
                {"drive_state", drive},
                {"drive_fault", faults}}},
              {"joints", controller::kJointNames},
              {"human_joints", sim::kHumanJointNames},
              {"cuffs", sim::kCuffNames},
              {"links", {{"human", links.human}, {"exo", links.exo}}},
              {"replay", replay.empty() ? json(nullptr) : json(replay)},
              {"replay_mcap", replay_mcap}}
      .dump();
}

std::string push_command(const std::string& text, bool authorized,
                         dds::Writer<msg::PushRequest, msg::PushRequestPubSubType>& writer,
                         int simulators, std::uint64_t& pushes) {
  const auto fail = [](const std::string& why) {
    return json{{"op", "push_result"}, {"ok", false}, {"message", why}}.dump();
  };
  if (!authorized)
    return fail(
        "pushes need exo_monitor's token: open the address it printed at start "
        "(http://.../?token=...), or connect to /ws?token=...");
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return fail("not a JSON object");
  if (j.value("op", "") != "push")
    return fail("unknown op (the dashboard sends {\"op\": \"push\", ...})");
  const auto g = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return std::string(b);
  };
  const auto number = [&](const char* key, double fallback, double lo, double hi) {
    if (!j.contains(key)) return fallback;
    if (!j[key].is_number()) throw std::invalid_argument(std::string(key) + ": not a number");
    const double v = j[key].get<double>();
    if (!(v >= lo && v <= hi))
      throw std::invalid_argument(std::string(key) + " " + g(v) + ": expected [" + g(lo) + ", " +
                                  g(hi) + "]");
    return v;
  };
  msg::PushRequest push;
  try {
    push.force_n(number("force_n", 120.0, -5000.0, 5000.0));
    push.direction_deg(number("direction_deg", 0.0, -360.0, 360.0));
    push.duration_s(number("duration_s", 0.1, 1e-3, 10.0));
    push.height_m(number("height_m", 0.3, -1.5, 1.5));
    push.delay_s(number("delay_s", 0.0, 0.0, 3600.0));
  } catch (const std::invalid_argument& e) {
    return fail(e.what());
  }
  const std::string profile = j.value("profile", "half_sine");
  if (profile != "half_sine" && profile != "step" && profile != "ramp")
    return fail("profile " + profile + ": expected half_sine, step or ramp");
  push.profile(profile == "step"   ? msg::PUSH_STEP
               : profile == "ramp" ? msg::PUSH_RAMP
                                   : msg::PUSH_HALF_SINE);
  push.id((static_cast<std::uint64_t>(getpid()) << 32) | ++pushes);
  if (simulators == 0) return fail("no simulator on this DDS domain");
  if (!writer.write(push)) return fail("DDS refused the push");
  char line[160];
  std::snprintf(line, sizeof line, "push %llu sent: %.0f N at %.0f deg for %.3f s",
                static_cast<unsigned long long>(push.id()), push.force_n(), push.direction_deg(),
                push.duration_s());
  std::fprintf(stderr, "exo_monitor: %s\n", line);
  return json{{"op", "push_result"},
              {"ok", true},
              {"id", push.id()},
              {"simulators", simulators},
              {"message", line}}
      .dump();
}

void serve_models(MonitorOptions& o, const std::optional<std::string>& replay) {
  const auto slurp = [](const std::filesystem::path& p) -> std::optional<std::string> {
    std::ifstream in(p, std::ios::binary);
    if (!in) return std::nullopt;
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  };
  const sim::Subject subject = o.scenario ? o.scenario->sim.subject : sim::Subject{};
  std::string human = sim::human_urdf(subject), exo_model = sim::exo_urdf(subject);
  bool with_exo = !o.scenario || o.scenario->sim.with_exo;
  if (replay && std::filesystem::is_regular_file(*replay)) {
    // an MCAP recording: the page reads it (its runs, decoded from their CDR with the schemas it
    // holds); the bodies are the scenario's, as the recording has no URDFs
    // the page gets the whole file (the panel's own file picker reads a larger one in parts)
    constexpr std::uintmax_t kMaxServed = std::uintmax_t{1} << 30;
    if (const std::uintmax_t size = std::filesystem::file_size(*replay); size > kMaxServed)
      throw UsageError("--replay " + *replay + ": " + std::to_string(size >> 20) +
                       " MiB, more than the 1024 MiB the monitor serves to a page; "
                       "open it with the 3D panel's \"or an MCAP recording\" instead");
    const auto bytes = slurp(*replay);
    if (!bytes || bytes->compare(0, 8, std::string("\x89MCAP0\r\n", 8)) != 0)
      throw UsageError("--replay " + *replay +
                       ": not an MCAP file (exo_monitor --mcap, exo_record --mcap) nor a "
                       "run folder");
    o.server.files["/replay/recording.mcap"] = *bytes;
    o.replay = std::filesystem::path(*replay).filename().string();
    o.replay_mcap = true;
  } else if (replay) {
    const std::filesystem::path dir(*replay);
    for (const char* f : {"poses.csv", "truth.csv", "summary.json", "human.urdf"})
      if (!std::filesystem::exists(dir / f))
        throw UsageError("--replay " + *replay + ": no " + f +
                         " (a run folder of exo_scenario run or exo_record, with its "
                         "CSV logs)");
    for (const char* f :
         {"poses.csv", "truth.csv", "controller.csv", "summary.json", "human.urdf", "exo.urdf"})
      if (const auto text = slurp(dir / f)) o.server.files[std::string("/replay/") + f] = *text;
    human = o.server.files["/replay/human.urdf"];
    with_exo = o.server.files.count("/replay/exo.urdf") > 0;
    if (with_exo) exo_model = o.server.files["/replay/exo.urdf"];
    // the folder's name ("DIR/" too: a trailing separator leaves an empty filename)
    const std::filesystem::path full = std::filesystem::weakly_canonical(dir);
    o.replay = (full.has_filename() ? full : full.parent_path()).filename().string();
    if (o.replay.empty()) o.replay = "run";
  }
  try {
    o.links.human_tree = sim::urdf_links(human, "human model");
    if (with_exo) o.links.exo_tree = sim::urdf_links(exo_model, "exo model");
    for (const auto& l : o.links.human_tree) o.links.human.push_back(l.name);
    for (const auto& l : o.links.exo_tree) o.links.exo.push_back(l.name);
  } catch (const sim::ModelError& e) {
    throw UsageError(e.what());
  }
  o.server.files["/models/human.urdf"] = human;
  if (with_exo) o.server.files["/models/exo.urdf"] = exo_model;
}

}  // namespace exo::apps
