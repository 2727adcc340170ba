// The parts of sweeps that are arithmetic: the grid's order, the random sample's determinism and
// range, the parameters' checks and effects, and the Eurobench step metrics; and what lets
// processes share one output folder: run claims, the folder's lock, per-process temporary names,
// and the progress line.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <string>

#include "exo/common/yaml_reader.hpp"
#include "run_pool.hpp"
#include "step_metrics.hpp"
#include "sweep.hpp"

namespace exo::apps {
namespace {

namespace fs = std::filesystem;

const std::string kModels = EXO_MODELS_DIR;

fs::path write_spec(const std::string& name, const std::string& body) {
  const fs::path dir = fs::temp_directory_path() / "exo_sweep_tests";
  fs::create_directories(dir);
  fs::path p = dir / name;
  std::ofstream(p) << "base: " << kModels << "/scenarios/forward_push_200n_exo_assist.yaml\n"
                   << body;
  return p;
}

/// The message of the error loading a spec gives, or "no error".
std::string message(const std::string& name, const std::string& body) {
  try {
    (void)load_sweep(write_spec(name, body));
  } catch (const common::ConfigError& e) {
    return std::string(e.what());
  }
  return std::string("no error");
}

TEST(Sweep, GridHasEveryCombinationWithTheLastParameterFastest) {
  const SweepSpec spec = load_sweep(write_spec("grid.yaml",
                                               "name: g\nparameters:\n"
                                               "  push.force_n: {min: 100, max: 300, count: 3}\n"
                                               "  exo.mode: [zero_torque, assist]\n"));
  ASSERT_EQ(spec.runs, 6);
  const auto pts = expand(spec);
  ASSERT_EQ(pts.size(), 6U);
  EXPECT_EQ(pts[0].values[0].second, "100");
  EXPECT_EQ(pts[0].values[1].second, "zero_torque");
  EXPECT_EQ(pts[1].values[1].second, "assist");
  EXPECT_EQ(pts[2].values[0].second, "200");
  EXPECT_EQ(pts[5].values[0].second, "300");
  std::set<std::string> all;
  for (const auto& p : pts) all.insert(p.values[0].second + "/" + p.values[1].second);
  EXPECT_EQ(all.size(), 6U);
}

TEST(Sweep, RandomSampleIsInRangeAndTheSameForTheSameSeed) {
  const std::string body =
      "name: r\nsampling: random\nruns: 200\nseed: SEED\nparameters:\n"
      "  push.direction_deg: {min: -90, max: 90}\n  exo.preset: [w1, w2, w3]\n";
  auto with_seed = [&](const std::string& seed) {
    std::string b = body;
    b.replace(b.find("SEED"), 4, seed);
    return expand(load_sweep(write_spec("random_" + seed + ".yaml", b)));
  };
  const auto a = with_seed("7"), b = with_seed("7"), c = with_seed("8");
  ASSERT_EQ(a.size(), 200U);
  std::set<std::string> presets;
  double lo = 1e9, hi = -1e9;
  int differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].values, b[i].values);
    differ += a[i].values != c[i].values ? 1 : 0;
    const double d = std::stod(a[i].values[0].second);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
    presets.insert(a[i].values[1].second);
  }
  EXPECT_GE(lo, -90.0);
  EXPECT_LE(hi, 90.0);
  EXPECT_LT(lo, -80.0);  // 200 uniform draws reach near both ends
  EXPECT_GT(hi, 80.0);
  EXPECT_EQ(presets.size(), 3U);
  EXPECT_GT(differ, 190);
}

TEST(Sweep, BadSpecsNameTheKeyAndTheValue) {
  EXPECT_NE(message("b1.yaml", "name: b\nparameters: {push.speed: [1]}\n")
                .find("unknown parameter 'push.speed'"),
            std::string::npos);
  EXPECT_NE(message("b2.yaml", "name: b\nparameters: {push.force_n: [100, 9000]}\n")
                .find("value '9000': expected a number in [0, 5000]"),
            std::string::npos);
  EXPECT_NE(message("b3.yaml", "name: b\nparameters: {exo.mode: [fast]}\n")
                .find("expected one of none, zero_torque, assist"),
            std::string::npos);
  EXPECT_NE(message("b4.yaml", "name: b\nparameters: {push.force_n: {min: 1, max: 2}}\n")
                .find("a grid range needs count"),
            std::string::npos);
  EXPECT_NE(message("b5.yaml", "name: b\nsampling: random\nparameters: {push.force_n: [1]}\n")
                .find("sampling random needs runs"),
            std::string::npos);
  EXPECT_NE(message("b6.yaml", "name: b\nparameters: {push.force_n: [1]}\nspeed: 2\n")
                .find("unknown key 'speed'"),
            std::string::npos);
}

TEST(Sweep, ParametersChangeTheScenario) {
  Scenario sc = load_scenario(kModels + "/scenarios/forward_push_200n_exo_assist.yaml");
  apply_param(sc, "push.impulse_ns", "20", "test");
  // half-sine over 0.1 s: impulse = F T 2 / pi
  EXPECT_NEAR(sc.pushes[0].force_n * 0.1 * 2.0 / M_PI, 20.0, 1e-9);
  apply_param(sc, "exo.mode", "none", "test");
  EXPECT_EQ(sc.mode, ExoMode::kNone);
  EXPECT_FALSE(sc.sim.with_exo);
  const double k0 = sc.sim.cuffs[1].k_translation_n_per_m;
  const double d0 = sc.sim.cuffs[1].d_translation_n_s_per_m;
  apply_param(sc, "cuffs.stiffness_scale", "4", "test");
  EXPECT_NEAR(sc.sim.cuffs[1].k_translation_n_per_m, 4 * k0, 1e-9);
  EXPECT_NEAR(sc.sim.cuffs[1].d_translation_n_s_per_m, 2 * d0, 1e-9);  // same damping ratio
  apply_param(sc, "human.stepping", "false", "test");
  EXPECT_FALSE(sc.sim.human.stepping);
  EXPECT_THROW(apply_param(sc, "human.stepping", "maybe", "test"), common::ConfigError);
  EXPECT_THROW(apply_param(sc, "push.impulse_ns", "1000", "test"), common::ConfigError);  // > 5 kN
  apply_param(sc, "exo.com_model", "leg_kinematics", "test");
  EXPECT_EQ(sc.com_model, std::optional<std::string>("leg_kinematics"));
  EXPECT_EQ(controller_config_for(sc).com_model, controller::ComModel::kLegKinematics);
  EXPECT_THROW(apply_param(sc, "exo.com_model", "imu", "test"), common::ConfigError);
}

TEST(Sweep, CasesVaryTheirParametersTogetherAsTheFirstParameter) {
  const SweepSpec spec =
      load_sweep(write_spec("cases.yaml",
                            "name: c\ncases:\n"
                            "  small: {human.height_m: 1.60, human.mass_kg: 55}\n"
                            "  tall: {human.height_m: 1.80, human.mass_kg: 80}\n"
                            "parameters:\n  push.direction_deg: [-20, 20]\n"));
  ASSERT_EQ(spec.runs, 4);
  const auto pts = expand(spec);
  EXPECT_EQ(pts[0].values[0], std::make_pair(std::string("case"), std::string("small")));
  EXPECT_EQ(pts[1].values[0].second, "small");
  EXPECT_EQ(pts[2].values[0].second, "tall");
  EXPECT_EQ(pts[3].values[1].second, "20");
  Scenario sc = spec.base_scenario;
  apply_point(spec, sc, pts[3], "test");
  EXPECT_DOUBLE_EQ(sc.sim.subject.height_m, 1.80);
  EXPECT_DOUBLE_EQ(sc.sim.subject.mass_kg, 80.0);
  EXPECT_DOUBLE_EQ(sc.pushes[0].direction_deg, 20.0);
  // a case's values are checked like any parameter
  try {
    (void)load_sweep(write_spec("bad_case.yaml",
                                "name: c\ncases:\n  giant: {human.height_m: 3.5}\n"
                                "parameters:\n  push.force_n: [100]\n"));
    ADD_FAILURE() << "a 3.5 m subject was accepted";
  } catch (const common::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("cases.giant"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'3.5'"), std::string::npos) << e.what();
  }
  // a key in a case and among the parameters
  EXPECT_NE(message("case_overlap.yaml",
                    "name: c\ncases:\n  a: {push.force_n: 100}\nparameters:\n"
                    "  push.force_n: [200]\n")
                .find("cases.a: key 'push.force_n' is also a parameter"),
            std::string::npos);
  // a combination out of range: 100 N s in a 0.02 s half-sine is 7854 N (> 5 kN)
  const std::string m = message("case_combination.yaml",
                                "name: c\ncases:\n  short: {push.duration_s: 0.02}\n"
                                "  long: {push.duration_s: 0.2}\nparameters:\n"
                                "  push.impulse_ns: [10, 100]\n");
  EXPECT_NE(m.find("cases.short with parameters"), std::string::npos) << m;
  EXPECT_NE(m.find("push.impulse_ns"), std::string::npos) << m;
}

TEST(StepMetrics, LengthWidthAndTimeAfterThePush) {
  const std::array<Eigen::Vector2d, 2> feet0 = {Eigen::Vector2d(0.0, 0.09),
                                                Eigen::Vector2d(0.0, -0.09)};
  std::vector<LandedStep> steps = {
      {1, 1.0, 1.2, Eigen::Vector2d(0.05, -0.09)},  // before the push: not counted, moves the foot
      {1, 3.1, 3.5, Eigen::Vector2d(0.35, -0.20)},  // right foot ahead of the left
      {0, 3.6, 3.9, Eigen::Vector2d(0.40, 0.10)},   // left foot, ahead of the right's new place
  };
  const StepMetrics m = step_metrics(steps, feet0, 3.0);
  ASSERT_EQ(m.length_m.size(), 2U);
  EXPECT_NEAR(m.length_m[0], 0.35, 1e-12);
  EXPECT_NEAR(m.width_m[0], 0.29, 1e-12);
  EXPECT_NEAR(m.time_s[0], 0.5, 1e-12);
  EXPECT_NEAR(m.length_m[1], 0.05, 1e-12);
  EXPECT_NEAR(m.width_m[1], 0.30, 1e-12);
  EXPECT_NEAR(m.time_s[1], 0.4, 1e-12);

  const fs::path dir = fs::temp_directory_path() / "exo_sweep_tests" / "eurobench";
  write_eurobench(dir, m);
  std::ifstream n(dir / "pi_number_of_steps.yaml"), l(dir / "pi_step_length.yaml");
  std::string ns((std::istreambuf_iterator<char>(n)), {}),
      ls((std::istreambuf_iterator<char>(l)), {});
  EXPECT_EQ(ns, "type: 'scalar'\nvalue: 2\n");
  EXPECT_EQ(ls, "type: 'vector'\nvalue: [0.35, 0.05]\n");
}

/// A child process that takes a claim (try_take, or the waiting lock), says so on a pipe, then
/// holds it until it is killed or `hold_s` passed; the parent has its pid.
pid_t holder(const fs::path& path, bool waiting, double hold_s, bool remove = false) {
  int p[2];
  if (pipe(p) != 0) return -1;
  const pid_t pid = fork();
  if (pid == 0) {
    (void)close(p[0]);
    {
      FileLock l = waiting ? FileLock::wait(path) : FileLock::try_take(path);
      const char c = l.held() ? 'y' : 'n';
      (void)!write(p[1], &c, 1);
      usleep(static_cast<useconds_t>(hold_s * 1e6));
      std::ofstream(path.string() + ".released") << "1";
      if (remove) l.release_and_remove();  // as a run's claim when the run is in place
    }
    _exit(0);
  }
  (void)close(p[1]);
  char c = 0;
  (void)!read(p[0], &c, 1);
  (void)close(p[0]);
  return c == 'y' ? pid : -1;
}

fs::path fresh_dir(const std::string& name) {
  fs::path dir = fs::temp_directory_path() / "exo_sweep_tests" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(RunClaim, AHeldRunIsRefusedAndTakenOnceItsHolderDied) {
  const fs::path lock = fresh_dir("claim") / "000007.lock";
  const pid_t pid = holder(lock, false, 60.0);
  ASSERT_GT(pid, 0);
  EXPECT_FALSE(FileLock::try_take(lock).held()) << "a run another process holds";
  // a shard killed (preempted, cancelled) leaves its lock file but not its lock
  (void)kill(pid, SIGKILL);
  (void)waitpid(pid, nullptr, 0);
  ASSERT_TRUE(fs::exists(lock));
  FileLock mine = FileLock::try_take(lock);
  EXPECT_TRUE(mine.held());
  mine.release_and_remove();
  EXPECT_FALSE(fs::exists(lock));
  EXPECT_TRUE(FileLock::try_take(lock).held()) << "a removed claim is taken anew";
}

TEST(RunClaim, TheFolderLockWaitsForItsHolder) {
  const fs::path lock = fresh_dir("wait") / "sweep.lock";
  const pid_t pid = holder(lock, true, 0.3);
  ASSERT_GT(pid, 0);
  {
    const FileLock l = FileLock::wait(lock);
    EXPECT_TRUE(l.held());
    // the holder wrote this before it let go
    EXPECT_TRUE(fs::exists(lock.string() + ".released"));
  }
  (void)waitpid(pid, nullptr, 0);
  EXPECT_TRUE(fs::exists(lock)) << "the folder's lock file stays";
}

// A process that meets a claimed run with nothing else left waits for it (the holder may be a
// requeued task's dead predecessor whose lock NFS keeps for a while), also when the holder
// removes the lock file as it lets go (a run put in place): then the file at the path is taken.
TEST(RunClaim, ABlockingClaimWaitsForTheHolder) {
  for (const bool removed : {false, true}) {
    const fs::path lock = fresh_dir("block") / "000003.lock";
    const pid_t pid = holder(lock, false, 0.3, removed);
    ASSERT_GT(pid, 0);
    EXPECT_FALSE(FileLock::try_take(lock).held());
    FileLock mine = FileLock::try_take(lock, true);
    EXPECT_TRUE(mine.held()) << removed;
    EXPECT_TRUE(fs::exists(lock.string() + ".released")) << "taken before the holder let go";
    EXPECT_TRUE(fs::exists(lock)) << "the claim is on the file at the path";
    (void)waitpid(pid, nullptr, 0);
    // held: another taker is refused
    const pid_t other = holder(lock, false, 0.0);
    EXPECT_EQ(other, -1);
    if (other > 0) (void)waitpid(other, nullptr, 0);
    if (other < 0) (void)wait(nullptr);  // the refused holder's process
    mine.release_and_remove();
  }
}

TEST(RunClaim, TemporaryNamesDifferBetweenProcesses) {
  const fs::path f = fresh_dir("tmpname") / "results.csv";
  const std::string mine = temp_name(f).string();
  EXPECT_EQ(mine.rfind(f.string() + ".tmp.", 0), 0U) << mine;
  EXPECT_NE(mine.find(std::to_string(getpid())), std::string::npos) << mine;
  int p[2];
  ASSERT_EQ(pipe(p), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string theirs = temp_name(f).string();
    (void)!write(p[1], theirs.data(), theirs.size());
    _exit(0);
  }
  (void)close(p[1]);
  char buf[512] = {};
  (void)!read(p[0], buf, sizeof buf - 1);
  (void)close(p[0]);
  (void)waitpid(pid, nullptr, 0);
  EXPECT_NE(mine, std::string(buf));
  write_text(f, "a,b\n");
  EXPECT_FALSE(fs::exists(temp_name(f)));
  std::ifstream in(f);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(text, "a,b\n");
}

TEST(Progress, ALogGetsALineEveryIntervalATerminalOneLineRedrawn) {
  Progress log("sweep x", 8);
  log.set_terminal(false, 3600.0);
  log.resumed(2);
  testing::internal::CaptureStderr();
  log.update(3, 0);
  log.update(4, 1);  // within the interval: not printed
  log.update(8, 1, true);
  const std::string out = testing::internal::GetCapturedStderr();
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 2) << out;
  EXPECT_NE(out.find("sweep x: 3 / 8 runs (2 resumed, 0 failed), 0 s, about 0 s left\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("sweep x: 8 / 8 runs (2 resumed, 1 failed)"), std::string::npos) << out;

  Progress tty("capture y", 4);
  tty.set_terminal(true, 5.0);
  testing::internal::CaptureStderr();
  tty.update(1, 0);
  tty.say("run 2 failed");
  tty.update(4, 1, true);
  const std::string t = testing::internal::GetCapturedStderr();
  // redrawn in place, a message on a line of its own, the last line kept
  EXPECT_EQ(t.rfind("\r\033[Kcapture y: 1 / 4 runs", 0), 0U) << t;
  EXPECT_NE(t.find("\r\033[Krun 2 failed\ncapture y: 1 / 4 runs"), std::string::npos) << t;
  EXPECT_EQ(t.substr(t.size() - 1), "\n");
  EXPECT_EQ(std::count(t.begin(), t.end(), '\n'), 2) << t;
}

}  // namespace
}  // namespace exo::apps
