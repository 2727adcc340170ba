# Bench HIL: the right knee flex/ext is a real CiA 402 drive, every other joint is simulated.
# exo_controller --hardware mixed --joints models/hil/bench_right_knee.yaml --realtime ...
# The bus is the user-space one (udp:47100) so it runs anywhere, e.g. against
#   exo_drive_emu --joints models/hil/bench_right_knee.yaml
# On a bench with a USB-CAN adapter, set interface: socketcan:can0 (bitrate set with ip link).
rate_hz: 1000                 # the controller's cycle: one SYNC per cycle on every bus
master:
  node: 127                   # node id of the master's heartbeat (the drives watch it)
  heartbeat_ms: 10
  drive_watchdog_ms: 30       # 0x1016: the drive turns its torque off 30 ms after the master's
                              # last heartbeat (0x6007 = 1, 0x605E = 0)
  boot_tries: 3               # boot, enable and mode timeouts: the drive profile's unless set
  sdo_timeout_ms: 100         # (boot_timeout_ms, enable_timeout_ms, mode_timeout_ms)
  pdo_timeout_cycles: 10      # no TPDO for this many cycles: the joint is off. 3 (the default)
                              # on a real-time host; 10 here, as on a shared 2-core desktop with
                              # the simulator beside it the cycle stalls up to ~4 ms now and then
buses:
  - {name: bench, interface: "udp:47100", bitrate_bps: 1000000}
joints:
  # BP4 motor, 42GPT 108:1 gearbox and 2.6:1 cable (paper): 280.8 motor turns per joint turn;
  # 0.018 Nm/A x 280.8 = 5.05 Nm/A at the joint, as models/sim.yaml's knee actuator
  - joint: right_knee_flex_ext
    bus: bench
    node: 1
    profile: generic402               # or epos4, elmo, copley: checked against 0x1018 (vendor)
    direction: 1                      # -1 where the drive's positive torque bends the joint back
    position_offset_rad: 0.0          # joint angle = direction x drive angle + offset; or
                                      # home_position_rad: X (the power-on pose is X)
    gear_ratio: 280.8
    torque_constant_nm_per_a: 0.018   # motor side
    rated_torque_nm: 0.22             # motor side (0x6076): 1000 per mille = 61.8 Nm at the joint
    encoder_counts_per_rev: 4096      # per motor revolution (0x6064)
    max_torque_nm: 60                 # at the joint; commands are clamped to it
    position_limits_rad: [-3.2, 3.2]  # of the bench drive's own shaft, at the joint
    heartbeat_ms: 50                  # the drive's heartbeat (0x1017); lost after 75 ms
    velocity_pdo: false               # velocity from position differences (no TPDO2)
