# The user and push of forward_push_500n_impaired_exo_zero_torque_falls with assistance. 10 s: the
# fall comes 4.1 s after the push (a 7 s window ended just before it and read as a recovery).
name: forward_push_500n_impaired_exo_assist_falls_later
description: "The mildly impaired user of forward_push_500n_impaired_exo_zero_torque_falls with assistance: the controller detects the balance loss 47 ms after the push starts and leads a step with the left leg; the user follows it 0.22 s earlier than it steps in zero-torque and lands 0.50 m ahead, and the step catches the body; in the diagonal stance after it the model's post-step balance does not hold (it takes one recovery step of its own per run) and it falls at 7.13 s, 2.25 s later than in zero-torque."
duration_s: 10.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 0.8, reflex_delay_s: 0.04, cns_delay_s: 0.10, step_reaction_delay_s: 0.25, swing_duration_s: 0.5}
exo: {mode: assist, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 500, direction_deg: 0, profile: half_sine}
criteria: {fell: true, min_steps: 1, min_controller_steps: 1}
