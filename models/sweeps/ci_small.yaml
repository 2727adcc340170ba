# A small sweep for the tests: 2 push strengths x 2 exo modes, 4 s each, pushed at 2.5 s (after
# the controller's 2 s calibration), with the paper's controller (it leads a step at every
# detected push, which the test checks by the exo's work).
name: ci_small
base: ../scenarios/forward_push_200n_exo_assist.yaml
fixed: {duration_s: 4.0, push.start_s: 2.5, exo.controller: paper}
parameters:
  push.force_n: [150, 300]
  exo.mode: [zero_torque, assist]
