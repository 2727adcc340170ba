# A 400 N, 0.1 s forward push (25 N s) on the human alone: beyond the ankle strategy; with the stepping reflex switched off (stepping: false) the virtual human falls.
name: forward_push_400n_human_no_stepping_falls
description: "A 400 N, 0.1 s forward push (25 N s) on the human alone: beyond the ankle strategy; with the stepping reflex switched off (stepping: false) the virtual human falls."
duration_s: 7.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10, stepping: false}
exo: {mode: none, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 400, direction_deg: 0, profile: half_sine}
criteria: {fell: true}
