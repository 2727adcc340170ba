# The joint map epos4_knee.log was recorded with (StrictReplay in hil/tests/strict_test.cpp):
# the right knee on a strict EPOS4 emulation. A log from a real bench goes beside it as NAME.log
# with its joint map as NAME.yaml (docs/bench_hil.md, "First time on a real bench").
rate_hz: 1000
buses:
  - {name: bench, interface: "hub:replay", bitrate_bps: 1000000}
joints:
  - {joint: right_knee_flex_ext, bus: bench, node: 1, profile: epos4, gear_ratio: 280.8,
     torque_constant_nm_per_a: 0.018, rated_torque_nm: 0.22, encoder_counts_per_rev: 4096,
     max_torque_nm: 60, heartbeat_ms: 50}
