// fuzz/fuzz_util.hpp: what the harnesses share: a file per process for the loaders that take a
// path, and the input split into fields.
#pragma once
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace exo::fuzz {

/// Writes data to a file of this process (in TMPDIR) named with the extension, and returns its
/// path.
inline std::string write_input(const std::uint8_t* data, std::size_t size, const char* ext) {
  static const std::string dir = [] {
    const auto d =
        std::filesystem::temp_directory_path() / ("exo_fuzz_" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    return d.string();
  }();
  const std::string path = dir + "/input" + ext;
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    if (size > 0) (void)std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  return path;
}

/// The input as fields separated by '\n' (at most n; the last takes the rest).
inline std::vector<std::string_view> fields(std::string_view s, std::size_t n) {
  std::vector<std::string_view> out;
  while (out.size() + 1 < n) {
    const auto nl = s.find('\n');
    if (nl == std::string_view::npos) break;
    out.push_back(s.substr(0, nl));
    s.remove_prefix(nl + 1);
  }
  out.push_back(s);
  while (out.size() < n) out.emplace_back();
  return out;
}

}  // namespace exo::fuzz
