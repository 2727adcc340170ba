# A 350 N forward push on the human alone, beyond the ankle strategy: the stepping reflex takes a recovery step.
name: forward_push_350n_human_steps
description: "A 350 N, 0.1 s forward push (22 N s) on the human alone: beyond the ankle strategy, so the virtual human steps forward and recovers."
duration_s: 7.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10, stepping: true}
exo: {mode: none, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 350, direction_deg: 0, profile: half_sine}
criteria: {fell: false, min_steps: 1}
