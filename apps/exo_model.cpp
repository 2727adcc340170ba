// exo_model: writes the URDF of the virtual human or of the exoskeleton fitted to a subject.
//   exo_model human --height 1.68 --mass 67.7 > human.urdf
//   exo_model exo --height 1.68 --mass 67.7 > exo.urdf
#include <iostream>
#include <string>

#include "exo/sim/models.hpp"
#include "version.hpp"

namespace {
constexpr const char* kUsage =
    "usage: exo_model human|exo [--height M] [--mass KG]\n"
    "  Writes the URDF of the virtual human (Winter's anthropometric tables) or of the\n"
    "  autonomyo-like exoskeleton fitted to the subject to stdout.\n"
    "  Defaults: the paper's mean subject, --height 1.68 --mass 67.7.\n";

double parse(const std::string& name, const std::string& text) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size()) throw std::invalid_argument(name + " '" + text + "': expected a number");
  return v;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << kUsage;
    return 2;
  }
  if (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    std::cout << kUsage;
    return 0;
  }
  if (std::string(argv[1]) == "--version") {
    exo::print_version("exo_model");
    return 0;
  }
  const std::string what = argv[1];
  exo::sim::Subject subject;
  try {
    for (int i = 2; i < argc; ++i) {
      const std::string a = argv[i];
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      if (a == "--height") {
        subject.height_m = parse("--height", argv[++i]);
      } else if (a == "--mass") {
        subject.mass_kg = parse("--mass", argv[++i]);
      } else {
        throw std::invalid_argument("unknown argument '" + a + "'");
      }
    }
    exo::sim::validate(subject);
    if (what == "human") {
      std::cout << exo::sim::human_urdf(subject);
    } else if (what == "exo") {
      std::cout << exo::sim::exo_urdf(subject);
    } else {
      throw std::invalid_argument("unknown model '" + what + "': expected human or exo");
    }
  } catch (const std::exception& e) {
    std::cerr << "exo_model: " << e.what() << "\n" << kUsage;
    return 2;
  }
  return 0;
}
