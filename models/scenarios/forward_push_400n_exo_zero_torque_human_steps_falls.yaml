# A 400 N forward push wearing the exo in zero-torque: the human steps and falls at seed 1, as its assist twin
# does; over 200 seeds most recover in both modes.
name: forward_push_400n_exo_zero_torque_human_steps_falls
description: "A 400 N, 0.1 s forward push (25 N s) wearing the exo in zero-torque: the virtual human steps and falls (seed 1, 6.92 s); the controller detects the balance loss and plans a step it does not drive. Seed 1 is one of the draws of the sway that fall: over 200 seeds 181 recover in zero torque and 184 in assist (2026-12-25, with the exo's end stops; docs/benchmarks.md, \"The exo's end stops\"). It recovered until the feet got static friction (docs/human_model.md, \"Static friction\"). Its assist twin falls too."
duration_s: 10.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10, stepping: true}
exo: {mode: zero_torque, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 400, direction_deg: 0, profile: half_sine}
criteria: {fell: true, min_steps: 1, min_controller_steps: 1}
