# A 300 N push to the right on the human alone: beyond the lateral ankle/hip strategy, the virtual human steps sideways.
name: lateral_push_300n_right_human_crossover_step
description: "A 300 N, 0.1 s push to the right on the human alone: the DCM passes the loaded right foot, so the left leg crosses over in front of it to the right and the human recovers. (The mirror push to the left gives the mirror step but falls: lateral recovery is fragile in this model, see the README.)"
duration_s: 7.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10}
exo: {mode: none, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 300, direction_deg: -90, profile: half_sine}
criteria: {fell: false, min_steps: 1}
