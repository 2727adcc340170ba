# A 400 N forward push wearing the exo in assist: the human steps twice and falls, where its zero-torque twin recovers (seed 1).
name: forward_push_400n_exo_assist_human_steps_falls
description: "A 400 N, 0.1 s forward push (25 N s) wearing the exo in assist: the controller detects the balance loss and assists the first step; the virtual human steps twice and falls at 5.25 s (seed 1), where its zero-torque twin steps and stands. Near the capture threshold one draw of the sway decides; docs/human_model.md \"Assistance\" has the pushes where assistance helps over 40 seeds (scripts/run.sh's default pair)."
duration_s: 10.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10, stepping: true}
exo: {mode: assist, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 400, direction_deg: 0, profile: half_sine}
criteria: {fell: true, min_steps: 1, min_controller_steps: 1}
