# A minute of quiet standing wearing the exo in zero-torque.
name: quiet_standing_60s_exo_zero_torque
description: "The virtual human stands for 60 s wearing the exoskeleton in zero-torque, swaying (seeded motor noise); it does not fall, and the controller detects no balance loss (its ellipse follows the sway, balance_loss.tracking_s; the paper's, fixed at calibration, fires at 18.3 s: docs/controller.md)."
duration_s: 60.0
seed: 1
human: {height_m: 1.68, mass_kg: 67.7, strength_scale: 1.0, reflex_delay_s: 0.04, cns_delay_s: 0.10}
exo: {mode: zero_torque, preset: w3}
pushes: []
criteria: {fell: false, max_com_drift_m: 0.02, max_steps: 0, max_controller_steps: 0}
