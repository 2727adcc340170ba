# A small human_quiet.yaml for the tests: two stances, 8 s each, the shipped ankles.
name: ci_human_quiet
base: ../scenarios/quiet_standing_60s_human.yaml
keep_logs: true
fixed: {duration_s: 8.0}
cases:
  side_by_side: {stance.kind: side_by_side, stance.width_m: 0.18}
  tandem: {stance.kind: tandem, stance.length_m: 0.26}
parameters:
  human.ankle_stiffness_mgh: [2.54]
