# A small sweep for the test of scripts/plot_paper.py zero_torque: two subjects (cases) pushed
# 20 degrees to either side at 600 N, exo in zero-torque; without the sway (its draws are not
# mirrored), so that mirrored pushes test the model's symmetry.
name: ci_paper_zero_torque
base: ../scenarios/forward_push_500n_exo_zero_torque_human_steps_recovers.yaml
fixed: {duration_s: 4.5, exo.mode: zero_torque, human.stepping: true, push.force_n: 600, exo.controller: paper,
        human.sway_scale: 0}
cases:
  short: {human.height_m: 1.645, human.mass_kg: 62.16}
  tall: {human.height_m: 1.721, human.mass_kg: 73.18}
parameters:
  push.direction_deg: [-20, 20]
