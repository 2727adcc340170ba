# A small sweep for the test of scripts/plot_paper.py weights: a 350 N forward push planned with
# w1 and with w3, assist.
name: ci_paper_weights
base: ../scenarios/forward_push_200n_exo_assist.yaml
fixed: {duration_s: 4.0, push.force_n: 350, exo.mode: assist, exo.controller: paper}
parameters:
  exo.preset: [w1, w3]
