# The whole exoskeleton on CAN drives, one 1 Mbit/s bus per leg (3 drives at 1 kHz each: about
# 62 % of the bus nominal, 75 % with worst-case bit stuffing; the limit is 80 %).
# exo_controller --hardware can --joints models/hil/exo_two_buses.yaml --realtime ...
# Hip abd/add: ball screw, 157 motor turns per joint turn (3.0 Nm/A at the joint, as sim.yaml).
rate_hz: 1000
master: {node: 127, heartbeat_ms: 10, drive_watchdog_ms: 30, boot_tries: 3, sdo_timeout_ms: 100, pdo_timeout_cycles: 3}
buses:
  - {name: left, interface: "udp:47110", bitrate_bps: 1000000}
  - {name: right, interface: "udp:47111", bitrate_bps: 1000000}
joints:
  - {joint: left_hip_abd_add, bus: left, node: 1, gear_ratio: 157.0, torque_constant_nm_per_a: 0.01911, rated_torque_nm: 0.3, encoder_counts_per_rev: 4096, max_torque_nm: 40, heartbeat_ms: 100}
  - {joint: left_hip_flex_ext, bus: left, node: 2, gear_ratio: 280.8, torque_constant_nm_per_a: 0.018, rated_torque_nm: 0.22, encoder_counts_per_rev: 4096, max_torque_nm: 60, heartbeat_ms: 100}
  - {joint: left_knee_flex_ext, bus: left, node: 3, gear_ratio: 280.8, torque_constant_nm_per_a: 0.018, rated_torque_nm: 0.22, encoder_counts_per_rev: 4096, max_torque_nm: 60, heartbeat_ms: 100}
  - {joint: right_hip_abd_add, bus: right, node: 1, gear_ratio: 157.0, torque_constant_nm_per_a: 0.01911, rated_torque_nm: 0.3, encoder_counts_per_rev: 4096, max_torque_nm: 40, heartbeat_ms: 100}
  - {joint: right_hip_flex_ext, bus: right, node: 2, gear_ratio: 280.8, torque_constant_nm_per_a: 0.018, rated_torque_nm: 0.22, encoder_counts_per_rev: 4096, max_torque_nm: 60, heartbeat_ms: 100}
  - {joint: right_knee_flex_ext, bus: right, node: 3, gear_ratio: 280.8, torque_constant_nm_per_a: 0.018, rated_torque_nm: 0.22, encoder_counts_per_rev: 4096, max_torque_nm: 60, heartbeat_ms: 100}
