// sim/apps/cli.hpp: the command lines of the DDS processes (exo_sim, exo_controller, exo_record,
// exo_push): --name value options and --name flags, each checked, with an error that names the
// option, the value and what was expected.
#pragma once
#include <cmath>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace exo::apps {

/// A command line that cannot be run: the process prints it with its usage and exits 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Args {
 public:
  /// flags: options without a value; options: options with one. Anything else throws UsageError.
  Args(int argc, char** argv, const std::set<std::string>& flags,
       const std::set<std::string>& options) {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (flags.count(a) != 0) {
        flags_.insert(a);
      } else if (options.count(a) != 0) {
        if (i + 1 >= argc) throw UsageError(a + ": expected a value after it");
        values_[a] = argv[++i];
      } else {
        throw UsageError("unknown option '" + a + "'");
      }
    }
  }

  [[nodiscard]] bool flag(const std::string& name) const { return flags_.count(name) != 0; }
  [[nodiscard]] std::optional<std::string> get(const std::string& name) const {
    auto it = values_.find(name);
    if (it == values_.end()) return std::nullopt;
    return it->second;
  }
  /// A number in [lo, hi]; fallback when the option is absent.
  [[nodiscard]] double number(const std::string& name, double fallback, double lo,
                              double hi) const {
    const auto v = get(name);
    if (!v) return fallback;
    char* end = nullptr;
    const double x = std::strtod(v->c_str(), &end);
    if (v->empty() || end != v->c_str() + v->size() || !std::isfinite(x) || x < lo || x > hi) {
      throw UsageError(name + " '" + *v + "': expected a number in [" + fmt(lo) + ", " + fmt(hi) +
                       "]");
    }
    return x;
  }
  [[nodiscard]] long integer(const std::string& name, long fallback, long lo, long hi) const {
    const auto v = get(name);
    if (!v) return fallback;
    char* end = nullptr;
    const long x = std::strtol(v->c_str(), &end, 10);
    if (v->empty() || end != v->c_str() + v->size() || x < lo || x > hi) {
      throw UsageError(name + " '" + *v + "': expected an integer in [" + std::to_string(lo) +
                       ", " + std::to_string(hi) + "]");
    }
    return x;
  }
  /// One of the choices; fallback when absent.
  [[nodiscard]] std::string choice(const std::string& name, const std::string& fallback,
                                   const std::vector<std::string>& choices) const {
    const auto v = get(name);
    if (!v) return fallback;
    for (const auto& c : choices)
      if (*v == c) return c;
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
    throw UsageError(name + " '" + *v + "': expected one of " + list);
  }

 private:
  static std::string fmt(double x) {
    std::string s = std::to_string(x);
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
  }
  std::set<std::string> flags_;
  std::map<std::string, std::string> values_;
};

}  // namespace exo::apps
