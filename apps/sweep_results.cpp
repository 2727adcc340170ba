// The results table of a sweep (results.csv): one row per run, the parameters and the outcome
// columns read from its summary.
#include <cstdio>
#include <optional>
#include <sstream>

#include "run_pool.hpp"
#include "sweep_detail.hpp"

namespace exo::apps::detail {

namespace fs = std::filesystem;
using nlohmann::json;

std::string csv_cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_number_integer() || v.is_number_unsigned()) return std::to_string(v.get<long long>());
  if (v.is_number()) return format_number(v.get<double>());
  std::string s = v.is_string() ? v.get<std::string>() : v.dump();
  if (s.find_first_of(",\"\n") != std::string::npos) {
    std::string q = "\"";
    for (const char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  }
  return s;
}

/// The first element of a step metric, or null.
json first_of(const json& s, const char* key) {
  const json& m = s["step_metrics"];
  return m.contains(key) && !m[key].empty() ? m[key][0] : json(nullptr);
}

/// A field of the controller's first recovery step as planned once the push had ended, or null.
json first_plan(const json& s, const char* key, int axis = -1) {
  const json& steps = s["controller_steps"];
  if (steps.empty()) return nullptr;
  const json& step = steps[0];
  const json& v = key == std::string("leg") || key == std::string("end_reason")
                      ? step[key]
                      : (step.contains("plan_after_push") ? step["plan_after_push"][key] : json());
  return axis < 0 || v.is_null() ? v : v[static_cast<std::size_t>(axis)];
}

/// The largest peak over the cuffs of a summary's field (force_n or torque_nm); null without an
/// exo.
json peak_over_cuffs(const json& s, const char* field) {
  if (s["exo_mode"] == "none") return nullptr;
  double peak = 0.0;
  for (const auto& [cuff, w] : s["peak_interaction"].items())
    peak = std::max(peak, w[field].get<double>());
  return peak;
}

/// The outcome columns of a results row: a name and how it is read from a run's summary.
struct OutcomeColumn {
  const char* name;
  json (*get)(const json& summary);
};
const std::vector<OutcomeColumn>& outcome_columns() {
  static const std::vector<OutcomeColumn> cols = {
      {"status",
       [](const json& s) { return json(s.value("diverged", false) ? "diverged" : "ok"); }},
      {"fell", [](const json& s) { return s["fell"]; }},
      {"fall_time_s", [](const json& s) { return s["fall_time_s"]; }},
      {"recovery_time_s", [](const json& s) { return s["recovery_time_s"]; }},
      {"balance_loss_time_s", [](const json& s) { return s["balance_loss_time_s"]; }},
      {"dcm_error_at_detection_m",
       [](const json& s) {
         const json& e = s["controller_dcm_error_m"];
         return e.is_object() ? e.value("at_detection", json(nullptr)) : json(nullptr);
       }},
      {"steps_after_push", [](const json& s) { return json(s["step_metrics"].value("count", 0)); }},
      {"first_step_length_m", [](const json& s) { return first_of(s, "length_m"); }},
      {"first_step_width_m", [](const json& s) { return first_of(s, "width_m"); }},
      {"first_step_time_s", [](const json& s) { return first_of(s, "time_s"); }},
      {"controller_steps", [](const json& s) { return json(s["controller_steps"].size()); }},
      {"controller_steps_no_lift_off",
       [](const json& s) { return s.value("controller_steps_no_lift_off", json(0)); }},
      {"plan_leg", [](const json& s) { return first_plan(s, "leg"); }},
      {"plan_x_m", [](const json& s) { return first_plan(s, "position_m", 0); }},
      {"plan_y_m", [](const json& s) { return first_plan(s, "position_m", 1); }},
      {"plan_duration_s", [](const json& s) { return first_plan(s, "duration_s"); }},
      {"plan_end_reason", [](const json& s) { return first_plan(s, "end_reason"); }},
      {"max_com_drift_m", [](const json& s) { return s["max_com_drift_m"]; }},
      {"max_dcm_excursion_m", [](const json& s) { return s["max_dcm_excursion_m"]; }},
      {"human_effort_nm_s", [](const json& s) { return s["human_effort_nm_s"]; }},
      {"exo_positive_work_j", [](const json& s) { return s["exo_positive_work_j"]; }},
      {"peak_cuff_force_n", [](const json& s) { return peak_over_cuffs(s, "force_n"); }},
      {"peak_cuff_torque_nm", [](const json& s) { return peak_over_cuffs(s, "torque_nm"); }},
  };
  return cols;
}

/// The outcome cells of a run, then its error ("" when it ran).
std::vector<json> outcome_row(const fs::path& run_dir, const std::string& error) {
  std::vector<json> row;
  if (!error.empty() || !fs::exists(run_dir / "summary.json")) {
    row.assign(outcome_columns().size(), nullptr);
    row.front() = "error";
    row.emplace_back(error.empty() ? "no summary.json" : error);
    return row;
  }
  const json s = read_json(run_dir / "summary.json");
  for (const auto& c : outcome_columns()) row.push_back(c.get(s));
  row.emplace_back("");
  return row;
}

std::string run_name(int index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", index);
  return buf;
}

/// Writes the results of every run of a sweep found in dirs; returns the indices missing.
std::vector<int> write_results(const json& meta, const std::vector<fs::path>& dirs,
                               const fs::path& out) {
  const int total = meta["runs"].get<int>();
  std::vector<std::string> keys;
  for (const auto& p : meta["parameters"]) keys.push_back(p.get<std::string>());
  std::vector<int> missing;
  std::ostringstream csv;
  csv << "run";
  for (const auto& k : keys) csv << ',' << k;
  for (const auto& c : outcome_columns()) csv << ',' << c.name;
  csv << ",error";
  csv << '\n';
  for (int i = 0; i < total; ++i) {
    std::optional<fs::path> found;
    std::string error;
    for (const auto& d : dirs) {
      const fs::path r = d / "runs" / run_name(i);
      if (fs::exists(r / "summary.json")) {
        found = r;
        break;
      }
      // (gone when another shard runs it again as we read: then it is missing here)
      const fs::path failed = r.string() + ".failed";
      if (const std::optional<json> p = read_json_if(failed / "point.json")) {
        found = failed;
        error = p->value("error", std::string("failed"));
      }
    }
    const std::optional<json> point =
        found ? read_json_if(*found / "point.json") : std::optional<json>();
    if (!point) {
      missing.push_back(i);
      continue;
    }
    csv << i;
    for (const auto& k : keys) csv << ',' << csv_cell((*point)["values"].value(k, json(nullptr)));
    for (const auto& v : outcome_row(*found, error)) csv << ',' << csv_cell(v);
    csv << '\n';
  }
  write_text(out, csv.str());
  return missing;
}

/// Says once on stderr when a push of an exo run falls in the controller's quiet-standing

}  // namespace exo::apps::detail
