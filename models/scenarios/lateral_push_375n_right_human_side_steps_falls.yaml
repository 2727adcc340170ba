# A 375 N push to the right on the human alone: side steps that do not catch it.
name: lateral_push_375n_right_human_side_steps_falls
description: "A 375 N, 0.1 s push to the right (24 N s) on the human alone: the virtual human side-steps to the right, but the push is beyond its lateral capture threshold and it falls."
duration_s: 8.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10}
exo: {mode: none, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 375, direction_deg: -90, profile: half_sine}
criteria: {fell: true, min_steps: 1}
