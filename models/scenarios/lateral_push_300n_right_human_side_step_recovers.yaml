# A 300 N push to the right on the human alone: a side step, and it stands.
name: lateral_push_300n_right_human_side_step_recovers
description: "A 300 N, 0.1 s push to the right (19 N s) on the human alone: beyond the lateral ankle and load/unload strategy, the virtual human steps its right foot out to the right and stands in the wide stance after it."
duration_s: 8.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10}
exo: {mode: none, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 300, direction_deg: -90, profile: half_sine}
criteria: {fell: false, min_steps: 1}
