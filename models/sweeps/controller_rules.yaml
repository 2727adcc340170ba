# Issue 20: the controller's rules against the paper's, on the default user wearing the exo in
# assist: 0.1 s half-sine pushes of 250, 350 and 450 N in 8 directions, the paper's controller
# (preset paper), the default (the step begins at the person's lift-off) with the paper's CoM
# estimate and with the legs' kinematics: 3 x 8 x 3 = 72 runs, 8 s each. What it measures: the
# leg and direction of the first recovery step against the push, the steps the person did not
# take (no_lift_off), the detection latency and the falls.
#   build/release/sim/exo_scenario sweep models/sweeps/controller_rules.yaml --out reports/rules -j 2
name: controller_rules
base: ../scenarios/forward_push_200n_exo_assist.yaml
fixed: {duration_s: 8.0}
cases:
  paper: {exo.controller: paper}
  lift_off_pendulum: {exo.controller: default, exo.com_model: trunk_pendulum}
  lift_off_legs: {exo.controller: default, exo.com_model: leg_kinematics}
parameters:
  push.direction_deg: [0, 45, 90, 135, 180, 225, 270, 315]
  push.force_n: [250, 350, 450]
