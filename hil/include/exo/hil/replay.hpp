// hil/include/exo/hil/replay.hpp: a recorded candump log played back into the CANopen master as
// the drive side of the conversation (a named test tool). The drives' frames (EMCY, TPDOs, SDO
// answers, heartbeats: by their COB-ID) go to the master in the log's order; each waits until
// the master has sent what came before it in the log (its NMT commands and SDO requests, matched
// byte for byte, and its RPDOs by their controlword), and the log's SYNCs pace the cycle, one
// per cycle. A master that asks for
// something else than the recorded one is a divergence, reported with both frames; so a log
// recorded on a real bench (candump -l can0) keeps testing the master against that drive's
// answers. See docs/bench_hil.md, "First time on a real bench".
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "exo/hil/candump.hpp"

namespace exo::hil {

/// Reads a candump log file; CanBusError naming the file and the line that is not candump.
[[nodiscard]] std::vector<CandumpLine> read_candump(const std::string& path);

/// True for what a CANopen master sends (NMT, SYNC, RPDOs, SDO requests, its own heartbeat);
/// false for what drives send.
[[nodiscard]] bool sent_by_master(const can_frame& f, std::uint8_t master_node) noexcept;

class CandumpReplay {
 public:
  CandumpReplay(std::vector<CandumpLine> log, std::uint8_t master_node);
  /// One cycle, after the master's transmit(): takes what the master sent from `tap` (an endpoint
  /// that hears the master), matches it against the log, and sends the drives' frames that are
  /// due through `drive_side`, for the master's next receive().
  void step(CanBus& tap, CanBus& drive_side);
  [[nodiscard]] bool done() const noexcept { return cursor_ >= log_.size(); }
  [[nodiscard]] bool diverged() const noexcept { return !divergence_.empty(); }
  /// "line 123: the log has 601#2F60600A00000000, the master sent 601#4041600000000000"
  [[nodiscard]] const std::string& divergence() const noexcept { return divergence_; }
  [[nodiscard]] std::size_t drive_frames_sent() const noexcept { return drive_frames_; }
  [[nodiscard]] std::size_t requests_matched() const noexcept { return matched_; }
  [[nodiscard]] std::size_t line() const noexcept { return cursor_; }

 private:
  std::vector<CandumpLine> log_;
  std::uint8_t master_node_;
  std::size_t cursor_ = 0;
  std::vector<can_frame> pending_;       ///< the master's NMT and SDO frames not matched yet
  std::vector<can_frame> pending_rpdo_;  ///< its RPDOs not matched yet (by the controlword)
  std::string divergence_;
  std::size_t drive_frames_ = 0;
  std::size_t matched_ = 0;
};

}  // namespace exo::hil
