# A 375 N push to the right on the human alone: beyond the lateral ankle/hip strategy, the virtual human side-steps.
name: lateral_push_375n_right_human_side_step
description: "A 375 N, 0.1 s push to the right on the human alone: beyond the lateral ankle and hip strategy, the virtual human steps its right foot about 0.45 m out to the right; its balance after the side step is not yet good enough to stop the fall (see the README)."
duration_s: 7.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10}
exo: {mode: none, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 375, direction_deg: -90, profile: half_sine}
criteria: {min_steps: 1}
