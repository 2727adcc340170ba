# A 400 N forward push wearing the exo in assist: the human steps and falls at seed 1, as its zero-torque
# twin does; over 200 seeds most recover in both modes (docs/benchmarks.md, "The exo's end stops").
name: forward_push_400n_exo_assist_human_steps_falls
description: "A 400 N, 0.1 s forward push (25 N s) wearing the exo in assist: the controller detects the balance loss and assists the steps the virtual human takes, from their lift-off (step.start: lift_off); at seed 1 it takes 6 steps and falls at 7.06 s, as its zero-torque twin falls. It recovered until the exo's end stops were enforced (2026-12-25; the exo's hips reach their 30 deg extension stop at 5.3 and 6.0 s, in the later steps). Seed 1 is one of the draws of the sway that fall: over 200 seeds 184 recover in assist and 181 in zero torque (docs/benchmarks.md, \"The exo's end stops\")."
duration_s: 10.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10, stepping: true}
exo: {mode: assist, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 400, direction_deg: 0, profile: half_sine}
criteria: {fell: true, min_steps: 1, min_controller_steps: 1}
