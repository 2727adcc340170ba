# Issue 20, item 2: which leg the person takes on sideways pushes, up to and beyond the capture
# threshold, and where the exo plans that step. 0.1 s half-sine pushes of 150-650 N to the left
# (90 deg) and to the right (270 deg), the human alone, in zero torque and in assist (the default
# controller), for the default user and two weaker ones: 3 x 3 x 2 x 11 = 198 runs, 8 s each
# (77 s with -j 2). The table of first steps:
#   build/release/bin/exo_scenario sweep models/sweeps/lateral_legs.yaml --out reports/lateral -j 2
#   scripts/rules_table.py reports/lateral --legs
# The controller's crossover rule on the same pushes: EXO_CONTROLLER_CONFIG=a copy of
# models/controller.yaml with step.crossover: true (docs/controller.md, "Leg and direction").
name: lateral_legs
base: ../scenarios/forward_push_200n_exo_assist.yaml
fixed: {duration_s: 8.0}
parameters:
  exo.mode: [none, zero_torque, assist]
  human.strength_scale: [1.0, 0.8, 0.6]
  push.direction_deg: [90, 270]
  push.force_n: [150, 200, 250, 300, 350, 400, 450, 500, 550, 600, 650]
