// common/include/exo/common/yaml_reader.hpp
#pragma once
#include <yaml-cpp/yaml.h>

#include <array>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace exo::common {

/// Thrown on a bad configuration, model or scenario file; the message names the file, the key,
/// the value and what was expected.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// A map of a YAML file with the keys it has handed out, so that leftovers can be rejected.
/// Every getter throws ConfigError with "<source>: key '<path>': value '<v>': expected <what>".
class Section {
 public:
  Section(std::string source, std::string path, const YAML::Node& node);

  /// Parses YAML text (ConfigError naming the source when it is not YAML) into the top level.
  static Section parse(const std::string& text, const std::string& source);
  /// Reads a file and parses it.
  static Section load(const std::string& path);

  [[noreturn]] void fail(const std::string& key, const YAML::Node& value,
                         const std::string& expected) const;
  [[nodiscard]] bool has(const std::string& key) const;
  Section section(const std::string& key);
  double number(const std::string& key, double lo, double hi, bool lo_open = false);
  double number_or(const std::string& key, double fallback, double lo, double hi,
                   bool lo_open = false);
  int integer(const std::string& key, int lo, int hi);
  bool boolean(const std::string& key);
  std::array<double, 3> array3(const std::string& key, double lo, double hi, bool lo_open = false);
  std::vector<double> numbers(const std::string& key, std::size_t size, double lo, double hi);
  std::array<bool, 3> bools3(const std::string& key);
  std::string choice(const std::string& key, const std::vector<std::string>& allowed);
  std::string text(const std::string& key);
  /// The list under key, each element a map.
  std::vector<Section> list(const std::string& key);
  [[nodiscard]] std::vector<std::string> keys() const;
  /// Rejects every key that was not read.
  void done() const;
  [[nodiscard]] std::string full(const std::string& key) const;
  [[nodiscard]] const std::string& source() const { return source_; }

 private:
  [[noreturn]] void fail_here(const std::string& expected) const;
  YAML::Node get(const std::string& key);
  double to_number(const std::string& key, const YAML::Node& n, double lo, double hi,
                   bool lo_open) const;

  std::string source_;
  std::string path_;
  YAML::Node node_;
  std::set<std::string> used_;
};

}  // namespace exo::common
