// hil/include/exo/hil/drive_profile.hpp: what a family of CiA 402 drives needs from the master
// that the standard leaves open: which optional objects it has, the units of its velocity, how
// its rated torque (0x6076) is known, the option codes that decide what it does on a quick stop,
// a shutdown, a fault and a lost master, and how long its boot, enable and mode change may take.
// Chosen per joint in the joint map (profile: epos4) and checked against the drive's identity
// (0x1018:01, the CiA vendor id). Facts from ../shared/DRIVES.md section 3; a value marked
// "confirm" there should be checked in the drive's EDS before its first run.
#pragma once
#include <array>
#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

namespace exo::hil {

enum class DriveProfileId : std::uint8_t { kGeneric402, kEpos4, kElmo, kCopley };

/// How 0x606C (velocity actual value) is scaled.
enum class VelocityUnit : std::uint8_t {
  kCountsPerS,       ///< position increments per second (CiA 402's default; Elmo)
  kRpm,              ///< motor revolutions per minute (EPOS4's default 0x60A9)
  kTenthCountsPerS,  ///< 0.1 increments per second (Copley)
};

/// How the drive's rated torque (0x6076, mNm, the unit of 0x6071/0x6072/0x6077) is known.
enum class RatedTorqueRule : std::uint8_t {
  kRead,   ///< read and checked against the joint map within the profile's tolerance
  kWrite,  ///< written from the joint map, then read back (Elmo: rw, 0 when fresh)
};

/// CiA 402 option codes the master writes at bring-up (int16 each).
struct OptionCodes {
  std::int16_t quick_stop = 2;        ///< 0x605A: 2 = quick-stop ramp, then switch on disabled
  std::int16_t shutdown = 0;          ///< 0x605B: 0 = disable the drive function (torque off)
  std::int16_t fault_reaction = 0;    ///< 0x605E: 0 = disable the drive, motor free
  std::int16_t abort_connection = 1;  ///< 0x6007: 1 = fault (then 0x605E) when the master is lost
};

struct DriveProfile {
  DriveProfileId id = DriveProfileId::kGeneric402;
  const char* name = "generic402";
  const char* family = "any CiA 402 drive";
  std::uint32_t vendor_id = 0;  ///< 0x1018:01 the drive must report; 0: any
  bool has_max_torque = true;   ///< 0x6072 (optional in CiA 402; an EPOS4 has none)
  /// a drive-specific current limit (index, sub; 0: none) written in mA instead of or beside
  /// 0x6072 (EPOS4 0x3001:02)
  std::uint16_t current_limit_index = 0;
  std::uint8_t current_limit_sub = 0;
  bool interpolation_period = false;  ///< writes 0x60C2 (Elmo's CST needs it)
  RatedTorqueRule rated_torque = RatedTorqueRule::kRead;
  double rated_torque_tolerance = 0.02;  ///< of the joint map's value
  VelocityUnit velocity_unit = VelocityUnit::kCountsPerS;
  OptionCodes options;
  bool options_optional = true;  ///< the option-code objects may be missing (logged, not fatal)
  std::chrono::milliseconds boot_timeout{2000};    ///< NMT reset communication -> boot-up
  std::chrono::milliseconds enable_timeout{1000};  ///< NMT start -> operation enabled
  std::chrono::milliseconds mode_timeout{500};     ///< 0x6060 written -> 0x6061 shows it
};

[[nodiscard]] const DriveProfile& drive_profile(DriveProfileId id) noexcept;
/// The profile of this name (generic402, epos4, elmo, copley), or nullptr.
[[nodiscard]] const DriveProfile* find_drive_profile(std::string_view name) noexcept;
/// "generic402, epos4, elmo, copley"
[[nodiscard]] std::string drive_profile_names();

/// The unit's name in a joint map (counts_per_s, rpm, 0.1_counts_per_s), and back.
[[nodiscard]] const char* to_string(VelocityUnit u) noexcept;
[[nodiscard]] bool parse_velocity_unit(std::string_view name, VelocityUnit& out) noexcept;
/// Position increments per second of one unit of 0x606C.
[[nodiscard]] double counts_per_s_per_unit(VelocityUnit u, double counts_per_rev) noexcept;

}  // namespace exo::hil
