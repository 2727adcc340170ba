// hil/src/replay.cpp
#include "exo/hil/replay.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>

#include "exo/hil/canopen.hpp"

namespace exo::hil {

namespace co = canopen;

std::vector<CandumpLine> read_candump(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CanBusError(path + ": cannot open the candump log");
  std::vector<CandumpLine> out;
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    auto l = parse_candump(line);
    if (!l) {
      std::string what = path;
      what += ':';
      what += std::to_string(n);
      what += ": not a candump log line (\"(sec.usec) iface ID#DATA\"): ";
      what += line;
      throw CanBusError(what);
    }
    out.push_back(std::move(*l));
  }
  return out;
}

bool sent_by_master(const can_frame& f, std::uint8_t master_node) noexcept {
  if (f.can_id & (CAN_ERR_FLAG | CAN_EFF_FLAG)) return false;
  const canid_t id = f.can_id & CAN_SFF_MASK;
  const canid_t fn = co::function(id);
  if (id == co::kNmt || id == co::kSync) return true;
  if (fn == co::kHeartbeat) return co::node_of(id) == master_node;
  // RPDOs 1-4 (0x200, 0x300, 0x400, 0x500) and SDO requests (0x600)
  return fn == 0x200 || fn == 0x300 || fn == 0x400 || fn == 0x500 || fn == co::kSdoRx;
}

namespace {
bool conversational(const can_frame& f) {
  const canid_t id = f.can_id & CAN_SFF_MASK;
  return id == co::kNmt || co::function(id) == co::kSdoRx;
}
/// an RPDO (0x200-0x5FF): matched by its COB-ID and its first two bytes (the controlword, as the
/// master maps it); the target torque is the controller's, not the bring-up's
bool rpdo(const can_frame& f) {
  const canid_t fn = co::function(f.can_id & CAN_SFF_MASK);
  return fn == 0x200 || fn == 0x300 || fn == 0x400 || fn == 0x500;
}
bool same_controlword(const can_frame& a, const can_frame& b) {
  return a.can_id == b.can_id && a.can_dlc >= 2 && b.can_dlc >= 2 && a.data[0] == b.data[0] &&
         a.data[1] == b.data[1];
}
bool same(const can_frame& a, const can_frame& b) {
  return a.can_id == b.can_id && a.can_dlc == b.can_dlc &&
         std::memcmp(a.data, b.data, std::min<std::size_t>(a.can_dlc, 8)) == 0;
}
std::string text(const can_frame& f) { return format_candump(f, 0.0, "x").substr(13); }
}  // namespace

CandumpReplay::CandumpReplay(std::vector<CandumpLine> log, std::uint8_t master_node)
    : log_(std::move(log)), master_node_(master_node) {}

void CandumpReplay::step(CanBus& tap, CanBus& drive_side) {
  can_frame f{};
  while (tap.receive(f, std::chrono::microseconds(0))) {
    if (conversational(f)) pending_.push_back(f);
    if (rpdo(f)) pending_rpdo_.push_back(f);
  }
  if (diverged()) return;
  bool synced = false;
  while (cursor_ < log_.size()) {
    const can_frame& e = log_[cursor_].frame;
    if (!sent_by_master(e, master_node_)) {
      (void)drive_side.send(e);
      ++drive_frames_;
      ++cursor_;
      continue;
    }
    if ((e.can_id & CAN_SFF_MASK) == co::kSync) {
      if (synced) return;  // one SYNC per cycle: the next one is the next cycle's
      synced = true;
      ++cursor_;
      continue;
    }
    if (rpdo(e)) {
      if (pending_rpdo_.empty()) return;  // not sent yet this cycle
      if (!same_controlword(pending_rpdo_.front(), e)) {
        divergence_ = "line " + std::to_string(cursor_ + 1) + ": the log has the controlword " +
                      text(e) + ", the master sent " + text(pending_rpdo_.front());
        return;
      }
      pending_rpdo_.erase(pending_rpdo_.begin());
      ++cursor_;
      continue;
    }
    if (!conversational(e)) {  // the master's heartbeat: its own clock, not matched
      ++cursor_;
      continue;
    }
    if (pending_.empty()) return;  // the master has not asked yet
    if (!same(pending_.front(), e)) {
      divergence_ = "line " + std::to_string(cursor_ + 1) + ": the log has " + text(e) +
                    ", the master sent " + text(pending_.front());
      return;
    }
    pending_.erase(pending_.begin());
    ++matched_;
    ++cursor_;
  }
}

}  // namespace exo::hil
