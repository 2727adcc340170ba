# A minute of quiet standing in tandem (heel to toe, right foot ahead).
name: tandem_stance_quiet_60s_human
description: "The virtual human stands for 60 s in tandem, heel to toe (right foot 0.26 m ahead), where its ankles alone are weaker than gravity across the foot line (HUMAN_MODEL.md A1)."
duration_s: 60.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10}
exo: {mode: none, preset: w3}
stance: {kind: tandem, length_m: 0.26, lead: right}
pushes: []
criteria: {fell: false, max_com_drift_m: 0.02, max_steps: 0}
