// exo_plan: the step-adaptation QP of the ExoRecovery controller as a command-line tool.
//
//   exo_plan [--input FILE]                       one JSON problem per line -> one JSON result per
//   line exo_plan --preset w3 --push-velocity 0.5,0    planned step of a standing subject pushed to
//   a CoM velocity
//
// See docs/controller.md ("exo_plan") for the fields.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>

#include "exo/controller/config.hpp"
#include "exo/controller/step_planner.hpp"
#include "exo/controller/step_qp.hpp"
#include "plan_lines.hpp"
#include "version.hpp"

namespace {

using json = nlohmann::json;

constexpr const char* kUsage = R"(usage:
  exo_plan [--input FILE] [--sequence]
      Reads one step-planning problem per line (JSON Lines) from FILE or stdin and writes one
      JSON result per line to stdout. A malformed line gets {"line": N, "error": "..."} and the
      run goes on. Lines are independent problems (an invalid one falls back to its own nominal
      step); with --sequence they are successive control cycles of one step: the solver keeps its
      warm start and its last valid plan from line to line, as the controller does.
      Input fields: xi0 [x,y], cop0 [x,y], omega, weights {cop, offset, sigma},
        nominal {cop [x,y], offset [x,y], duration_s},
        bounds {cop_min [x,y], cop_max [x,y], duration_min_s, duration_max_s},
        optional elapsed_s (time since lift-off, default 0), optional min_remaining_s (default 0).
      Output fields: line, cop_T, sigma, duration_s, gamma_T, status, equality_residual,
        active_bounds, input_error when the status is not "optimal", overdue when the remaining-
        time bounds have met (elapsed_s + min_remaining_s > duration_max_s).
  exo_plan --preset w1|w2|w3 --push-velocity VX,VY [--config FILE]
      Prints the planned step of a subject standing in the default posture whose CoM was pushed
      to the velocity (VX, VY) in m/s (x forward, y left), with the weights of the preset in the
      controller configuration (default: models/controller.yaml).
)";

int run_quick_look(const std::string& config_path, const std::string& preset,
                   const std::string& velocity) {
  const auto config = exo::controller::load_controller_config(config_path);
  const auto weights = exo::controller::find_weight_preset(config.step, preset);
  Eigen::Vector2d v;
  {
    std::istringstream s(velocity);
    char comma = 0;
    if (!(s >> v.x() >> comma >> v.y()) || comma != ',' || !(s >> std::ws).eof() ||
        !v.allFinite()) {
      throw std::invalid_argument("--push-velocity '" + velocity +
                                  "': expected VX,VY in m/s, e.g. 0.5,0");
    }
  }
  const auto plan = exo::controller::plan_standing_push(config, weights, v);
  json out = exo::apps::result_json(plan.solution, plan.omega, 0.0);
  out["preset"] = preset;
  out["weights"] = {{"cop", weights.cop}, {"offset", weights.offset}, {"sigma", weights.sigma}};
  out["push_velocity_mps"] = {v.x(), v.y()};
  out["omega"] = plan.omega;
  out["xi0"] = {plan.context.dcm_m.x(), plan.context.dcm_m.y()};
  out["swing_leg"] = exo::controller::leg_name(plan.context.swing_leg);
  out["stance_foot"] = {plan.context.stance_centre_m.x(), plan.context.stance_centre_m.y()};
  out["swing_foot_start"] = {plan.context.swing_start_m.x(), plan.context.swing_start_m.y()};
  const Eigen::Vector2d step = plan.solution.cop - plan.context.swing_start_m;
  out["step_vector_m"] = {step.x(), step.y()};
  out["step_length_m"] = step.norm();
  std::cout << out.dump(2) << '\n';
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::optional<std::string> input, preset, velocity;
  bool sequence = false;
  std::string config_path = exo::controller::default_controller_config_path();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "exo_plan: " << name << " needs a value\n" << kUsage;
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--version") {
      exo::print_version("exo_plan");
      return 0;
    } else if (a == "--sequence") {
      sequence = true;
    } else if (a == "--input") {
      input = value("--input");
    } else if (a == "--preset") {
      preset = value("--preset");
    } else if (a == "--push-velocity") {
      velocity = value("--push-velocity");
    } else if (a == "--config") {
      config_path = value("--config");
    } else {
      std::cerr << "exo_plan: unknown argument '" << a << "'\n" << kUsage;
      return 2;
    }
  }
  try {
    if (preset || velocity) {
      if (!preset || !velocity) {
        std::cerr << "exo_plan: --preset and --push-velocity go together\n" << kUsage;
        return 2;
      }
      return run_quick_look(config_path, *preset, *velocity);
    }
    if (input) {
      std::ifstream f(*input);
      if (!f) {
        std::cerr << "exo_plan: cannot open --input '" << *input << "'\n";
        return 2;
      }
      return exo::apps::run_plan_lines(f, std::cout, std::cerr, sequence);
    }
    return exo::apps::run_plan_lines(std::cin, std::cout, std::cerr, sequence);
  } catch (const std::exception& e) {
    std::cerr << "exo_plan: " << e.what() << '\n';
    return 2;
  }
}
