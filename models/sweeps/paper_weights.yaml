# Issue 7, reproduction 1 (paper Fig. optWeights): the step the controller plans (position and
# duration of eq. costStep's solution) with each weight set w1, w2, w3, over push strength and
# direction, exo in assist, the default user.
#   scripts/reproduce.sh weights
name: paper_weights
base: ../scenarios/forward_push_200n_exo_assist.yaml
fixed: {duration_s: 5.0, exo.mode: assist, exo.controller: paper}
parameters:
  exo.preset: [w1, w2, w3]
  push.force_n: {min: 150, max: 550, count: 9}
  push.direction_deg: [0, 30, 60, 90]
