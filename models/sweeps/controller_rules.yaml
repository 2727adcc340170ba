# Issue 20: the controller's rules against the paper's, on the default user wearing the exo in
# assist: 0.1 s half-sine pushes of 250, 350 and 450 N in 8 directions, the paper's controller
# (preset paper) and the default (the step begins at the person's lift-off), each with the three
# CoM estimates (the trunk pendulum, the legs' kinematics, both fused): 6 x 8 x 3 = 144 runs, 8 s
# each. What it measures: the leg and direction of the first recovery step against the push, the
# DCM estimate's error at the detection, the steps the person did not take (no_lift_off), the
# detection latency and the falls.
#   build/release/bin/exo_scenario sweep models/sweeps/controller_rules.yaml --out reports/rules -j 2
name: controller_rules
base: ../scenarios/forward_push_200n_exo_assist.yaml
fixed: {duration_s: 8.0}
cases:
  paper: {exo.controller: paper}
  paper_legs: {exo.controller: paper, exo.com_model: leg_kinematics}
  paper_fused: {exo.controller: paper, exo.com_model: fused}
  lift_off_pendulum: {exo.controller: default, exo.com_model: trunk_pendulum}
  lift_off_legs: {exo.controller: default, exo.com_model: leg_kinematics}
  lift_off_fused: {exo.controller: default, exo.com_model: fused}
parameters:
  push.direction_deg: [0, 45, 90, 135, 180, 225, 270, 315]
  push.force_n: [250, 350, 450]
