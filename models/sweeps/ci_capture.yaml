# A small capturability map for the tests: 2 users x 2 conditions x 2 directions, 2 bisection steps.
name: ci_capture
base: ../scenarios/forward_push_200n_exo_assist.yaml
fixed: {duration_s: 5.5}
directions_deg: [0, 90]
impulse_ns: [0, 60]
iterations: 2
conditions: [none, assist]
users:
  default: {}
  impaired: {human.strength_scale: 0.6, human.reflex_delay_s: 0.08}
