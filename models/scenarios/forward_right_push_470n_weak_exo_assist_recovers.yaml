# A 470 N push forward and to the right on a user with 0.8 of the reference strength wearing the exo in
# assist (scripts/run.sh's default pair with its twin; docs/human_model.md "Assistance").
name: forward_right_push_470n_weak_exo_assist_recovers
description: "A 470 N, 0.1 s push forward and to the right (315 degrees, 30 N s) on a user with 0.8 of the reference strength, wearing the exo in assist: the controller detects the balance loss and assists the steps; the virtual human stands again (seed 2). Over seeds 1-40 this push is recovered from in 22 of 40 runs in assist (33 with the paper's controller), 18 of 40 in zero torque and 0 of 40 without the exo (models/sweeps/assist_pair_seeds.yaml, 2026-12-25, before the exo's end stops). Over seeds 1-200, with the exo's end stops enforced (2026-12-25), 76 recover in zero torque and 96 in assist (81 and 105 before them); at a 4x smaller physics step, with the actuators' friction in the solver, 95 and 94: the difference is the step's, not assistance's (models/sweeps/step_size_pair.yaml, docs/benchmarks.md \"200 seeds\" and \"The exo's end stops\"). With the zero-torque twin it is scripts/run.sh's default pair."
duration_s: 10.0
seed: 2
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 0.8, reflex_delay_s: 0.04, cns_delay_s: 0.10, stepping: true}
exo: {mode: assist, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 470, direction_deg: 315, profile: half_sine}
criteria: {fell: false, min_steps: 1, min_controller_steps: 1}
