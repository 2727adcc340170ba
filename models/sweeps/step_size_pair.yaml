# The step-size check of docs/benchmarks.md ("200 seeds"): scripts/run.sh's pair (470 N forward
# and to the right on a user with 0.8 of the reference strength) over 200 seeds of the sway, in
# zero torque and in assist: 400 runs. Run it once per physics variant, a copy of models/sim.yaml
# with physics_rate_hz and muscle_damping changed, named by EXO_SIM_CONFIG:
#   EXO_SIM_CONFIG=sim_8k.yaml build/release/bin/exo_scenario sweep \
#     models/sweeps/step_size_pair.yaml --out reports/pair_8k -j 2
# Measured 2026-12-25 (recovered of 200, zero torque / assist): explicit 2 kHz (shipped) 81 / 105,
# 4 kHz 86 / 108, 8 kHz 98 / 105, 2 kHz with 11 solver iterations 92 / 100; implicit damping at
# 1 kHz 62 / 87. With the exo's end stops enforced (docs/benchmarks.md, "The exo's end stops"):
# explicit 2 kHz 76 / 96; actuator_coulomb: implicit 81 / 101 at 2 kHz and 95 / 94 at 8 kHz; with
# it and exo_end_stops soft 79 / 98 at 2 kHz and 94 / 91 at 8 kHz; with it and hard stops at
# 4 kHz 94 / 99, converged ("Soft end stops"). Pair the modes by seed with scripts/seed_pairs.py.
name: step_size_pair
base: ../scenarios/forward_right_push_470n_weak_exo_zero_torque_falls.yaml
parameters:
  exo.mode: [zero_torque, assist]
  seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25,
         26, 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40, 41, 42, 43, 44, 45, 46, 47, 48,
         49, 50, 51, 52, 53, 54, 55, 56, 57, 58, 59, 60, 61, 62, 63, 64, 65, 66, 67, 68, 69, 70, 71,
         72, 73, 74, 75, 76, 77, 78, 79, 80, 81, 82, 83, 84, 85, 86, 87, 88, 89, 90, 91, 92, 93, 94,
         95, 96, 97, 98, 99, 100, 101, 102, 103, 104, 105, 106, 107, 108, 109, 110, 111, 112, 113,
         114, 115, 116, 117, 118, 119, 120, 121, 122, 123, 124, 125, 126, 127, 128, 129, 130, 131,
         132, 133, 134, 135, 136, 137, 138, 139, 140, 141, 142, 143, 144, 145, 146, 147, 148, 149,
         150, 151, 152, 153, 154, 155, 156, 157, 158, 159, 160, 161, 162, 163, 164, 165, 166, 167,
         168, 169, 170, 171, 172, 173, 174, 175, 176, 177, 178, 179, 180, 181, 182, 183, 184, 185,
         186, 187, 188, 189, 190, 191, 192, 193, 194, 195, 196, 197, 198, 199, 200]
