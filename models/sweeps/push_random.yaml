# A random sample of 200 pushes (strength, direction, duration, timing) on users of varied
# height, mass and strength, with the exo in zero-torque or assist and cuffs softer or stiffer.
#   build/release/bin/exo_scenario sweep models/sweeps/push_random.yaml --out reports/push_random -j 2
# On a Slurm cluster (docs/cluster.md): 8 array tasks into one folder, then a merge job:
#   scripts/slurm_sweep.sh models/sweeps/push_random.yaml --out out/push_random --shards 8 --wait
name: push_random
base: ../scenarios/forward_push_200n_exo_assist.yaml
sampling: random
runs: 200
seed: 11
fixed: {duration_s: 7.0}
parameters:
  push.force_n: {min: 100, max: 500}
  push.direction_deg: {min: -180, max: 180}
  push.duration_s: {min: 0.05, max: 0.2}
  push.start_s: {min: 2.5, max: 3.5}
  human.height_m: {min: 1.60, max: 1.76}
  human.mass_kg: {min: 60, max: 75}
  human.strength_scale: {min: 0.6, max: 1.2}
  cuffs.stiffness_scale: {min: 0.5, max: 2.0}
  exo.mode: [zero_torque, assist]
