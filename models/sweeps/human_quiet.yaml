# Yardsticks Y1 and Y2 of the virtual human (scripts/reproduce.sh human): 60 s of quiet standing in
# the six stances of HUMAN_MODEL.md (side by side, staggered 0.30 x 0.15, 0.45 x 0.20 and
# 0.60 x 0.25 m, tandem, 45 degrees), with the shipped ankles (2.54 m g h together in plantar/
# dorsiflexion: 700 N m/rad each) and with ankles of 0.9 m g h (Loram & Lakie 2002's 91 %). The CSV logs are kept:
# the CoP of each foot makes Winter's split of the sway into the ankle and load/unload mechanisms.
name: human_quiet
base: ../scenarios/quiet_standing_60s_human.yaml
keep_logs: true
fixed: {duration_s: 60.0}
cases:
  side_by_side: {stance.kind: side_by_side, stance.width_m: 0.18}
  staggered_30x15: {stance.kind: staggered, stance.length_m: 0.30, stance.width_m: 0.15}
  staggered_45x20: {stance.kind: staggered, stance.length_m: 0.45, stance.width_m: 0.20}
  staggered_60x25: {stance.kind: staggered, stance.length_m: 0.60, stance.width_m: 0.25}
  tandem: {stance.kind: tandem, stance.length_m: 0.26}
  angled_45: {stance.kind: staggered, stance.length_m: 0.2121, stance.width_m: 0.2121}
parameters:
  human.ankle_stiffness_mgh: [2.54, 0.9]
