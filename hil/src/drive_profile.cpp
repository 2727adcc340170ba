// hil/src/drive_profile.cpp: the four profiles (../shared/DRIVES.md section 3).
#include "exo/hil/drive_profile.hpp"

namespace exo::hil {

namespace {

using std::chrono::milliseconds;

std::array<DriveProfile, 4> make_profiles() {
  std::array<DriveProfile, 4> p{};
  // generic402: only what CiA 301/402 make mandatory is relied on; optional objects are tried
  // and their absence is logged
  p[0].id = DriveProfileId::kGeneric402;
  p[0].name = "generic402";
  p[0].family = "any CiA 402 drive";
  // Maxon EPOS4: no 0x6072 (the current limit is 0x3001:02, mA); 0x6076 is computed from the
  // nominal current and the torque constant; 0x606C in rpm (0x60A9); the 0x6007 default 3 is a
  // quick-stop ramp, so 0x6007 and 0x605E are set explicitly
  p[1].id = DriveProfileId::kEpos4;
  p[1].name = "epos4";
  p[1].family = "Maxon EPOS4";
  p[1].vendor_id = 0x000000FB;
  p[1].has_max_torque = false;
  p[1].current_limit_index = 0x3001;
  p[1].current_limit_sub = 0x02;
  p[1].velocity_unit = VelocityUnit::kRpm;
  p[1].options_optional = false;
  p[1].boot_timeout = milliseconds(3000);
  // Elmo Gold: 0x6076 rw and 0 when fresh (written from the joint map); counts and counts/s;
  // CST needs 0x60C2; commutation search can make the enable take seconds
  p[2].id = DriveProfileId::kElmo;
  p[2].name = "elmo";
  p[2].family = "Elmo Gold (Twitter/Whistle, CAN)";
  p[2].vendor_id = 0x0000009A;
  p[2].interpolation_period = true;
  p[2].rated_torque = RatedTorqueRule::kWrite;
  p[2].options_optional = false;
  p[2].boot_timeout = milliseconds(5000);
  p[2].enable_timeout = milliseconds(3000);
  p[2].mode_timeout = milliseconds(1000);
  // Copley Accelnet/Xenus/Stepnet: 0x606C in 0.1 counts/s (CORC X2); strict about the mapping
  // procedure, which the master follows
  p[3].id = DriveProfileId::kCopley;
  p[3].name = "copley";
  p[3].family = "Copley Accelnet/Xenus/Stepnet (CAN)";
  p[3].vendor_id = 0x000000AB;
  p[3].velocity_unit = VelocityUnit::kTenthCountsPerS;
  p[3].boot_timeout = milliseconds(3000);
  p[3].enable_timeout = milliseconds(2000);
  return p;
}

const std::array<DriveProfile, 4>& profiles() noexcept {
  static const std::array<DriveProfile, 4> p = make_profiles();
  return p;
}

}  // namespace

const DriveProfile& drive_profile(DriveProfileId id) noexcept {
  return profiles()[static_cast<std::size_t>(id)];
}

const DriveProfile* find_drive_profile(std::string_view name) noexcept {
  for (const DriveProfile& p : profiles())
    if (name == p.name) return &p;
  return nullptr;
}

std::string drive_profile_names() {
  std::string s;
  for (const DriveProfile& p : profiles()) s += (s.empty() ? "" : ", ") + std::string(p.name);
  return s;
}

const char* to_string(VelocityUnit u) noexcept {
  switch (u) {
    case VelocityUnit::kCountsPerS:
      return "counts_per_s";
    case VelocityUnit::kRpm:
      return "rpm";
    case VelocityUnit::kTenthCountsPerS:
      return "0.1_counts_per_s";
  }
  return "?";
}

bool parse_velocity_unit(std::string_view name, VelocityUnit& out) noexcept {
  for (const VelocityUnit u :
       {VelocityUnit::kCountsPerS, VelocityUnit::kRpm, VelocityUnit::kTenthCountsPerS}) {
    if (name == to_string(u)) {
      out = u;
      return true;
    }
  }
  return false;
}

double counts_per_s_per_unit(VelocityUnit u, double counts_per_rev) noexcept {
  switch (u) {
    case VelocityUnit::kCountsPerS:
      return 1.0;
    case VelocityUnit::kRpm:
      return counts_per_rev / 60.0;
    case VelocityUnit::kTenthCountsPerS:
      return 0.1;
  }
  return 1.0;
}

}  // namespace exo::hil
