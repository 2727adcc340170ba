# A 400 N forward push on the human alone: it steps, but beyond what its steps catch.
name: forward_push_400n_human_steps_falls
description: "A 400 N, 0.1 s forward push (25 N s) on the human alone: the virtual human steps, but the push is beyond its capture threshold (docs/human_model.md) and it falls."
duration_s: 8.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10}
exo: {mode: none, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 400, direction_deg: 0, profile: half_sine}
criteria: {fell: true, min_steps: 1}
