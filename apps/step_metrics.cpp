#include "step_metrics.hpp"

#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>

namespace exo::apps {

StepMetrics step_metrics(const std::vector<LandedStep>& steps,
                         const std::array<Eigen::Vector2d, 2>& feet0_m, double after_s) {
  StepMetrics m;
  m.after_s = after_s;
  std::array<Eigen::Vector2d, 2> feet = feet0_m;
  double last_event_s = after_s;
  for (const LandedStep& s : steps) {
    const int leg = s.leg == 0 ? 0 : 1;
    if (s.lift_off_s >= after_s) {
      const Eigen::Vector2d& other = feet[1 - leg];
      m.length_m.push_back(s.landed_m.x() - other.x());
      m.width_m.push_back(std::abs(s.landed_m.y() - other.y()));
      m.time_s.push_back(s.touchdown_s - last_event_s);
      last_event_s = s.touchdown_s;
    }
    feet[leg] = s.landed_m;
  }
  return m;
}

namespace {

void write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

std::string vector_yaml(const std::vector<double>& v) {
  std::ostringstream s;
  s << std::setprecision(6) << "type: 'vector'\nvalue: [";
  for (std::size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
  s << "]\n";
  return s.str();
}

}  // namespace

void write_eurobench(const std::filesystem::path& dir, const StepMetrics& m) {
  std::filesystem::create_directories(dir);
  write_file(dir / "pi_step_length.yaml", vector_yaml(m.length_m));
  write_file(dir / "pi_step_width.yaml", vector_yaml(m.width_m));
  write_file(dir / "pi_step_time.yaml", vector_yaml(m.time_s));
  write_file(dir / "pi_number_of_steps.yaml",
             "type: 'scalar'\nvalue: " + std::to_string(m.length_m.size()) + "\n");
}

}  // namespace exo::apps
