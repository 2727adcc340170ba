// exo_plan's JSON Lines engine: any input gives one JSON object per non-blank line, each with its
// line number, and nothing else (no crash, no exception out of it). The first byte chooses
// independent lines or --sequence.
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <sstream>
#include <string>

#include "plan_lines.hpp"

extern "C" int LLVMFuzzerTestOneInput(  // NOLINT(readability-identifier-naming): libFuzzer's
    const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool sequence = (data[0] & 1) != 0;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
  std::ostringstream out, err;
  (void)exo::apps::run_plan_lines(in, out, err, sequence);
  std::istringstream lines(out.str());
  std::string line;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("line")) std::abort();
  }
  return 0;
}
