// apps/plan_lines.hpp: exo_plan's JSON Lines mode as a library (also fuzzed: fuzz/): one
// step-planning problem per input line, one JSON result (or {"line", "error"}) per line out.
#pragma once
#include <iosfwd>
#include <nlohmann/json.hpp>

#include "exo/controller/step_qp.hpp"

namespace exo::apps {

/// Reads problems line by line from in and writes one JSON line each to out (docs/controller.md,
/// "exo_plan"); sequence: the lines are successive cycles of one step (the solver keeps its warm
/// start). The count of lines with errors goes to err. Returns 0.
int run_plan_lines(std::istream& in, std::ostream& out, std::ostream& err, bool sequence);

/// The result fields of a solution: cop_T, sigma, duration_s, gamma_T, status, ...
[[nodiscard]] nlohmann::json result_json(const controller::StepQpSolution& s, double omega,
                                         double elapsed_s);

}  // namespace exo::apps
