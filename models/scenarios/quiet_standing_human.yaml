# Quiet standing, the virtual human alone (the paper's mean subject), 10 s.
name: quiet_standing_human
description: The virtual human stands still without the exoskeleton; no push.
duration_s: 10.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10}
exo: {mode: none, preset: w3}
pushes: []
criteria: {fell: false, max_com_drift_m: 0.02}
