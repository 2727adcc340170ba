# exohil simulator parameters: the virtual human's muscles and balance layer, the cuffs, the exo's
# actuators and sensors. Loaded and validated by exo::sim::load_sim_params (every key required,
# unknown keys rejected). SI units and radians unless a key names its unit. A scenario sets the
# subject and the impairment knobs on top of these.

physics:
  physics_rate_hz: 2000         # Bullet step; two substeps per 1 kHz control tick
  control_rate_hz: 1000
  solver_iterations: 10
  ground_friction: 0.9          # shoe on floor (combined with the foot's 1.0 by product)
  settle_s: 3.0                 # the start pose is simulated this long before t = 0
  fall_height_fraction: 0.7     # fell: pelvis below 70 % of its standing height

human:
  # Values for the reference subject (1.68 m, 67.7 kg); the simulator scales torques, stiffnesses
  # and dampings by mass x height for other subjects, and strength_scale scales strength and
  # intrinsic impedance together. Per joint group: strength tau_max (HUMAN_MODEL.md, healthy young adult: ankle plantarflexion
  # ~150, knee extension ~200, hip extension ~150-200, abduction ~100 Nm), intrinsic (undelayed)
  # stiffness and damping, delayed reflex stiffness and damping, passive range of motion.
  # Intrinsic ankle stiffness is ~2x Loram & Lakie's 0.9 m g h and the delayed gains are low:
  # with these delays, higher delayed gains made quiet standing oscillate in this model. Damping is
  # applied explicitly each 0.5 ms substep and must stay below 2 I / dt of the lightest segment it
  # moves (the foot about the inversion axis: I ~ 2e-3 kg m^2 -> at most ~8; 2 is used).
  joints:
    hip_abd_add:         {tau_max_nm: 100, k_intrinsic: 300, b_intrinsic: 20, k_reflex: 30, b_reflex: 3, min_deg: -30, max_deg: 45}
    hip_flex_ext:        {tau_max_nm: 150, k_intrinsic: 300, b_intrinsic: 20, k_reflex: 40, b_reflex: 4, min_deg: -30, max_deg: 120}
    hip_rotation:        {tau_max_nm: 60,  k_intrinsic: 100, b_intrinsic: 6,  k_reflex: 10, b_reflex: 1, min_deg: -40, max_deg: 40}
    knee_flex_ext:       {tau_max_nm: 200, k_intrinsic: 400, b_intrinsic: 20, k_reflex: 60, b_reflex: 4, min_deg: 0,   max_deg: 140}
    ankle_plantar_dorsi: {tau_max_nm: 150, k_intrinsic: 700, b_intrinsic: 20, k_reflex: 40, b_reflex: 4, min_deg: -50, max_deg: 30}
    ankle_inv_ev:        {tau_max_nm: 80,  k_intrinsic: 200, b_intrinsic: 2,  k_reflex: 20, b_reflex: 1, min_deg: -30, max_deg: 30}
  strength_scale: 1.0           # 1 healthy, < 1 impaired (scenarios override)
  reflex_delay_s: 0.04          # short/medium-latency reflexes 30-80 ms (HUMAN_MODEL.md)
  cns_delay_s: 0.10             # balance layer ~100 ms
  activation_time_s: 0.04       # activation dynamics 30-50 ms
  posture_integral_per_s: 0.1   # slow tonic adaptation (carries the exo's 20 kg without a sag)
  limit_stiffness_nm_per_rad: 300
  limit_damping_nm_s_per_rad: 2    # explicit: kept below 2 I / dt of the foot about inversion (~8)
  ankle_dcm_gain: 0.3           # desired CoP shift per DCM error
  trunk_kp_nm_per_rad: 300      # trunk upright through the stance hips (SIMBICON-style)
  trunk_kd_nm_s_per_rad: 30
  stand_hip_flex_deg: 2.5
  stand_knee_deg: 5.0
  stand_lean_deg: 2.0           # legs lean forward about the ankles: CoM a few cm ahead of them
  stepping:
    # Stepping reflex. Trigger: the CNS-delayed DCM (xCoM) leaves the feet's support polygon shrunk
    # by stability_margin_m. Placement: Hof's rule (Hof, Gazendam & Sinke 2005, J Biomech 38:1-8;
    # Hof 2008, Hum Mov Sci 27:112-125): the CoP lands beyond the extrapolated CoM by a margin of a
    # few cm. Timing: compensatory steps leave the ground ~200-300 ms after the perturbation and
    # swing in ~300-400 ms (Maki & McIlroy 1997, Phys Ther 77:488-507): 100 ms CNS delay + 80 ms
    # reaction + 40 ms activation to foot-off, 350 ms swing.
    enabled: true               # scenarios can switch it off (a user who does not step)
    reaction_delay_s: 0.08
    swing_duration_s: 0.35
    margin_m: 0.05
    stability_margin_m: 0.02
    clearance_m: 0.05
    max_step_length_m: 0.7
    swing_stiffness_scale: 3.0  # co-contraction during a step
    max_steps: 1                # recovery steps per run: further steps of this model fared worse (README)
    # A long step is out of the swing leg's reach once the body rolls over the stance toes and the
    # pelvis rises: the stance knee bends (a lunge) so that the target stays within reach with the
    # swing knee 15 deg flexed, fully by this fraction of the swing. Without it the healthy
    # subject's 0.35 s swing landed after 0.50 s with the foot hanging 3 cm above the ground.
    lunge_fraction: 0.7
    # After a step the ankle strategy works at this fraction of ankle_dcm_gain: over the long
    # support of staggered feet the full gain, with the 100 ms CNS delay, rocked the body from one
    # foot to the other (measured at 400 N: the lead foot unloaded 0.5 s after touchdown).
    post_step_ankle_gain_scale: 0.6

cuffs:
  # 6-D spring-dampers: soft tissue + strap (HUMAN_MODEL.md: 5-20 kN/m, 10-100 Nm/rad, ~0.6 of
  # critical damping for the exo segment). The trunk harness carries the 12.6 kg back module hung
  # behind the pelvis: 800 Nm/rad holds its ~15 Nm gravity moment to about 1 degree.
  trunk: {k_translation_n_per_m: 20000, d_translation_n_s_per_m: 400, k_rotation_nm_per_rad: 800, d_rotation_nm_s_per_rad: 15}
  thigh: {k_translation_n_per_m: 10000, d_translation_n_s_per_m: 100, k_rotation_nm_per_rad: 50, d_rotation_nm_s_per_rad: 1}
  shank: {k_translation_n_per_m: 10000, d_translation_n_s_per_m: 100, k_rotation_nm_per_rad: 50, d_rotation_nm_s_per_rad: 1}
  foot:  {k_translation_n_per_m: 15000, d_translation_n_s_per_m: 100, k_rotation_nm_per_rad: 50, d_rotation_nm_s_per_rad: 1}

actuators:
  # hip/knee flex/ext: BP4 motor, 42GPT 108:1 gearbox and 2.6:1 cable (paper); hip abd/add: ball
  # screw. Limits and friction at the joint are assumptions; torque per amp as in controller.yaml.
  # Reflected inertia = rotor inertia x ratio^2, assuming a ~40 g cm^2 rotor (a 32 mm BP4-class
  # brushless motor; the gearbox's own inertia neglected): flex/ext 4e-6 x (108 x 2.6)^2 = 0.32;
  # abd/add through a 2 mm-lead ball screw on a 5 cm lever (157 motor turns per joint turn) 0.10.
  hip_abd_add:  {max_torque_nm: 40, max_speed_rad_s: 4.0, current_lag_s: 0.001, coulomb_nm: 0.8, viscous_nm_s_per_rad: 0.3, torque_per_amp_nm_per_a: 3.0,  torque_sensor_noise_nm: 0.05, reflected_inertia_kg_m2: 0.10}
  hip_flex_ext: {max_torque_nm: 60, max_speed_rad_s: 6.0, current_lag_s: 0.001, coulomb_nm: 0.5, viscous_nm_s_per_rad: 0.2, torque_per_amp_nm_per_a: 5.05, torque_sensor_noise_nm: 0.05, reflected_inertia_kg_m2: 0.32}
  knee_flex_ext: {max_torque_nm: 60, max_speed_rad_s: 6.0, current_lag_s: 0.001, coulomb_nm: 0.5, viscous_nm_s_per_rad: 0.2, torque_per_amp_nm_per_a: 5.05, torque_sensor_noise_nm: 0.05, reflected_inertia_kg_m2: 0.32}

sensors:
  accel_noise_mps2: 0.05        # MPU6050-class
  accel_bias_mps2: [0.02, -0.03, 0.05]  # body frame; MPU6050 zero-g offsets are tens of mg
  gyro_noise_radps: 0.005
  gyro_bias_radps: [0.005, -0.004, 0.002]
  encoder_counts_per_rev: 1048576
  velocity_noise_radps: 0.002
