# A 500 N forward push wearing the exo in zero-torque: the human steps three times by itself and stands (seed 1).
name: forward_push_500n_exo_zero_torque_human_steps_recovers
description: "A 500 N, 0.1 s forward push (32 N s) wearing the exo in zero-torque: the virtual human steps three times by itself and stands again (seed 1); the controller detects the balance loss and plans steps it does not drive. The push is near the capture threshold in zero torque (the grids of docs/human_model.md: a window of falls at 425-450 N, stands at 475-575 N for the 1.75 m subject)."
duration_s: 10.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10, stepping: true}
exo: {mode: zero_torque, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 500, direction_deg: 0, profile: half_sine}
criteria: {fell: false, min_steps: 1, min_controller_steps: 1}
