# A small sweep for the tests: 2 push strengths x 2 exo modes, 4 s each, pushed at 2.5 s (after
# the controller's 2 s calibration).
name: ci_small
base: ../scenarios/forward_push_200n_exo_assist.yaml
fixed: {duration_s: 4.0, push.start_s: 2.5}
parameters:
  push.force_n: [150, 300]
  exo.mode: [zero_torque, assist]
