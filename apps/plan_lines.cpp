// apps/plan_lines.cpp: exo_plan's JSON Lines engine (plan_lines.hpp).
#include "plan_lines.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "exo/controller/step_planner.hpp"
#include "exo/controller/step_qp.hpp"

namespace exo::apps {
namespace {

using exo::controller::ActiveSet;
using exo::controller::BoundState;
using exo::controller::StepQp;
using exo::controller::StepQpProblem;
using exo::controller::StepQpSolution;
using json = nlohmann::json;

class FieldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

const json& field(const json& obj, const std::string& key, const std::string& where) {
  const auto it = obj.find(key);
  if (it == obj.end()) throw FieldError("missing field '" + where + key + "'");
  return *it;
}

double number(const json& v, const std::string& name) {
  if (!v.is_number()) throw FieldError("field '" + name + "': expected a number, got " + v.dump());
  return v.get<double>();
}

Eigen::Vector2d vec2(const json& v, const std::string& name) {
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
    throw FieldError("field '" + name + "': expected [x, y] (two numbers), got " + v.dump());
  }
  return {v[0].get<double>(), v[1].get<double>()};
}

void reject_unknown(const json& obj, const std::set<std::string>& known, const std::string& where) {
  for (const auto& [k, v] : obj.items()) {
    if (!known.count(k)) {
      std::string message = "unknown field '";
      message += where;
      message += k;
      message += "'";
      throw FieldError(message);
    }
  }
}

const json& object(const json& obj, const std::string& key) {
  const json& v = field(obj, key, "");
  if (!v.is_object()) throw FieldError("field '" + key + "': expected an object, got " + v.dump());
  return v;
}

struct LineProblem {
  StepQpProblem problem;
  double omega = 0.0;
  double elapsed_s = 0.0;
  bool overdue = false;
};

LineProblem parse_problem(const json& in) {
  if (!in.is_object()) throw FieldError("expected a JSON object");
  reject_unknown(
      in, {"xi0", "cop0", "omega", "weights", "nominal", "bounds", "elapsed_s", "min_remaining_s"},
      "");
  LineProblem out;
  StepQpProblem& p = out.problem;
  p.xi0 = vec2(field(in, "xi0", ""), "xi0");
  p.cop0 = vec2(field(in, "cop0", ""), "cop0");
  out.omega = number(field(in, "omega", ""), "omega");
  if (!(out.omega > 0.0) || !std::isfinite(out.omega)) {
    throw FieldError("field 'omega': expected a number > 0 (the LIPM natural frequency, 1/s)");
  }
  const json& w = object(in, "weights");
  reject_unknown(w, {"cop", "offset", "sigma"}, "weights.");
  p.weights.cop = number(field(w, "cop", "weights."), "weights.cop");
  p.weights.offset = number(field(w, "offset", "weights."), "weights.offset");
  p.weights.sigma = number(field(w, "sigma", "weights."), "weights.sigma");
  const json& nom = object(in, "nominal");
  reject_unknown(nom, {"cop", "offset", "duration_s"}, "nominal.");
  p.cop_nominal = vec2(field(nom, "cop", "nominal."), "nominal.cop");
  p.offset_nominal = vec2(field(nom, "offset", "nominal."), "nominal.offset");
  const double t_nom = number(field(nom, "duration_s", "nominal."), "nominal.duration_s");
  const json& b = object(in, "bounds");
  reject_unknown(b, {"cop_min", "cop_max", "duration_min_s", "duration_max_s"}, "bounds.");
  p.cop_min = vec2(field(b, "cop_min", "bounds."), "bounds.cop_min");
  p.cop_max = vec2(field(b, "cop_max", "bounds."), "bounds.cop_max");
  const double t_min = number(field(b, "duration_min_s", "bounds."), "bounds.duration_min_s");
  const double t_max = number(field(b, "duration_max_s", "bounds."), "bounds.duration_max_s");
  if (in.contains("elapsed_s")) out.elapsed_s = number(in["elapsed_s"], "elapsed_s");
  double min_remaining = 0.0;
  if (in.contains("min_remaining_s"))
    min_remaining = number(in["min_remaining_s"], "min_remaining_s");
  if (out.elapsed_s < 0.0) throw FieldError("field 'elapsed_s': expected a number >= 0");
  if (min_remaining < 0.0) throw FieldError("field 'min_remaining_s': expected a number >= 0");
  // e^{omega T} must stay finite: beyond e^700 the double overflows
  if (!(out.omega * std::max({t_nom, t_max, t_min}) < 700.0)) {
    throw FieldError("omega x duration (" + std::to_string(out.omega) + " 1/s x " +
                     std::to_string(std::max({t_nom, t_max, t_min})) +
                     " s) too large: sigma = e^{omega T} overflows; expected omega T < 700");
  }
  if (t_max < t_min) {
    // inverted duration bounds are passed on as inverted sigma bounds: the solver reports them
    p.sigma_nominal = std::exp(out.omega * std::max(t_nom - out.elapsed_s, 0.0));
    p.sigma_min = std::exp(out.omega * std::max(t_min - out.elapsed_s, min_remaining));
    p.sigma_max = std::exp(out.omega * std::max(t_max - out.elapsed_s, 0.0));
  } else {
    const auto s = exo::controller::remaining_sigma_bounds(out.omega, t_nom, t_min, t_max,
                                                           out.elapsed_s, min_remaining);
    p.sigma_nominal = s.nominal;
    p.sigma_min = s.min;
    p.sigma_max = s.max;
    out.overdue = s.overdue;
  }
  return out;
}

}  // namespace

namespace {

json active_bounds(const ActiveSet& a) {
  json out = json::array();
  const char* names[3][2] = {
      {"cop_x_min", "cop_x_max"}, {"cop_y_min", "cop_y_max"}, {"sigma_min", "sigma_max"}};
  for (int i = 0; i < 3; ++i) {
    if (a[i] == BoundState::kLower) out.push_back(names[i][0]);
    if (a[i] == BoundState::kUpper) out.push_back(names[i][1]);
  }
  return out;
}

}  // namespace

json result_json(const StepQpSolution& s, double omega, double elapsed_s) {
  json out;
  out["cop_T"] = {s.cop.x(), s.cop.y()};
  out["sigma"] = s.sigma;
  out["duration_s"] = exo::controller::step_duration_from_sigma(omega, s.sigma, elapsed_s);
  out["gamma_T"] = {s.offset.x(), s.offset.y()};
  out["status"] = exo::controller::to_string(s.status);
  out["equality_residual"] = s.equality_residual;
  out["active_bounds"] = active_bounds(s.active);
  if (s.status != exo::controller::QpStatus::kOptimal) {
    out["input_error"] = exo::controller::to_string(s.input_error);
  }
  return out;
}

int run_plan_lines(std::istream& in, std::ostream& out_stream, std::ostream& err, bool sequence) {
  StepQp qp;
  std::string text;
  long line = 0;
  int errors = 0;
  while (std::getline(in, text)) {
    ++line;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    json out;
    try {
      const json parsed = json::parse(text);
      const LineProblem lp = parse_problem(parsed);
      StepQpSolution s;
      if (!sequence) qp.reset();
      qp.solve(lp.problem, s);
      out = result_json(s, lp.omega, lp.elapsed_s);
      if (lp.overdue) out["overdue"] = true;
      out["line"] = line;
    } catch (const json::parse_error& e) {
      out = json{{"line", line}, {"error", std::string("not valid JSON: ") + e.what()}};
      ++errors;
    } catch (const FieldError& e) {
      out = json{{"line", line}, {"error", e.what()}};
      ++errors;
    } catch (const std::exception& e) {  // e.g. a number out of the range of a double
      out = json{{"line", line}, {"error", std::string("unusable value: ") + e.what()}};
      ++errors;
    }
    // an error message may quote invalid UTF-8 from the input: replace it rather than throw
    out_stream << out.dump(-1, ' ', false, json::error_handler_t::replace) << '\n';
  }
  out_stream.flush();
  if (errors > 0) err << "exo_plan: " << errors << " of " << line << " lines had errors\n";
  return 0;
}

}  // namespace exo::apps
