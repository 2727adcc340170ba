# Impaired user wearing the exo in zero-torque (compare forward_push_400n_impaired_exo_assist_falls and
# forward_push_350n_impaired_human_falls).
name: forward_push_400n_impaired_exo_zero_torque_falls
description: "The impaired user of forward_push_350n_impaired_human_falls (strength 0.6, 250 ms step reaction, 0.5 s swing) wearing the exo in zero-torque: the exo's 20 kg let it absorb 350 N without a step, but 400 N (0.1 s half-sine) makes it step late (0.59 s after the push), step again, and fall."
duration_s: 7.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 0.6, reflex_delay_s: 0.04, cns_delay_s: 0.10, step_reaction_delay_s: 0.25, swing_duration_s: 0.5}
exo: {mode: zero_torque, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 400, direction_deg: 0, profile: half_sine}
criteria: {fell: true, min_steps: 1}
