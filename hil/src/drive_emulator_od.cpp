// hil/src/drive_emulator_od.cpp: the emulated drive's object dictionary (drive_emulator.hpp):
// the objects of its profile, lenient or strict, and the strict PDO rules its entries check.
#include <algorithm>
#include <cmath>

#include "exo/hil/drive_emulator.hpp"

namespace exo::hil {

namespace co = canopen;
using canopen::NmtState;

namespace {
constexpr std::uint32_t kNoRtr = 0x40000000;  ///< bit 30 of a TPDO's COB-ID
}  // namespace

void DriveEmulator::build_od() {
  od_ = ObjectDictionary{};
  const std::uint8_t n = p_.node;
  const bool strict = this->strict();
  const DriveProfile& prof = drive_profile(p_.profile);
  const auto ro = [&](std::uint16_t i, std::uint8_t s, const char* name, std::uint8_t size,
                      std::uint32_t v) -> OdEntry& {
    return od_.add({i, s, name, size, true, false, v, {}, {}, {}});
  };
  const auto rw = [&](std::uint16_t i, std::uint8_t s, const char* name, std::uint8_t size,
                      std::uint32_t v) -> OdEntry& {
    return od_.add({i, s, name, size, true, true, v, {}, {}, {}});
  };
  ro(co::kDeviceType, 0, "device type", 4, co::kDeviceTypeCia402);
  ro(co::kErrorRegister, 0, "error register", 1, 0);
  rw(co::kCyclePeriod, 0, "communication cycle period (us)", 4, strict ? 0 : 1000).check =
      [strict](std::uint32_t v) {
        return ((strict && v == 0) || (v >= 100 && v <= 100000)) ? 0u : co::kAbortValueRange;
      };
  std::string name = "exohil exo_drive_emu (CiA 402 test drive)";
  if (strict)
    name = std::string("exo_drive_emu, strict ") + prof.name + " emulation (" + prof.family + ")";
  od_.add({co::kDeviceName, 0, "manufacturer device name", 0, true, false, 0, name, {}, {}});
  // identity: the profile's vendor (none for generic402: the emulator is no vendor's product)
  ro(0x1018, 0, "identity entries", 1, 4);
  ro(0x1018, 1, "vendor id", 4, strict ? prof.vendor_id : 0);
  ro(0x1018, 2, "product code", 4, 0x00000402);
  ro(0x1018, 3, "revision", 4, 0x00010000);
  ro(0x1018, 4, "serial number", 4, n);
  ro(co::kConsumerHeartbeat, 0, "consumer heartbeat entries", 1, 1);
  rw(co::kConsumerHeartbeat, 1, "consumer heartbeat time", 4, 0).on_write = [this](OdEntry&) {
    master_watched_ = false;  // watching starts with the first heartbeat after the change
  };
  rw(co::kProducerHeartbeat, 0, "producer heartbeat time (ms)", 2, 0);
  // PDOs: lenient, RPDO1 and TPDO1-2 as exohil first used them; strict, four of each, enabled
  // from the factory, event-driven
  const int npdo = strict ? 4 : 1;
  const std::array<std::uint32_t, 4> rdefault{co::mapping(co::kTargetTorque, 0, 16), 0, 0, 0};
  for (int k = 0; k < npdo; ++k) {
    const auto comm = static_cast<std::uint16_t>(co::kRpdoComm + k);
    const auto map = static_cast<std::uint16_t>(co::kRpdoMap + k);
    ro(comm, 0, "RPDO comm entries", 1, 2);
    rw(comm, 1, "RPDO COB-ID", 4, co::kRpdo1 + 0x100u * static_cast<unsigned>(k) + n).check =
        [this, k](std::uint32_t v) { return pdo_cob_check(k, false, v); };
    rw(comm, 2, "RPDO transmission type", 1, strict ? 255 : 1).check = [this, k](std::uint32_t v) {
      return pdo_map_check(k, false, 0xFF, v);
    };
    rw(map, 0, "RPDO mapped objects", 1, k == 0 ? 2 : 1);
    rw(map, 1, "RPDO mapping 1", 4, co::mapping(co::kControlword, 0, 16));
    rw(map, 2, "RPDO mapping 2", 4, rdefault[static_cast<std::size_t>(k)]);
    for (std::uint8_t s = 3; s <= 4; ++s) rw(map, s, "RPDO mapping", 4, 0);
  }
  const std::array<std::uint16_t, 4> tdefault{co::kTorqueActual, co::kPositionActual,
                                              co::kVelocityActual, co::kModesDisplay};
  for (int k = 0; k < (strict ? 4 : 2); ++k) {
    const auto comm = static_cast<std::uint16_t>(co::kTpdoComm + k);
    const auto map = static_cast<std::uint16_t>(co::kTpdoMap + k);
    const std::uint32_t id = co::kTpdo1 + 0x100u * static_cast<unsigned>(k) + n;
    ro(comm, 0, "TPDO comm entries", 1, strict ? 5 : 2);
    rw(comm, 1, "TPDO COB-ID", 4, strict ? (kNoRtr | id) : (k == 0 ? id : (co::kCobIdInvalid | id)))
        .check = [this, k](std::uint32_t v) { return pdo_cob_check(k, true, v); };
    rw(comm, 2, "TPDO transmission type", 1, strict ? 255 : 1).check = [this, k](std::uint32_t v) {
      return pdo_map_check(k, true, 0xFF, v);
    };
    if (strict) rw(comm, 5, "TPDO event timer (ms)", 2, 10);
    const std::uint16_t second = tdefault[static_cast<std::size_t>(k)];
    const std::uint8_t bits = second == co::kPositionActual || second == co::kVelocityActual ? 32
                              : second == co::kModesDisplay                                  ? 8
                                                                                             : 16;
    const bool mapped = strict || k == 0;
    rw(map, 0, "TPDO mapped objects", 1, mapped ? 2 : 0);
    rw(map, 1, "TPDO mapping 1", 4, mapped ? co::mapping(co::kStatusword, 0, 16) : 0);
    rw(map, 2, "TPDO mapping 2", 4, mapped ? co::mapping(second, 0, bits) : 0);
    rw(map, 3, "TPDO mapping 3", 4, 0);
    rw(map, 4, "TPDO mapping 4", 4, 0);
  }
  // the mapping: strict rules per entry; a list longer than a frame is refused when its count is
  // written
  for (int t = 0; t < 2; ++t) {
    const bool tpdo = t == 1;
    for (int k = 0; k < (tpdo ? (strict ? 4 : 2) : npdo); ++k) {
      const auto map = static_cast<std::uint16_t>((tpdo ? co::kTpdoMap : co::kRpdoMap) + k);
      for (std::uint8_t s = 1; s <= 4; ++s)
        od_.find(map, s)->check = [this, k, tpdo, s](std::uint32_t v) {
          return pdo_map_check(k, tpdo, s, v);
        };
      od_.find(map, 0)->check = [this, map, k, tpdo](std::uint32_t count) -> std::uint32_t {
        if (const std::uint32_t code = pdo_map_check(k, tpdo, 0, count)) return code;
        if (count > 4) return co::kAbortValueRange;
        int total = 0;
        for (std::uint32_t s = 1; s <= count; ++s) {
          const std::uint32_t m = od_.get(map, static_cast<std::uint8_t>(s));
          const OdEntry* e =
              od_.find(static_cast<std::uint16_t>(m >> 16), static_cast<std::uint8_t>(m >> 8));
          if (!e || e->size == 0 || e->size * 8 != static_cast<int>(m & 0xFF)) return 0x06040041;
          total += static_cast<int>(m & 0xFF);
        }
        return total <= 64 ? 0u : 0x06040042u;
      };
    }
  }
  // vendor objects: lenient, exohil's joint name; an EPOS4's 0x2001 is its CAN bit rate (u16)
  if (!strict) od_.add({co::kJointName, 0, "joint name", 0, true, true, 0, p_.joint, {}, {}});
  const double kt = p_.torque_constant_nm_per_a;
  const auto nominal_ma = static_cast<std::uint32_t>(std::lround(p_.rated_torque_nm / kt * 1000.0));
  const auto kt_unm = static_cast<std::uint32_t>(std::lround(kt * 1e6));
  if (strict && p_.profile == DriveProfileId::kEpos4) {
    rw(co::kJointName, 0, "CAN bit rate", 2, 0);
    ro(0x3001, 0, "motor data entries", 1, 5);
    ro(0x3001, 1, "nominal current (mA)", 4, nominal_ma);
    rw(0x3001, 2, "output current limit (mA)", 4, 2 * nominal_ma);
    ro(0x3001, 5, "torque constant (uNm/A)", 4, kt_unm);
  }
  if (strict && p_.profile == DriveProfileId::kElmo) {
    rw(0x60C2, 0, "interpolation time period entries", 1, 2).writable = false;
    rw(0x60C2, 1, "interpolation time period value", 1, 1);
    rw(0x60C2, 2, "interpolation time index", 1, 0xFD);
  }
  ro(0x603F, 0, "error code", 2, 0);
  const auto option = [&](std::uint16_t i, const char* what, std::int16_t def, int lo, int hi) {
    rw(i, 0, what, 2, static_cast<std::uint16_t>(def)).check = [lo, hi](std::uint32_t v) {
      const auto x = static_cast<std::int16_t>(v);
      return x >= lo && x <= hi ? 0u : co::kAbortValueRange;
    };
  };
  option(co::kAbortConnection, "abort connection option code",
         strict && p_.profile == DriveProfileId::kEpos4 ? 3 : 1, 0, 3);
  if (strict) {
    option(0x605A, "quick stop option code", 6, 0, 8);
    option(0x605B, "shutdown option code", 0, 0, 1);
    option(0x605E, "fault reaction option code", 0, 0, 2);
    ro(0x6502, 0, "supported drive modes", 4,
       0x0001u | 0x0080u | 0x0100u | (faults_.no_cst ? 0u : 0x0200u));  // pp, csp, csv, cst
  }
  rw(co::kControlword, 0, "controlword", 2, 0).on_write = [this](OdEntry& e) {
    apply_controlword(static_cast<std::uint16_t>(e.value));
  };
  ro(co::kStatusword, 0, "statusword", 2, 0);
  rw(co::kModesOfOperation, 0, "modes of operation", 1, 0).check = [this](std::uint32_t v) {
    const bool cst = v == static_cast<std::uint32_t>(co::kCyclicSynchronousTorque);
    return cst && !faults_.no_cst ? 0u : co::kAbortValueRange;
  };
  od_.find(co::kModesOfOperation, 0)->on_write = [this](OdEntry& e) {
    if (p_.lenient) {
      od_.set(co::kModesDisplay, 0, e.value);
      return;
    }
    mode_pending_ = true;  // the drive takes its time
    mode_at_ = last_now_ + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double>(p_.mode_delay_s));
  };
  ro(co::kModesDisplay, 0, "modes of operation display", 1, 0);
  ro(co::kPositionActual, 0, "position actual value", 4,
     static_cast<std::uint32_t>(offset_counts_));
  ro(co::kVelocityActual, 0, "velocity actual value", 4, 0);
  rw(co::kTargetTorque, 0, "target torque", 2, 0);
  if (!strict || drive_profile(p_.profile).has_max_torque)
    rw(co::kMaxTorque, 0, "max torque", 2, 1000);
  // 0x6076: the joint map's (generic, Copley), computed from the motor data (EPOS4), or 0 until
  // written (Elmo)
  std::uint32_t rated = static_cast<std::uint32_t>(std::lround(p_.rated_torque_nm * 1000.0));
  if (strict && p_.profile == DriveProfileId::kEpos4)
    rated = static_cast<std::uint32_t>(std::lround(nominal_ma * static_cast<double>(kt_unm) / 1e6));
  if (strict && p_.profile == DriveProfileId::kElmo) {
    rw(co::kRatedTorque, 0, "motor rated torque (mNm)", 4, 0);
  } else {
    ro(co::kRatedTorque, 0, "motor rated torque (mNm)", 4, rated);
  }
  ro(co::kTorqueActual, 0, "torque actual value", 2, 0);
}

std::uint32_t DriveEmulator::pdo_cob_check(int k, bool tpdo, std::uint32_t v) const {
  if (!strict()) return 0;
  if (nmt_ == NmtState::kOperational) return co::kAbortDeviceState;
  const auto comm = static_cast<std::uint16_t>((tpdo ? co::kTpdoComm : co::kRpdoComm) + k);
  const std::uint32_t now = od_.get(comm, 1);
  const bool valid_now = !(now & co::kCobIdInvalid), valid_new = !(v & co::kCobIdInvalid);
  // CiA 301: the COB-ID changes only while the PDO is invalid; a TPDO without RTR keeps bit 30
  if (valid_now && valid_new && (v & 0x7FF) != (now & 0x7FF)) return co::kAbortValueRange;
  if (tpdo && valid_new && !(v & kNoRtr)) return co::kAbortValueRange;
  return 0;
}

std::uint32_t DriveEmulator::pdo_map_check(int k, bool tpdo, std::uint8_t sub,
                                           std::uint32_t /*v*/) const {
  if (!strict()) return 0;
  if (nmt_ == NmtState::kOperational) return co::kAbortDeviceState;
  if (sub == 0xFF) return 0;  // the transmission type: any time outside operational
  const auto comm = static_cast<std::uint16_t>((tpdo ? co::kTpdoComm : co::kRpdoComm) + k);
  const auto map = static_cast<std::uint16_t>((tpdo ? co::kTpdoMap : co::kRpdoMap) + k);
  // the mapping procedure: PDO invalid first, then sub 0 = 0, the entries, the count
  const bool invalid = (od_.get(comm, 1) & co::kCobIdInvalid) != 0;
  const bool cleared = od_.get(map, 0) == 0;
  if (!invalid || (sub != 0 && !cleared))
    return p_.profile == DriveProfileId::kCopley ? 0x06010000u : co::kAbortValueRange;
  return 0;
}

}  // namespace exo::hil
