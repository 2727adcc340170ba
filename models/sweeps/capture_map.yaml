# The capturability maps of issues 7 and 19: per push direction (every 45 degrees), the largest
# 0.1 s half-sine push impulse recovered from (standing 5 s after the push), for the human alone,
# zero-torque and assist, for the default user and two weaker ones (strength 0.8 and 0.6); 6
# bisection steps in [0, 80] N s (1.25 N s resolution): 3 x 3 x 8 x 7 = 504 runs.
#   build/release/bin/exo_scenario capture models/sweeps/capture_map.yaml --out reports/capture -j 2
#   /usr/bin/python3 scripts/plot_capture.py reports/capture
name: capture_map
base: ../scenarios/forward_push_200n_exo_assist.yaml
fixed: {duration_s: 8.0}
directions_deg: [0, 45, 90, 135, 180, 225, 270, 315]
impulse_ns: [0, 80]
iterations: 6
conditions: [none, zero_torque, assist]
users:
  default: {}
  impaired_0.8: {human.strength_scale: 0.8}
  impaired_0.6: {human.strength_scale: 0.6}
