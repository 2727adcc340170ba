# A mildly impaired user wearing the exo in zero-torque: compare
# forward_push_500n_impaired_exo_assist_falls (the same push with assistance) and
# forward_push_350n_impaired_mild_human_falls (the same user alone).
name: forward_push_500n_impaired_exo_zero_torque_falls
description: "A mildly impaired user (strength 0.8, 250 ms step reaction, 0.5 s swing) wearing the exo in zero-torque: after a 500 N, 0.1 s forward push it lifts its own step 0.55 s after the push starts, lands it 0.27 m ahead and falls."
duration_s: 7.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 0.8, reflex_delay_s: 0.04, cns_delay_s: 0.10, step_reaction_delay_s: 0.25, swing_duration_s: 0.5}
exo: {mode: zero_torque, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 500, direction_deg: 0, profile: half_sine}
criteria: {fell: true, min_steps: 1}
