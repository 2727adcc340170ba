# The mildly impaired user of forward_push_500n_impaired_exo_*, no exoskeleton: compare
# forward_push_300n_human_steps_recovers (a healthy subject steps and recovers).
name: forward_push_350n_impaired_mild_human_falls
description: "The mildly impaired user (strength 0.8, 250 ms step reaction, 0.5 s swing) alone: a 350 N, 0.1 s forward push, from which a healthy subject recovers with steps, makes it fall before its late step lands."
duration_s: 7.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 0.8, reflex_delay_s: 0.04, cns_delay_s: 0.10, step_reaction_delay_s: 0.25, swing_duration_s: 0.5}
exo: {mode: none, preset: w3}
pushes:
  - {start_s: 3.0, duration_s: 0.1, force_n: 350, direction_deg: 0, profile: half_sine}
criteria: {fell: true}
