# Quiet standing wearing the exoskeleton in zero-torque (transparent) mode, 10 s.
name: quiet_standing_exo_zero_torque
description: The virtual human stands still wearing the exoskeleton; the controller calibrates its balance-loss ellipse and stays transparent.
duration_s: 10.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10}
exo: {mode: zero_torque, preset: w3}
pushes: []
criteria: {fell: false, max_com_drift_m: 0.02, max_controller_steps: 0}
