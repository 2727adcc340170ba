# A 200 N push forward-left wearing the exo in assist mode: the controller plans a step and drives the swing leg.
name: diagonal_push_200n_exo_assist
description: "A 200 N push forward-left wearing the exo in assist mode: the controller plans a step and drives the swing leg."
duration_s: 7.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10}
exo: {mode: assist, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 200, direction_deg: 45, profile: half_sine}
criteria: {fell: false, min_controller_steps: 1}
