# A 500 N forward push wearing the exo in zero-torque: the human steps by itself, the controller detects and plans.
name: forward_push_500n_exo_zero_torque_human_steps
description: "A 500 N, 0.1 s forward push wearing the exo in zero-torque (the pair is 20 kg heavier than the human alone, so it takes more): the virtual human steps forward by itself and recovers; the controller detects the balance loss and plans a step it does not drive."
duration_s: 7.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10, stepping: true}
exo: {mode: zero_torque, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 500, direction_deg: 0, profile: half_sine}
criteria: {fell: false, min_steps: 1, min_controller_steps: 1}
