// DDS round trip sensor -> command at 1 kHz between two participants of one host, in two threads
// (the echo thread stands in for the controller: it answers each sensor frame with a command of
// the same tick). Prints p50 / p99 / max per transport and QoS. A bench command, not a test: its
// figures are read, never asserted. Usage: exo_dds_bench [--samples N] [--domain D]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include <utility>
#include <vector>
#include "version.hpp"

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
};

Result round_trip(int domain, xdds::Transport transport, xdds::Timing timing, int samples) {
  xdds::Participant sim(domain, xdds::default_qos_path(), transport);
  xdds::Participant ctl(domain, xdds::default_qos_path(), transport);
  SensorWriter sensors_out(sim, xdds::kSensorsTopic, timing);
  CommandReader commands_in(sim, xdds::kCommandTopic, timing);
  SensorReader sensors_in(ctl, xdds::kSensorsTopic, timing);
  CommandWriter commands_out(ctl, xdds::kCommandTopic, timing);
  if (!xdds::wait_matched(std::chrono::seconds(5), sensors_out, commands_in, sensors_in,
                          commands_out))
    throw xdds::DdsError("the two participants did not discover each other within 5 s");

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
  if (rtt.empty()) return {0, 0, 0, lost};
  const auto at = [&](double q) {
    return rtt[static_cast<std::size_t>(q * static_cast<double>(rtt.size() - 1))];
  };
  return {at(0.5), at(0.99), rtt.back(), lost};
}

}  // namespace

int main(int argc, char** argv) {
  int samples = 2000;
  int domain = -1;
  constexpr const char* kUsage =
      "usage: exo_dds_bench [--samples N] [--domain D]\n"
      "  The DDS round trip sensor -> command at 1 kHz per transport and QoS: p50 / p99 / max.\n"
      "  --samples: per case (default 2000); --domain: the DDS domain (default: EXO_DDS_DOMAIN\n"
      "  or a free one). -h, --help: this text; --version: the version and commit.\n";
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
    } else {
      std::fprintf(stderr, "exo_dds_bench: unknown argument '%s'\n%s", argv[i], kUsage);
      return 2;
    }
  }
  try {
    domain = xdds::resolve_domain(domain);
    std::printf("DDS round trip sensor -> command at 1 kHz, %d samples each (domain %d)\n", samples,
                domain);
    std::printf("%-10s %-10s %10s %10s %10s %6s\n", "transport", "qos", "p50 us", "p99 us",
                "max us", "lost");
    const std::pair<const char*, xdds::Transport> transports[] = {{"udp", xdds::Transport::kUdp},
                                                                  {"shm", xdds::Transport::kShm}};
    const std::pair<const char*, xdds::Timing> timings[] = {
        {"lockstep", xdds::Timing::kLockstep},
        {"realtime", xdds::Timing::kRealtime},
        {"rt+deadline", xdds::Timing::kRealtimeDeadline}};
    for (const auto& [tn, t] : transports) {
      for (const auto& [qn, q] : timings) {
        const Result r = round_trip(domain, t, q, samples);
        std::printf("%-10s %-10s %10.1f %10.1f %10.1f %6d\n", tn, qn, r.p50_us, r.p99_us, r.max_us,
                    r.lost);
      }
    }
  } catch (const xdds::DdsError& e) {
    std::fprintf(stderr, "exo_dds_bench: %s\n", e.what());
    return 2;
  }
  return 0;
}
