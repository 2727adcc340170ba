# Issue 20, item 6: the capture maps of capture_map.yaml in assist with the paper's controller as
# published (controller.yaml preset `paper`), to set beside the default's: per push direction
# (every 45 degrees) the largest 0.1 s half-sine impulse recovered from, for the default user and
# the two weaker ones; 3 x 1 x 8 x 7 = 168 runs.
#   build/release/bin/exo_scenario capture models/sweeps/capture_map_paper.yaml --out reports/capture_paper -j 2
name: capture_map_paper
base: ../scenarios/forward_push_200n_exo_assist.yaml
fixed: {duration_s: 8.0, exo.controller: paper}
directions_deg: [0, 45, 90, 135, 180, 225, 270, 315]
impulse_ns: [0, 80]
iterations: 6
conditions: [assist]
users:
  default: {}
  impaired_0.8: {human.strength_scale: 0.8}
  impaired_0.6: {human.strength_scale: 0.6}
