# A 150 N forward push in a staggered stance: the ankle and load/unload mechanisms absorb it.
name: staggered_stance_forward_push_150n_human_absorbs
description: "A 150 N, 0.1 s forward push on the human standing staggered (left foot 0.30 m ahead, 0.15 m apart): the balance layer moves the CoP along and across the foot line and the person stands without a step."
duration_s: 7.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10}
exo: {mode: none, preset: w3}
stance: {kind: staggered, length_m: 0.30, width_m: 0.15, lead: left}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 150, direction_deg: 0, profile: half_sine}
criteria: {fell: false, max_steps: 0}
