# A small sweep for the test of scripts/plot_paper.py assist and interaction: a 550 N push, 3 and
# 5 degrees to the left, in zero-torque and assist, the logs kept.
name: ci_paper
base: ../scenarios/forward_push_200n_exo_assist.yaml
keep_logs: true
fixed: {duration_s: 4.5, human.stepping: true, push.force_n: 550, exo.preset: w3, exo.controller: paper}
parameters:
  exo.mode: [zero_torque, assist]
  push.direction_deg: [3, 5]
