# A small human_pushes.yaml for the tests: forward and to the left, 100-450 N every 50 N, healthy
# and impaired, 6 s each.
name: ci_human_pushes
base: ../scenarios/forward_push_300n_human_steps_recovers.yaml
fixed: {duration_s: 6.0, push.start_s: 2.5}
cases:
  healthy: {}
  impaired: {human.strength_scale: 0.7, human.step_reaction_delay_s: 0.25, human.step_length_gain: 0.8}
parameters:
  push.direction_deg: [0, 90]
  push.force_n: [100, 150, 200, 250, 300, 350, 400, 450]
