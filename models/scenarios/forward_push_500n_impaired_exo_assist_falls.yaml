# The user and push of forward_push_500n_impaired_exo_zero_torque_falls with assistance: it falls too.
name: forward_push_500n_impaired_exo_assist_falls
description: "The mildly impaired user (strength 0.8, slow to step: 0.25 s reaction, 0.5 s swing) of forward_push_500n_impaired_exo_zero_torque_falls with assistance: the controller detects the balance loss and leads a step; the push (32 N s) is beyond what this user recovers from with or without assistance, and it falls about as soon as in zero-torque (docs/human_model.md, the capture maps)."
duration_s: 10.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 0.8, reflex_delay_s: 0.04, cns_delay_s: 0.10, step_reaction_delay_s: 0.25, swing_duration_s: 0.5}
exo: {mode: assist, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 500, direction_deg: 0, profile: half_sine}
criteria: {fell: true, min_steps: 1, min_controller_steps: 1}
