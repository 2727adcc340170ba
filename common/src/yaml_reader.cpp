#include "exo/common/yaml_reader.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace exo::common {
namespace {

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "<missing>";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return "<a list>";
  return "<a map>";
}

std::string range_text(double lo, double hi, bool lo_open) {
  std::ostringstream s;
  if (hi == kInf) {
    s << "a number " << (lo_open ? "> " : ">= ") << lo;
  } else {
    s << "a number in " << (lo_open ? "(" : "[") << lo << ", " << hi << "]";
  }
  return s.str();
}

}  // namespace

Section::Section(std::string source, std::string path, const YAML::Node& node)
    : source_(std::move(source)), path_(std::move(path)), node_(node) {
  if (!node_.IsMap()) fail_here("expected a map of keys");
}

Section Section::parse(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ": not valid YAML: " + e.what());
  }
  return Section(source, "", root);
}

Section Section::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open the file");
  std::stringstream text;
  text << in.rdbuf();
  return parse(text.str(), path);
}

void Section::fail(const std::string& key, const YAML::Node& value,
                   const std::string& expected) const {
  throw ConfigError(source_ + ": key '" + full(key) + "': value " + describe(value) +
                    ": expected " + expected);
}

bool Section::has(const std::string& key) const {
  const YAML::Node n = node_[key];
  return n.IsDefined() && !n.IsNull();
}

Section Section::section(const std::string& key) {
  const YAML::Node n = get(key);
  if (!n.IsMap()) fail(key, n, "a map of keys");
  return Section(source_, full(key), n);
}

double Section::number(const std::string& key, double lo, double hi, bool lo_open) {
  return to_number(key, get(key), lo, hi, lo_open);
}

double Section::number_or(const std::string& key, double fallback, double lo, double hi,
                          bool lo_open) {
  if (!has(key)) {
    used_.insert(key);
    return fallback;
  }
  return number(key, lo, hi, lo_open);
}

int Section::integer(const std::string& key, int lo, int hi) {
  const YAML::Node n = get(key);
  const std::string expected =
      "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  int v = 0;
  try {
    if (!n.IsScalar()) fail(key, n, expected);
    v = n.as<int>();
  } catch (const YAML::Exception&) {
    fail(key, n, expected);
  }
  if (v < lo || v > hi) fail(key, n, expected);
  return v;
}

bool Section::boolean(const std::string& key) {
  const YAML::Node n = get(key);
  try {
    if (n.IsScalar()) return n.as<bool>();
  } catch (const YAML::Exception&) {
  }
  fail(key, n, "true or false");
}

std::array<double, 3> Section::array3(const std::string& key, double lo, double hi, bool lo_open) {
  const YAML::Node n = get(key);
  if (!n.IsSequence() || n.size() != 3) {
    fail(key, n, "a list of 3 numbers (hip abd/add, hip flex/ext, knee flex/ext)");
  }
  std::array<double, 3> out{};
  for (std::size_t i = 0; i < 3; ++i) {
    out[i] = to_number(key + "[" + std::to_string(i) + "]", n[i], lo, hi, lo_open);
  }
  return out;
}

std::vector<double> Section::numbers(const std::string& key, std::size_t size, double lo,
                                     double hi) {
  const YAML::Node n = get(key);
  if (!n.IsSequence() || n.size() != size) {
    fail(key, n, "a list of " + std::to_string(size) + " numbers");
  }
  std::vector<double> out(size);
  for (std::size_t i = 0; i < size; ++i) {
    out[i] = to_number(key + "[" + std::to_string(i) + "]", n[i], lo, hi, false);
  }
  return out;
}

std::array<bool, 3> Section::bools3(const std::string& key) {
  const YAML::Node n = get(key);
  const std::string expected = "a list of 3 booleans (hip abd/add, hip flex/ext, knee flex/ext)";
  if (!n.IsSequence() || n.size() != 3) fail(key, n, expected);
  std::array<bool, 3> out{};
  for (std::size_t i = 0; i < 3; ++i) {
    try {
      if (!n[i].IsScalar()) fail(key, n, expected);
      out[i] = n[i].as<bool>();
    } catch (const YAML::Exception&) {
      fail(key + "[" + std::to_string(i) + "]", n[i], "true or false");
    }
  }
  return out;
}

std::string Section::choice(const std::string& key, const std::vector<std::string>& allowed) {
  const YAML::Node n = get(key);
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  if (!n.IsScalar()) fail(key, n, "one of " + list);
  const std::string& v = n.Scalar();
  for (const auto& a : allowed) {
    if (v == a) return a;
  }
  fail(key, n, "one of " + list);
}

std::string Section::text(const std::string& key) {
  const YAML::Node n = get(key);
  if (!n.IsScalar()) fail(key, n, "a text");
  return n.Scalar();
}

std::vector<Section> Section::list(const std::string& key) {
  const YAML::Node n = get(key);
  if (!n.IsSequence()) fail(key, n, "a list");
  std::vector<Section> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string path = key + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap()) fail(path, n[i], "a map of keys");
    out.emplace_back(source_, full(path), n[i]);
  }
  return out;
}

std::vector<std::string> Section::keys() const {
  std::vector<std::string> out;
  for (const auto& kv : node_) out.push_back(kv.first.Scalar());
  return out;
}

void Section::done() const {
  for (const auto& kv : node_) {
    const std::string k = kv.first.Scalar();
    if (!used_.count(k)) {
      throw ConfigError(source_ + ": key '" + full(k) + "': unknown key (not part of the " +
                        (path_.empty() ? std::string("top level") : "'" + path_ + "' section") +
                        "; check the spelling)");
    }
  }
}

std::string Section::full(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void Section::fail_here(const std::string& expected) const {
  throw ConfigError(source_ + ": key '" + (path_.empty() ? std::string("<top level>") : path_) +
                    "': value " + describe(node_) + ": " + expected);
}

YAML::Node Section::get(const std::string& key) {
  used_.insert(key);
  const YAML::Node n = node_[key];
  if (!n.IsDefined() || n.IsNull()) {
    throw ConfigError(source_ + ": key '" + full(key) + "': missing (every key is required)");
  }
  return n;
}

double Section::to_number(const std::string& key, const YAML::Node& n, double lo, double hi,
                          bool lo_open) const {
  const std::string expected = range_text(lo, hi, lo_open);
  double v = 0.0;
  try {
    if (!n.IsScalar()) fail(key, n, expected);
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(key, n, expected);
  }
  if (!std::isfinite(v) || v > hi || v < lo || (lo_open && v == lo)) fail(key, n, expected);
  return v;
}

}  // namespace exo::common
