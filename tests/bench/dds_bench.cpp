// DDS round trip sensor -> command at 1 kHz between two participants of one host, in two threads
// (the echo thread stands in for the controller: it answers each sensor frame with a command of
// the same tick). Prints p50 / p99 / max per transport and QoS. A bench command, not a test: its
// figures are read, never asserted. Usage: exo_dds_bench [--samples N] [--domain D]
// [--secure KEYSTORE]...: also the real-time rows over UDP with DDS-Security, the simulator and
// the controller joining as the keystore's identities (its governance decides what is encrypted).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

#include <utility>
#include <vector>
#include "version.hpp"

#include <fastrtps/xmlparser/XMLProfileManager.h>

#include "exo/dds/convert.hpp"
#include "exo/dds/participant.hpp"
#include "exo_msgsPubSubTypes.h"

namespace {

namespace xdds = exo::dds;
namespace xmsg = exo::msg;
using SensorWriter = xdds::Writer<xmsg::SensorFrame, xmsg::SensorFramePubSubType>;
using SensorReader = xdds::Reader<xmsg::SensorFrame, xmsg::SensorFramePubSubType>;
using CommandWriter = xdds::Writer<xmsg::MotorCommand, xmsg::MotorCommandPubSubType>;
using CommandReader = xdds::Reader<xmsg::MotorCommand, xmsg::MotorCommandPubSubType>;

struct Result {
  double p50_us, p99_us, max_us;
  int lost;
  double match_ms;  ///< from creating the participants until all four endpoints matched
};

Result round_trip(int domain, xdds::Transport transport, xdds::Timing timing, int samples,
                  const std::optional<std::string>& keystore = std::nullopt) {
  const auto identity = [&](const char* enclave) -> std::optional<xdds::Security> {
    if (!keystore) return std::nullopt;
    return xdds::Security{*keystore, enclave};
  };
  const auto t_start = std::chrono::steady_clock::now();
  xdds::Participant sim(domain, xdds::default_qos_path(), transport, identity("sim"));
  xdds::Participant ctl(domain, xdds::default_qos_path(), transport, identity("controller"));
  SensorWriter sensors_out(sim, xdds::kSensorsTopic, timing);
  CommandReader commands_in(sim, xdds::kCommandTopic, timing);
  SensorReader sensors_in(ctl, xdds::kSensorsTopic, timing);
  CommandWriter commands_out(ctl, xdds::kCommandTopic, timing);
  if (!xdds::wait_matched(std::chrono::seconds(10), sensors_out, commands_in, sensors_in,
                          commands_out))
    throw xdds::DdsError("the two participants did not discover each other within 10 s");
  const double match_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();

  std::atomic<bool> stop{false};
  std::thread echo([&] {
    xmsg::SensorFrame s;
    xmsg::MotorCommand c;
    while (!stop.load()) {
      if (!sensors_in.wait(std::chrono::milliseconds(50))) continue;
      while (sensors_in.take(s)) {
        c.header(s.header());
        (void)commands_out.write(c);
      }
    }
  });

  std::vector<double> rtt;
  rtt.reserve(static_cast<std::size_t>(samples));
  int lost = 0;
  xmsg::SensorFrame s;
  xmsg::MotorCommand c;
  auto next = std::chrono::steady_clock::now();
  for (int k = 1; k <= samples + 100; ++k) {  // the first 100: warm-up, not counted
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
    s.header().tick(static_cast<std::uint64_t>(k));
    const auto t0 = std::chrono::steady_clock::now();
    (void)sensors_out.write(s);
    bool got = false;
    while (!got && commands_in.wait(std::chrono::milliseconds(5))) {
      while (commands_in.take(c)) got = got || c.header().tick() == static_cast<std::uint64_t>(k);
    }
    const auto t1 = std::chrono::steady_clock::now();
    if (k <= 100) continue;
    if (!got) {
      ++lost;
      continue;
    }
    rtt.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  stop.store(true);
  echo.join();
  std::sort(rtt.begin(), rtt.end());
  if (rtt.empty()) return {0, 0, 0, lost, match_ms};
  const auto at = [&](double q) {
    return rtt[static_cast<std::size_t>(q * static_cast<double>(rtt.size() - 1))];
  };
  return {at(0.5), at(0.99), rtt.back(), lost, match_ms};
}

// What the keystore's governance protects: "payload ENCRYPT" or "payload NONE" (auth and access
// control only).
std::string protection(const std::string& keystore) {
  std::ifstream in(keystore + "/governance.xml");
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  const auto a = s.find("<data_protection_kind>");
  const auto b = s.find("</data_protection_kind>");
  if (a == std::string::npos || b == std::string::npos) return "?";
  return s.substr(a + 22, b - a - 22);
}

}  // namespace

int main(int argc, char** argv) {
  int samples = 2000;
  int domain = -1;
  constexpr const char* kUsage =
      "usage: exo_dds_bench [--samples N] [--domain D] [--secure KEYSTORE]...\n"
      "  The DDS round trip sensor -> command at 1 kHz per transport and QoS: p50 / p99 / max.\n"
      "  --samples: per case (default 2000); --domain: the DDS domain (default: EXO_DDS_DOMAIN\n"
      "  or a free one); --secure KEYSTORE (repeatable): also the real-time rows over UDP\n"
      "  with DDS-Security (scripts/keystore.sh init [--payload none]).\n"
      "  -h, --help: this text; --version: the version and commit.\n";
  std::vector<std::string> keystores;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (std::strcmp(argv[i], "--version") == 0) {
      exo::print_version("exo_dds_bench");
      return 0;
    } else if (std::strcmp(argv[i], "--samples") == 0 && i + 1 < argc) {
      samples = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--domain") == 0 && i + 1 < argc) {
      domain = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--secure") == 0 && i + 1 < argc) {
      keystores.emplace_back(argv[++i]);
    } else {
      std::fprintf(stderr, "exo_dds_bench: unknown argument '%s'\n%s", argv[i], kUsage);
      return 2;
    }
  }
  try {
    domain = xdds::resolve_domain(domain);
    std::printf("DDS round trip sensor -> command at 1 kHz, %d samples each (domain %d)\n", samples,
                domain);
    std::printf("%-10s %-22s %10s %10s %10s %6s %9s\n", "transport", "qos", "p50 us", "p99 us",
                "max us", "lost", "match ms");
    const std::pair<const char*, xdds::Transport> transports[] = {{"udp", xdds::Transport::kUdp},
                                                                  {"shm", xdds::Transport::kShm}};
    const std::pair<const char*, xdds::Timing> timings[] = {
        {"lockstep", xdds::Timing::kLockstep},
        {"realtime", xdds::Timing::kRealtime},
        {"rt+deadline", xdds::Timing::kRealtimeDeadline}};
    for (const auto& [tn, t] : transports) {
      for (const auto& [qn, q] : timings) {
        const Result r = round_trip(domain, t, q, samples);
        std::printf("%-10s %-22s %10.1f %10.1f %10.1f %6d %9.0f\n", tn, qn, r.p50_us, r.p99_us,
                    r.max_us, r.lost, r.match_ms);
      }
    }
    if (!keystores.empty()) {
      // the rows above deliver between the two participants of this process without a socket
      // (Fast DDS's intra-process delivery); a secure participant does not, and neither do two
      // processes: the plain row to compare the secure ones with goes over the socket too
      eprosima::fastrtps::LibrarySettingsAttributes lib;
      lib.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
      eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(lib);
      const Result r = round_trip(domain, xdds::Transport::kUdp, xdds::Timing::kRealtime, samples);
      std::printf("%-10s %-22s %10.1f %10.1f %10.1f %6d %9.0f\n", "udp", "realtime, no intra",
                  r.p50_us, r.p99_us, r.max_us, r.lost, r.match_ms);
    }
    for (const std::string& k : keystores) {
      const std::string name = "realtime secure " + protection(k);
      const Result r =
          round_trip(domain, xdds::Transport::kUdp, xdds::Timing::kRealtime, samples, k);
      std::printf("%-10s %-22s %10.1f %10.1f %10.1f %6d %9.0f\n", "udp", name.c_str(), r.p50_us,
                  r.p99_us, r.max_us, r.lost, r.match_ms);
    }
  } catch (const xdds::DdsError& e) {
    std::fprintf(stderr, "exo_dds_bench: %s\n", e.what());
    return 2;
  }
  return 0;
}
