# Impaired user wearing the exo in assist mode (compare forward_push_400n_impaired_exo_zero_torque_falls):
# the assisted step starts earlier and is longer, and the user falls sooner.
name: forward_push_400n_impaired_exo_assist_falls
description: "The impaired user of forward_push_400n_impaired_exo_zero_torque_falls with assistance: the controller detects the balance loss 50 ms after the push starts and leads a step with the left leg that the user lifts 0.33 s after the push (0.59 s in zero-torque) and lands 0.63 m ahead; the user falls 1.0 s after the push, 0.7 s sooner than in zero-torque."
duration_s: 7.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 0.6, reflex_delay_s: 0.04, cns_delay_s: 0.10, step_reaction_delay_s: 0.25, swing_duration_s: 0.5}
exo: {mode: assist, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 400, direction_deg: 0, profile: half_sine}
criteria: {fell: true, min_steps: 1, min_controller_steps: 1}
