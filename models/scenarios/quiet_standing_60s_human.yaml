# A minute of quiet standing, the virtual human alone: it sways (seeded motor noise) and stands.
name: quiet_standing_60s_human
description: "The virtual human stands still for 60 s without the exoskeleton; its sway comes from the seeded motor noise of its balance layer (models/sim.yaml, human.balance.sway_*)."
duration_s: 60.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10}
exo: {mode: none, preset: w3}
pushes: []
criteria: {fell: false, max_com_drift_m: 0.02, max_steps: 0}
