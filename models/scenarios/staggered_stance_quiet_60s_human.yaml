# A minute of quiet standing in a staggered stance (left foot 0.45 m ahead, feet 0.20 m apart).
name: staggered_stance_quiet_60s_human
description: "The virtual human stands for 60 s in the staggered stance a recovery step leaves (left foot 0.45 m ahead, 0.20 m apart): version 1 drifted and fell 2-4 s into such a stance; version 2 holds it on both feet."
duration_s: 60.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10}
exo: {mode: none, preset: w3}
stance: {kind: staggered, length_m: 0.45, width_m: 0.20, lead: left}
pushes: []
criteria: {fell: false, max_com_drift_m: 0.02, max_steps: 0}
