// The candump line parser: never a crash; a line it takes is formatted back the same way and
// parses to the same frame (canplayer and exohil's logger must agree).
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "exo/hil/candump.hpp"

extern "C" int LLVMFuzzerTestOneInput(  // NOLINT(readability-identifier-naming): libFuzzer's
    const std::uint8_t* data, std::size_t size) {
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  const auto parsed = exo::hil::parse_candump(line);
  if (!parsed) return 0;
  const auto again = exo::hil::parse_candump(
      exo::hil::format_candump(parsed->frame, parsed->time_s, parsed->iface));
  if (!again) std::abort();
  const can_frame& a = parsed->frame;
  const can_frame& b = again->frame;
  if (a.can_id != b.can_id || a.len != b.len || std::memcmp(a.data, b.data, a.len) != 0)
    std::abort();
  return 0;
}
