# Issue 19, item 8: scripts/run.sh's default pair over 40 seeds (the sway's draw). A 470 N push
# forward and to the right (315 degrees) on a user with 0.8 of the reference strength, alone, in
# zero torque and in assist, 10 s runs: 3 x 40 = 120 runs. Measured: 0, 21 and 26 of 40 recover
# (32 in assist with the paper's controller; docs/controller.md "Capture maps"); with the feet's
# static friction (2026-12-25; docs/human_model.md "Static friction") 0, 18 and 22 (33).
#   build/release/bin/exo_scenario sweep models/sweeps/assist_pair_seeds.yaml --out reports/pair -j 2
name: assist_pair_seeds
base: ../scenarios/forward_right_push_470n_weak_exo_zero_torque_falls.yaml
parameters:
  exo.mode: [none, zero_torque, assist]
  seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20,
         21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40]
