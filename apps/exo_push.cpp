// exo_push: sends a push to a running simulator (sim/perturbation), for live use.
//   exo_push --force-n 120 --direction-deg 0 --duration-s 0.1
// Exit 0 when the simulator has acknowledged it, 2 on bad input, 3 when no simulator listens.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>

#include "cli.hpp"
#include "exo/dds/participant.hpp"
#include "exo_msgsPubSubTypes.h"

namespace {

namespace msg = exo::msg;
namespace xdds = exo::dds;

constexpr const char* kUsage =
    "usage: exo_push [--force-n F] [--direction-deg D] [--duration-s S] [options]\n"
    "  Sends a push to the simulator running on the DDS domain; it acts on the trunk.\n"
    "  --force-n F          peak force, N (default 120; at most 5000)\n"
    "  --direction-deg D    0 forward, 90 to the left (default 0)\n"
    "  --duration-s S       (default 0.1; at most 10)\n"
    "  --profile P          half_sine (default), step or ramp\n"
    "  --height-m H         point of application above the hips (default 0.3)\n"
    "  --delay-s S          after the simulator receives it (default 0)\n"
    "  --domain D           DDS domain (default: EXO_DDS_DOMAIN, else 0)\n"
    "  --secure KEYSTORE    DDS-Security (default: EXO_DDS_KEYSTORE; docs/security.md)\n"
    "  --wait-s S           how long to look for a simulator (default 5)\n"
    "Exit 0 when the simulator has acknowledged the push, 2 on bad input, 3 when none listens.\n";

}  // namespace

int main(int argc, char** argv) {
  msg::PushRequest push;
  int domain = 0;
  double wait_s = 5.0;
  return exo::apps::process_main(
      "exo_push", kUsage, argc, argv,
      [&] {
        const exo::apps::Args a(argc, argv, {},
                                {"--force-n", "--direction-deg", "--duration-s", "--profile",
                                 "--height-m", "--delay-s", "--domain", "--secure", "--wait-s"});
        push.force_n(a.number("--force-n", 120.0, -5000.0, 5000.0));
        push.direction_deg(a.number("--direction-deg", 0.0, -360.0, 360.0));
        push.duration_s(a.number("--duration-s", 0.1, 1e-3, 10.0));
        push.height_m(a.number("--height-m", 0.3, -1.5, 1.5));
        push.delay_s(a.number("--delay-s", 0.0, 0.0, 3600.0));
        const std::string profile =
            a.choice("--profile", "half_sine", {"half_sine", "step", "ramp"});
        push.profile(profile == "step"   ? msg::PUSH_STEP
                     : profile == "ramp" ? msg::PUSH_RAMP
                                         : msg::PUSH_HALF_SINE);
        domain =
            xdds::resolve_domain(static_cast<int>(a.integer("--domain", -1, 0, xdds::kMaxDomain)));
        exo::apps::apply_security(a, "push");
        wait_s = a.number("--wait-s", 5.0, 0.0, 600.0);
      },
      [&] {
        xdds::Participant participant(domain);
        xdds::Writer<msg::PushRequest, msg::PushRequestPubSubType> writer(
            participant, xdds::kPushTopic, xdds::Timing::kEvent);
        if (!xdds::wait_matched(std::chrono::milliseconds(static_cast<long>(wait_s * 1e3)),
                                writer)) {
          std::fprintf(stderr, "exo_push: no simulator on DDS domain %d after %.0f s\n", domain,
                       wait_s);
          return 3;
        }
        // a different id per push: the pid and the clock
        push.id((static_cast<std::uint64_t>(getpid()) << 32) ^
                static_cast<std::uint64_t>(
                    std::chrono::steady_clock::now().time_since_epoch().count() & 0xffffffff));
        if (!writer.write(push) || !writer.wait_acknowledged(std::chrono::seconds(5))) {
          std::fprintf(stderr,
                       "exo_push: the simulator on DDS domain %d did not acknowledge the push\n",
                       domain);
          return 3;
        }
        std::printf("push sent: %.0f N at %.0f deg for %.3f s (domain %d)\n", push.force_n(),
                    push.direction_deg(), push.duration_s(), domain);
        return 0;
      });
}
