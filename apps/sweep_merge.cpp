// exo_scenario merge (apps/sweep.hpp): one results.csv from the folders of a sweep's shards.
#include <cstdio>
#include <iostream>
#include <optional>

#include "run_pool.hpp"
#include "sweep.hpp"
#include "sweep_detail.hpp"

namespace exo::apps {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace detail;  // NOLINT(google-build-using-namespace): the sweep's own helpers

int merge_sweeps(const std::vector<fs::path>& dirs, const fs::path& out) {
  if (!dirs.empty() && !fs::exists(dirs.front() / "sweep.json") &&
      fs::exists(dirs.front() / "capture.json"))
    return merge_captures(dirs, out);
  std::optional<json> meta;
  for (const auto& d : dirs) {
    if (!fs::exists(d / "sweep.json")) {
      std::cerr << "exo_scenario merge: " << d.string()
                << ": no sweep.json (not a sweep's --out)\n";
      return 2;
    }
    const json m = read_json(d / "sweep.json");
    if (meta && (*meta)["hash"] != m["hash"]) {
      std::cerr << "exo_scenario merge: " << d.string() << " holds another sweep ("
                << m.value("name", std::string("?")) << ", spec " << m.value("hash", std::string())
                << ") than " << dirs.front().string() << " ("
                << meta->value("name", std::string("?")) << ", spec "
                << meta->value("hash", std::string()) << ")\n";
      return 2;
    }
    meta = m;
  }
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  const std::vector<int> missing = write_results(*meta, dirs, out);
  const int total = (*meta)["runs"].get<int>();
  std::fprintf(stderr, "exo_scenario merge: %d of %d runs of %s -> %s\n",
               total - static_cast<int>(missing.size()), total,
               (*meta)["name"].get<std::string>().c_str(), out.c_str());
  if (!missing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < missing.size() && i < 20; ++i)
      list += (i ? ", " : "") + std::to_string(missing[i]);
    if (missing.size() > 20) list += ", ...";
    std::fprintf(stderr, "exo_scenario merge: %zu runs missing: %s\n", missing.size(),
                 list.c_str());
    return 1;
  }
  return 0;
}

}  // namespace exo::apps
