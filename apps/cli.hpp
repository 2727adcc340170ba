// apps/cli.hpp: the command lines of the DDS processes (exo_sim, exo_controller, exo_record,
// exo_push): --name value options and --name flags, each checked, with an error that names the
// option, the value and what was expected; and the main() they share (help, exit codes, Ctrl-C,
// the real-time priority).
#pragma once
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "exo/dds/loop.hpp"
#include "exo/dds/security.hpp"
#include "version.hpp"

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

/// --secure KEYSTORE, else EXO_DDS_KEYSTORE: every participant of this process joins DDS as the
/// keystore's identity enclave, checked now (a bad keystore: DdsError naming the file, exit 2).
inline void apply_security(const Args& a, const char* enclave) {
  if (const auto keystore = dds::resolve_keystore(a.get("--secure"))) {
    const dds::Security security{*keystore, enclave};
    dds::check_keystore(security);
    dds::set_process_security(security);
  }
}

/// Set on SIGINT / SIGTERM once process_main has installed its handlers: the loops end on it,
/// cleanly (the recorder still writes its summary, every writer waits for its acknowledgements).
inline std::atomic<bool> g_stop{false};
inline void request_stop(int /*signal*/) { g_stop = true; }

/// The main() of a process of the loop. --help or -h prints the usage, --version the version
/// (exit 0); parse() reads the command line and the files it names: a UsageError is printed with
/// the usage, any other error alone, both exit 2. Then Ctrl-C and SIGTERM set g_stop and run()
/// goes; what it throws exits 3.
template <class Parse, class Run>
int process_main(const char* name, const char* usage, int argc, char** argv, Parse parse, Run run) {
  if (argc == 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::cout << usage << "  -h, --help: this text; --version: the version and commit\n";
    return 0;
  }
  if (argc == 2 && std::string(argv[1]) == "--version") {
    print_version(name);
    return 0;
  }
  try {
    parse();
  } catch (const UsageError& e) {
    std::cerr << name << ": " << e.what() << "\n" << usage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << name << ": " << e.what() << '\n';
    return 2;
  }
  (void)std::signal(SIGINT, request_stop);
  (void)std::signal(SIGTERM, request_stop);
  try {
    return run();
  } catch (const std::exception& e) {
    std::cerr << name << ": " << e.what() << '\n';
    return 3;
  }
}

/// --rt-priority P (0: the normal scheduler) of a process without DDS: SCHED_FIFO for it and the
/// threads it starts; false, said on stderr, when the system refuses it.
inline bool apply_rt_priority(const char* name, long priority) {
  if (priority <= 0) return true;
  const std::string err = dds::set_realtime_priority(static_cast<int>(priority));
  if (err.empty()) return true;
  std::cerr << name << ": --rt-priority: " << err << '\n';
  return false;
}

/// --rt-priority P of a DDS loop process, in two steps: `before` ahead of the participant
/// (dds::prepare_loop_realtime), then after it (dds::enter_loop_realtime), said on stderr. false,
/// said on stderr, when the system refuses either.
inline bool apply_loop_rt(const char* name, long priority, bool before) {
  if (priority <= 0) return true;
  std::string err;
  if (before) {
    err = dds::prepare_loop_realtime();
  } else {
    const dds::LoopRealtime r = dds::enter_loop_realtime(static_cast<int>(priority));
    err = r.error;
    if (err.empty())
      std::cerr << name << ": real time: loop thread SCHED_FIFO " << priority << ", "
                << r.receive_threads << " receive threads SCHED_FIFO "
                << (priority > 1 ? priority - 1 : 1) << ", other DDS threads nice "
                << dds::kHelperNice << '\n';
  }
  if (err.empty()) return true;
  std::cerr << name << ": --rt-priority: " << err << '\n';
  return false;
}

}  // namespace exo::apps
