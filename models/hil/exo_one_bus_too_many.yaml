# Six drives at 1 kHz on one 1 Mbit/s bus: does not fit (about 119 % of the cycle nominal, 144 %
# with worst-case bit stuffing); exo_controller refuses it and says what would fit. Kept as the
# example of that message (and tested); use exo_two_buses.yaml.
rate_hz: 1000
master: {node: 127, heartbeat_ms: 10, drive_watchdog_ms: 30, boot_tries: 3, sdo_timeout_ms: 100, pdo_timeout_cycles: 3}
buses:
  - {name: can0, interface: "socketcan:can0", bitrate_bps: 1000000}
joints:
  - {joint: left_hip_abd_add, bus: can0, node: 1, gear_ratio: 157.0, torque_constant_nm_per_a: 0.01911, rated_torque_nm: 0.3, encoder_counts_per_rev: 4096, max_torque_nm: 40, heartbeat_ms: 100}
  - {joint: left_hip_flex_ext, bus: can0, node: 2, gear_ratio: 280.8, torque_constant_nm_per_a: 0.018, rated_torque_nm: 0.22, encoder_counts_per_rev: 4096, max_torque_nm: 60, heartbeat_ms: 100}
  - {joint: left_knee_flex_ext, bus: can0, node: 3, gear_ratio: 280.8, torque_constant_nm_per_a: 0.018, rated_torque_nm: 0.22, encoder_counts_per_rev: 4096, max_torque_nm: 60, heartbeat_ms: 100}
  - {joint: right_hip_abd_add, bus: can0, node: 4, gear_ratio: 157.0, torque_constant_nm_per_a: 0.01911, rated_torque_nm: 0.3, encoder_counts_per_rev: 4096, max_torque_nm: 40, heartbeat_ms: 100}
  - {joint: right_hip_flex_ext, bus: can0, node: 5, gear_ratio: 280.8, torque_constant_nm_per_a: 0.018, rated_torque_nm: 0.22, encoder_counts_per_rev: 4096, max_torque_nm: 60, heartbeat_ms: 100}
  - {joint: right_knee_flex_ext, bus: can0, node: 6, gear_ratio: 280.8, torque_constant_nm_per_a: 0.018, rated_torque_nm: 0.22, encoder_counts_per_rev: 4096, max_torque_nm: 60, heartbeat_ms: 100}
