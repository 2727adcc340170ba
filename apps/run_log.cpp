#include "run_log.hpp"

#include <cstdio>
#include <stdexcept>

#include "exo/dds/convert.hpp"
#include "exo/hil/master.hpp"
#include "truth_msg.hpp"

namespace exo::apps {

namespace ctl = exo::controller;

void TimingLog::write(const msg::LoopTiming& t) {
  if (!out_.is_open()) {
    out_.open(path_);
    out_ << "tick,sim_time_s,period_us,jitter_us,compute_us,overruns,input_tick,inputs_missed,"
            "inputs_lost,inputs_stale,inputs_invalid,watchdog_active,watchdog_trips,publish_us\n";
  }
  char line[320];
  std::snprintf(
      line, sizeof line, "%llu,%.6f,%.2f,%.2f,%.2f,%llu,%llu,%llu,%llu,%llu,%llu,%d,%llu,%.2f\n",
      static_cast<unsigned long long>(t.header().tick()), t.header().sim_time_s(), t.period_us(),
      t.jitter_us(), t.compute_us(), static_cast<unsigned long long>(t.overruns()),
      static_cast<unsigned long long>(t.input_tick()),
      static_cast<unsigned long long>(t.inputs_missed()),
      static_cast<unsigned long long>(t.inputs_lost()),
      static_cast<unsigned long long>(t.inputs_stale()),
      static_cast<unsigned long long>(t.inputs_invalid()), t.watchdog_active() ? 1 : 0,
      static_cast<unsigned long long>(t.watchdog_trips()), t.publish_us());
  out_ << line;
}

void DriveLog::write(double t, const msg::ControllerStatus& s) {
  if (!file_.is_open()) {
    if (joints_.empty())
      for (std::size_t j = 0; j < 6; ++j)
        if (s.drive_state()[j] != 0) joints_.push_back(j);
    if (joints_.empty()) return;
    file_.open(path_);
    file_ << "time_s";
    for (const std::size_t j : joints_)
      file_ << ',' << ctl::kJointNames[j] << "_drive," << ctl::kJointNames[j] << "_fault,"
            << ctl::kJointNames[j] << "_torque_command_nm," << ctl::kJointNames[j]
            << "_torque_measured_nm";
    file_ << '\n';
  }
  file_ << t;
  for (const std::size_t j : joints_) {
    const int st = s.drive_state()[j];
    const char* state =
        st >= 1 && st <= 7 ? exo::hil::to_string(static_cast<exo::hil::AxisState>(st - 1)) : "sim";
    file_ << ',' << state << ','
          << exo::hil::to_string(static_cast<exo::hil::AxisFault>(s.drive_fault()[j])) << ','
          << s.drive_torque_command_nm()[j] << ',' << s.drive_torque_measured_nm()[j];
  }
  file_ << '\n';
  if (++rows_ % 1000 == 0) file_.flush();
}

RunLog::RunLog(const char* who, const Scenario& sc, const std::filesystem::path& out, bool realtime)
    : who_(who),
      controlled_(sc.mode != ExoMode::kNone),
      realtime_(realtime),
      recorder_(sc, out,
                controlled_ ? std::optional(controller_config_for(sc).com_model) : std::nullopt),
      sim_timing_(out / "timing_sim.csv"),
      ctl_timing_(out / "timing_controller.csv"),
      drives_(out / "drives.csv") {}

void RunLog::sim_timing(const msg::LoopTiming& m) {
  if (!realtime_ && m.period_us() > 0.0) {
    realtime_ = true;
    std::fprintf(stderr, "%s: the simulator runs in real time: pairing as --realtime\n", who_);
  }
  sim_timing_.write(m);
}

void RunLog::poses(const msg::BodyPoses& m) {
  if (!from_msg(m, poses_)) {
    if (poses_invalid_++ == 0)
      std::fprintf(stderr, "%s: a sim/poses sample of tick %llu is malformed: dropped\n", who_,
                   static_cast<unsigned long long>(m.header().tick()));
    return;
  }
  try {
    recorder_.poses(poses_);
  } catch (const std::runtime_error& e) {
    // not the bodies of this scenario (a simulator of another one): dropped, the run goes on
    if (poses_invalid_++ == 0) std::fprintf(stderr, "%s: sim/poses: %s: dropped\n", who_, e.what());
  }
}

void RunLog::pair(bool flush) {
  // exo_record gets the statuses in batches of 25 ticks like the truth (exo/status_log), each up
  // to a batch behind: a status is overdue after two batches and the controller's 20 ticks of lag
  // (exo_monitor --csv gets them per tick: for it the wider window only delays the pairing)
  constexpr std::uint64_t kRealtimeLagTicks = 2 * msg::LOG_BATCH_TICKS + 20;
  while (!truths_.empty()) {
    const msg::SimTruth& tm = truths_.front();
    const std::uint64_t k = tm.header().tick();
    if (controlled_) {
      while (!statuses_.empty() && statuses_.front().header().tick() < k) {
        last_status_ = statuses_.front();
        statuses_.pop_front();
      }
      const bool exact = !statuses_.empty() && statuses_.front().header().tick() == k;
      const bool overdue =
          flush || (realtime_ && truths_.back().header().tick() - k > kRealtimeLagTicks);
      if (!exact && !overdue) return;
      if (exact) {
        last_status_ = statuses_.front();
        statuses_.pop_front();
      } else {
        ++without_status_;
      }
      status_ = ctl::ControllerStatus{};
      if (last_status_) exo::dds::from_msg(*last_status_, status_);
    }
    from_msg(tm, truth_, applied_);
    recorder_.record(truth_, applied_, controlled_ ? &status_ : nullptr);
    if (controlled_ && last_status_) drives_.write(tm.header().sim_time_s(), *last_status_);
    ++recorded_;
    truths_.pop_front();
  }
}

RunOutcome RunLog::finish(double wall_s) {
  pair(true);
  return recorder_.finish(wall_s);
}

}  // namespace exo::apps
