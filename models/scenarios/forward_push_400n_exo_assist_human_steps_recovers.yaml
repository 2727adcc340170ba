# A 400 N forward push wearing the exo in assist: the human steps and recovers; its zero-torque twin falls (seed 1).
name: forward_push_400n_exo_assist_human_steps_recovers
description: "A 400 N, 0.1 s forward push (25 N s) wearing the exo in assist: the controller detects the balance loss and assists the steps the virtual human takes, from their lift-off (step.start: lift_off); it steps and stands (seed 1), where its zero-torque twin falls; over 40 seeds 36 recover in assist and 37 in zero torque (2026-12-25), so the difference at seed 1 is a draw of the sway, not an effect. With the paper's controller (exo.controller: paper) it falls at 6.07 s (docs/human_model.md, \"The shipped scenarios\")."
duration_s: 10.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10, stepping: true}
exo: {mode: assist, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 400, direction_deg: 0, profile: half_sine}
criteria: {fell: false, min_steps: 1, min_controller_steps: 1}
