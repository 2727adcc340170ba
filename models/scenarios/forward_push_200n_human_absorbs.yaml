# A 200 N, 0.1 s forward push on the human alone: still absorbed without a step.
name: forward_push_200n_human_absorbs
description: "A 200 N, 0.1 s forward push on the human alone: still absorbed without a step."
duration_s: 7.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10}
exo: {mode: none, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 200, direction_deg: 0, profile: half_sine}
criteria: {fell: false, max_steps: 0}
