// apps/version.hpp: what a program answers to --version (cmake/exo_version.cmake writes the
// definitions at every build).
#pragma once
#include <cstdio>

namespace exo {

/// The project's version (CMakeLists.txt project()), e.g. "0.1.0".
[[nodiscard]] const char* version() noexcept;
/// The git commit the program was built from (12 hex digits, "-modified" when the tree had
/// changes; "unknown" outside a git checkout).
[[nodiscard]] const char* git_commit() noexcept;

/// A program's answer to --version on stdout: "exo_sim (exohil 0.1.0, commit 1121659a0b1c)".
inline void print_version(const char* program) {
  std::printf("%s (exohil %s, commit %s)\n", program, version(), git_commit());
}

}  // namespace exo
