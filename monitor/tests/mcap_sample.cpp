// exo_mcap_sample PATH [MESSAGES]: writes an MCAP file the way the recorder will (two channels of
// one omgidl schema, CDR-like payloads, 1 kHz log times, 8 KiB chunks) for the test that reads it
// back with the official reader (@mcap/core). Prints the message count per topic.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "exo/monitor/mcap_writer.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: exo_mcap_sample PATH [MESSAGES]\n");
    return 2;
  }
  const long n = argc > 2 ? std::strtol(argv[2], nullptr, 10) : 5000;
  exo::monitor::McapWriter w(argv[1], "", 8192);
  const auto s = w.add_schema("exo::msg::Sample", "omgidl",
                              "module exo { module msg { struct Sample { unsigned long long tick; "
                              "double value; }; }; };");
  const auto a = w.add_channel(s, "sim/truth", "cdr");
  const auto b = w.add_channel(s, "exo/status", "cdr");
  long na = 0, nb = 0;
  for (long k = 0; k < n; ++k) {
    // CDR: encapsulation header (little-endian), u64 tick, f64 value
    std::array<std::uint8_t, 20> p{0x00, 0x01, 0x00, 0x00};
    for (std::size_t i = 0; i < 8; ++i) p[4 + i] = static_cast<std::uint8_t>(k >> (8 * i));
    const bool first = k % 4 != 0;
    w.write(first ? a : b, static_cast<std::uint32_t>(k),
            1'000'000ull * static_cast<std::uint64_t>(k + 1),
            1'000'000ull * static_cast<std::uint64_t>(k + 1), p.data(), p.size());
    (first ? na : nb) += 1;
  }
  w.close();
  std::printf("sim/truth %ld\nexo/status %ld\n", na, nb);
  return 0;
}
