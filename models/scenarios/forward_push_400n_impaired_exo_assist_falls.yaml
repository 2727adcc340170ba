# Impaired user wearing the exo in assist mode (compare forward_push_400n_impaired_exo_zero_torque_falls).
# A known limit of the current human model, kept as a scenario so that a change shows: the
# assistance starts the step about 0.2 s earlier than the user does alone, but the user, who cannot
# hold its pelvis level on one leg at 0.6 strength (pelvis roll ~0.5 rad in single support),
# still falls. See "Known limits" in the README.
name: forward_push_400n_impaired_exo_assist_falls
description: "The impaired user of forward_push_400n_impaired_exo_zero_torque_falls with assistance: the controller detects the balance loss 53 ms after the push starts and leads a step that the user follows 0.23 s earlier than in zero-torque; with this human model the user still falls, and sooner (a known limit, see README)."
duration_s: 7.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 0.6, reflex_delay_s: 0.04, cns_delay_s: 0.10, step_reaction_delay_s: 0.25, swing_duration_s: 0.5}
exo: {mode: assist, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 400, direction_deg: 0, profile: half_sine}
criteria: {fell: true, min_steps: 1, min_controller_steps: 1}
