# A 300 N forward push on the human alone, beyond the ankle strategy: one recovery step, and it stands.
name: forward_push_300n_human_steps_recovers
description: "A 300 N, 0.1 s forward push (19 N s) on the human alone: beyond the ankle strategy, the virtual human steps forward once and stands in the staggered stance after its step (HUMAN_MODEL.md version 2)."
duration_s: 8.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10}
exo: {mode: none, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 300, direction_deg: 0, profile: half_sine}
criteria: {fell: false, min_steps: 1}
