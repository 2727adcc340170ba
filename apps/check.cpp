#include "check.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "run_pool.hpp"
#include "scenario.hpp"

namespace exo::apps {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string xml_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        // XML 1.0 has no other control characters than tab, newline and carriage return
        if (static_cast<unsigned char>(c) >= 0x20 || c == '\t' || c == '\n' || c == '\r') out += c;
    }
  }
  return out;
}

std::string seconds(double s, int decimals = 3) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, s);
  return buf;
}

std::string joined(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& p : parts) out.append(out.empty() ? "" : "; ").append(p);
  return out;
}

const char* verdict_word(CheckResult::Verdict v) {
  switch (v) {
    case CheckResult::Verdict::kPass:
      return "PASS";
    case CheckResult::Verdict::kFail:
      return "FAIL";
    case CheckResult::Verdict::kError:
      return "ERROR";
  }
  return "ERROR";
}

void print_verdict(const CheckResult& r) {
  std::string line = verdict_word(r.verdict);
  line.resize(6, ' ');
  line += r.name;
  if (r.verdict != CheckResult::Verdict::kError || r.wall_s > 0.0)
    line += " (" + seconds(r.wall_s, 1) + " s)";
  if (r.verdict == CheckResult::Verdict::kFail) line += ": " + joined(r.failures);
  if (r.verdict == CheckResult::Verdict::kError) line += ": " + r.error;
  if (r.verdict != CheckResult::Verdict::kPass && !r.dir.empty()) line += " -> " + r.dir.string();
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

}  // namespace

std::vector<fs::path> scenario_files(const std::vector<fs::path>& inputs) {
  std::vector<fs::path> files;
  for (const auto& in : inputs) {
    if (fs::is_directory(in)) {
      std::vector<fs::path> found;
      for (const auto& e : fs::recursive_directory_iterator(in))
        if (e.is_regular_file() && e.path().extension() == ".yaml") found.push_back(e.path());
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (fs::is_regular_file(in)) {
      files.push_back(in);
    } else {
      throw std::invalid_argument(in.string() + ": no such scenario file or folder");
    }
  }
  return files;
}

std::string junit_xml(const std::vector<CheckResult>& results, double wall_s) {
  int failures = 0, errors = 0;
  for (const auto& r : results) {
    failures += r.verdict == CheckResult::Verdict::kFail ? 1 : 0;
    errors += r.verdict == CheckResult::Verdict::kError ? 1 : 0;
  }
  std::ostringstream x;
  const std::string counts = " tests=\"" + std::to_string(results.size()) + "\" failures=\"" +
                             std::to_string(failures) + "\" errors=\"" + std::to_string(errors) +
                             "\"";
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x << "<testsuites name=\"exohil scenarios\"" << counts << " time=\"" << seconds(wall_s)
    << "\">\n";
  x << "  <testsuite name=\"exo_scenario check\"" << counts << " skipped=\"0\" time=\""
    << seconds(wall_s) << "\">\n";
  for (const auto& r : results) {
    x << "    <testcase classname=\"exohil.scenarios\" name=\"" << xml_escape(r.name)
      << "\" file=\"" << xml_escape(r.file.string()) << "\" time=\"" << seconds(r.wall_s) << "\"";
    const std::string folder = r.dir.empty() ? "" : "run folder: " + r.dir.string() + "\n";
    if (r.verdict == CheckResult::Verdict::kPass) {
      x << ">\n      <system-out>" << xml_escape(folder) << "</system-out>\n    </testcase>\n";
    } else if (r.verdict == CheckResult::Verdict::kFail) {
      x << ">\n      <failure type=\"criteria\" message=\"" << xml_escape(joined(r.failures))
        << "\">" << xml_escape(folder);
      for (const auto& f : r.failures) x << xml_escape(f) << '\n';
      x << "</failure>\n    </testcase>\n";
    } else {
      x << ">\n      <error type=\"error\" message=\"" << xml_escape(r.error) << "\">"
        << xml_escape(folder) << xml_escape(r.error) << "\n</error>\n    </testcase>\n";
    }
  }
  x << "  </testsuite>\n</testsuites>\n";
  return x.str();
}

int run_check(const std::vector<fs::path>& inputs, const fs::path& out_dir, int jobs,
              const std::optional<fs::path>& junit) {
  const std::vector<fs::path> files = scenario_files(inputs);
  if (files.empty()) {
    std::fprintf(stderr, "exo_scenario check: no scenario files (*.yaml) in the inputs given\n");
    return 2;
  }
  const auto t0 = std::chrono::steady_clock::now();
  fs::create_directories(out_dir);
  std::vector<CheckResult> results(files.size());
  std::vector<Job> jobs_todo;
  std::map<fs::path, std::size_t> index_of;  // run folder -> result
  std::set<std::string> names;
  for (std::size_t i = 0; i < files.size(); ++i) {
    CheckResult& r = results[i];
    r.file = files[i];
    r.name = files[i].stem().string();
    try {
      Job job;
      job.scenario = load_scenario(files[i].string());
      r.name = job.scenario.name;
      // two files of the same scenario name run into folders of their own
      std::string folder = r.name;
      for (int k = 2; names.count(folder) != 0; ++k) folder = r.name + "_" + std::to_string(k);
      names.insert(folder);
      job.dir = out_dir / folder;
      r.dir = job.dir;
      index_of[job.dir] = i;
      jobs_todo.push_back(std::move(job));
    } catch (const std::exception& e) {
      r.verdict = CheckResult::Verdict::kError;
      r.error = e.what();
      print_verdict(r);
    }
  }
  std::fprintf(stderr, "exo_scenario check: %zu scenarios (%zu to run) with -j %d -> %s\n",
               files.size(), jobs_todo.size(), jobs, out_dir.c_str());
  Pool pool(jobs, true, /*resume=*/false);
  std::map<fs::path, std::chrono::steady_clock::time_point> started;
  std::size_t next = 0;
  while (next < jobs_todo.size() || !pool.idle()) {
    while (next < jobs_todo.size() && !pool.full()) {
      const Job& job = jobs_todo[next++];
      started[job.dir] = std::chrono::steady_clock::now();
      if (pool.start(job) == Pool::Start::kHeldElsewhere) {
        CheckResult& r = results.at(index_of.at(job.dir));
        r.verdict = CheckResult::Verdict::kError;
        r.error = "another process is running it into " + job.dir.string() +
                  " (two checks with one --out): use another --out";
        print_verdict(r);
      }
    }
    if (pool.idle()) break;
    const Finished f = pool.wait_one();
    CheckResult& r = results.at(index_of.at(f.dir));
    r.wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started[f.dir]).count();
    if (!f.ok) {
      r.verdict = CheckResult::Verdict::kError;
      r.error = f.error;
      r.dir = f.dir.string() + ".failed";
    } else {
      const json s = read_json(f.dir / "summary.json");
      if (s.value("diverged", false)) {
        r.verdict = CheckResult::Verdict::kError;
        r.error = "the simulation diverged";
      } else if (s.value("passed", false)) {
        r.verdict = CheckResult::Verdict::kPass;
      } else {
        r.verdict = CheckResult::Verdict::kFail;
        for (const auto& failure : s.value("failures", json::array()))
          r.failures.push_back(failure.get<std::string>());
        if (r.failures.empty()) r.failures.emplace_back("the criteria did not hold");
      }
    }
    print_verdict(r);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int passed = 0, failed = 0, errors = 0;
  for (const auto& r : results) {
    passed += r.verdict == CheckResult::Verdict::kPass ? 1 : 0;
    failed += r.verdict == CheckResult::Verdict::kFail ? 1 : 0;
    errors += r.verdict == CheckResult::Verdict::kError ? 1 : 0;
  }
  if (junit) {
    if (junit->has_parent_path()) fs::create_directories(junit->parent_path());
    std::ofstream out(*junit);
    out << junit_xml(results, wall);
    if (!out) throw std::runtime_error("cannot write " + junit->string());
  }
  const std::string report = junit ? "; JUnit: " + junit->string() : std::string();
  std::printf(
      "exo_scenario check: %d of %zu passed, %d failed, %d could not run (%.0f s) -> %s%s\n",
      passed, results.size(), failed, errors, wall, out_dir.c_str(), report.c_str());
  return failed + errors > 0 ? 1 : 0;
}

}  // namespace exo::apps
