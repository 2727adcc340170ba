# A 200 N forward push wearing the exo in zero-torque mode: the controller detects the balance loss and plans a recovery step without applying torque.
name: forward_push_200n_exo_zero_torque_detects
description: "A 200 N forward push wearing the exo in zero-torque mode: the controller detects the balance loss and plans a recovery step without applying torque."
duration_s: 7.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10}
exo: {mode: zero_torque, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 200, direction_deg: 0, profile: half_sine}
criteria: {fell: false, min_controller_steps: 1}
