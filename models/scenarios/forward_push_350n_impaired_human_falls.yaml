# Impaired user, no exoskeleton: compare forward_push_300n_human_steps_recovers (a healthy subject steps and recovers).
name: forward_push_350n_impaired_human_falls
description: "An impaired user (strength 0.6 of healthy, which also scales the intrinsic stiffness; slow to step: 250 ms reaction, 0.5 s swing) alone: a 350 N, 0.1 s forward push, from which a healthy subject recovers with steps, makes this one step late (0.46 s after the push to its first foot-off), twice more, and fall at 5.41 s."
duration_s: 7.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 0.6, reflex_delay_s: 0.04, cns_delay_s: 0.10, step_reaction_delay_s: 0.25, swing_duration_s: 0.5}
exo: {mode: none, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 350, direction_deg: 0, profile: half_sine}
criteria: {fell: true}
