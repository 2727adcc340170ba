# Issue 7, reproductions 3 and 4 (paper Figs. jointTrajectoriesZTandK04, desiredTorquesRightK04,
# and the interaction): the same forward push repeated with trial-to-trial variation (500-650 N,
# 3 or 5 degrees to the left, so that the right leg steps), in zero-torque and in assist, the
# default user, with the CSV logs kept for the trajectories (2 x 7 x 2 = 28 runs, about 260 MB).
#   scripts/reproduce.sh assist interaction
name: paper_assist
base: ../scenarios/forward_push_200n_exo_assist.yaml
keep_logs: true
fixed: {duration_s: 6.0, human.stepping: true, exo.preset: w3, exo.controller: paper}
parameters:
  exo.mode: [zero_torque, assist]
  push.force_n: {min: 500, max: 650, count: 7}
  push.direction_deg: [3, 5]
