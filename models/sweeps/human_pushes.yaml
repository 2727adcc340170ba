# Yardsticks Y3-Y6, Y8 and Y9 of the virtual human (scripts/reproduce.sh human): 0.1 s half-sine
# pushes at the trunk from 50 N to 700 N every 25 N, forward, to the left and backward, on the
# human alone, healthy and impaired (weaker, slower to step, shorter steps: HUMAN_MODEL.md's
# impairment knobs). 2 x 3 x 27 = 162 runs, 8 s each (the push at 3 s).
name: human_pushes
base: ../scenarios/forward_push_300n_human_steps_recovers.yaml
fixed: {duration_s: 8.0, push.start_s: 3.0}
cases:
  healthy: {}
  impaired: {human.strength_scale: 0.7, human.step_reaction_delay_s: 0.25, human.step_length_gain: 0.8}
parameters:
  push.direction_deg: [0, 90, 180]
  push.force_n: [50, 75, 100, 125, 150, 175, 200, 225, 250, 275, 300, 325, 350, 375, 400, 425, 450, 475, 500, 525, 550, 575, 600, 625, 650, 675, 700]
