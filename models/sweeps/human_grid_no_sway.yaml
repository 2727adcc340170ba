# The grid of human_grid.yaml without the human's sway (the balance layer's motor noise; the exo's
# sensor noise stays): which of the exceptions there come from the noise, alone and wearing the
# exo. 3 x 3 x 8 x 25 = 1800 runs, 8 s each. scripts/reproduce.sh grid.
name: human_grid_no_sway
base: ../scenarios/forward_push_200n_exo_assist.yaml
fixed: {duration_s: 8.0, push.start_s: 3.0, human.sway_scale: 0}
cases:
  h160: {human.height_m: 1.60, human.mass_kg: 58.9}
  h175: {human.height_m: 1.75, human.mass_kg: 70.4}
  h190: {human.height_m: 1.90, human.mass_kg: 83.0}
parameters:
  exo.mode: [none, zero_torque, assist]
  push.direction_deg: [0, 45, 90, 135, 180, 225, 270, 315]
  push.force_n: [100, 125, 150, 175, 200, 225, 250, 275, 300, 325, 350, 375, 400, 425, 450, 475, 500, 525, 550, 575, 600, 625, 650, 675, 700]
