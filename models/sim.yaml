# exohil simulator parameters: the virtual human's muscles and balance layer, the cuffs, the exo's
# actuators and sensors. Loaded and validated by exo::sim::load_sim_params (every key required,
# unknown keys rejected). SI units and radians unless a key names its unit. A scenario sets the
# subject and the impairment knobs on top of these.

physics:
  physics_rate_hz: 2000         # Bullet step; two substeps per 1 kHz control tick
  control_rate_hz: 1000
  solver_iterations: 10
  ground_friction: 0.9          # shoe on floor (combined with the foot's 1.0 by product)
  # Static friction: a contact stays where it was made while its friction is inside the cone
  # (Bullet's friction anchors). Off, the iterative solver lets planted feet creep 2-5 mm a minute
  # at 2 kHz (docs/human_model.md, "Static friction").
  friction_anchors: true
  # The muscles' intrinsic damping: explicit, a torque b (v_ref - v) from each substep's start
  # (stable while b dt stays below twice the effective inertia it moves); implicit, a soft row of
  # Bullet's solver, solved with the contacts (stable at any step; docs/benchmarks.md, "A 1 kHz
  # step").
  muscle_damping: explicit
  # The exo actuators' Coulomb friction: explicit, -coulomb_nm tanh(v / 0.01 rad/s) from each
  # substep's start; implicit, a hard row of Bullet's solver that holds the joint at rest while
  # less than coulomb_nm would move it (stick-slip, the same at any step; docs/benchmarks.md,
  # "Coulomb friction in the solver").
  actuator_coulomb: explicit
  # The exo's end stops (its URDF joint limits). hard: Bullet's joint limit, an inelastic stop
  # whose overshoot is taken back by 0.2 of it a step (a stiffness that grows as 1 / dt^2).
  # soft: a spring past the bound and a damper of the given ratio on the joint's effective
  # inertia of each step, solved implicitly: the same stop at any step. 10000 N m / rad is stiff
  # against what the wearer presses through: a cuff of 15000 N/m, 7 cm from the ankle, is about
  # 75 N m / rad (docs/benchmarks.md, "Soft end stops").
  exo_end_stops: {model: hard, stiffness_nm_per_rad: 10000, damping_ratio: 1.0}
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
  # moves (the foot about the inversion axis: I ~ 2e-3 kg m^2 -> at most ~8; 2 is used); with
  # physics.muscle_damping: implicit that bound goes.
  joints:
    hip_abd_add:         {tau_max_nm: 100, k_intrinsic: 100, b_intrinsic: 20, k_reflex: 30, b_reflex: 3, min_deg: -30, max_deg: 45}
    hip_flex_ext:        {tau_max_nm: 150, k_intrinsic: 100, b_intrinsic: 20, k_reflex: 40, b_reflex: 4, min_deg: -30, max_deg: 120}
    hip_rotation:        {tau_max_nm: 60,  k_intrinsic: 100, b_intrinsic: 6,  k_reflex: 10, b_reflex: 1, min_deg: -40, max_deg: 40}
    knee_flex_ext:       {tau_max_nm: 200, k_intrinsic: 150, b_intrinsic: 20, k_reflex: 60, b_reflex: 4, min_deg: 0,   max_deg: 140}
    ankle_plantar_dorsi: {tau_max_nm: 150, k_intrinsic: 700, b_intrinsic: 20, k_reflex: 40, b_reflex: 4, min_deg: -50, max_deg: 30}
    ankle_inv_ev:        {tau_max_nm: 80,  k_intrinsic: 200, b_intrinsic: 2,  k_reflex: 20, b_reflex: 1, min_deg: -30, max_deg: 30}
  strength_scale: 1.0           # 1 healthy, < 1 impaired (scenarios override)
  reflex_delay_s: 0.04          # short/medium-latency reflexes 30-80 ms (HUMAN_MODEL.md)
  cns_delay_s: 0.10             # balance layer ~100 ms
  load_delay_s: 0.035           # load receptors 30-40 ms: the feet's loads as the CNS knows them
  activation_time_s: 0.04       # activation dynamics 30-50 ms
  limit_stiffness_nm_per_rad: 300
  limit_damping_nm_s_per_rad: 2    # explicit: kept below 2 I / dt of the foot about inversion (~8)
  posture:
    # HUMAN_MODEL.md B1: the planted legs' references come from targets (the feet where they were
    # put down, the pelvis upright over the CoM reference), never from the pelvis as it is.
    stand_knee_deg: 5.0         # knee flexion of the standing posture (the pelvis as high as it allows)
    cop_ahead_of_ankle_m: 0.05  # the CoM rests 4-6 cm ahead of the ankles (Winter); reference subject
    rate_rad_per_s: 1.0         # references move toward their targets at most this fast
    cocontraction_scale: 3.0    # hip and knee impedance during a step (co-contraction) ...
    cocontraction_ramp_s: 0.5   # ... ramped back down after touchdown (version 1 switched it in one tick)
    # The swing leg's hip and knee impedance, on the standing values: it follows its path from the
    # pelvis (3 left the swing foot 15 cm behind its path at mid-swing in a 400 N push)
    swing_stiffness_scale: 9.0
  balance:
    # HUMAN_MODEL.md B2: the CMP from DCM feedback in the stance frame, r = xi_ref + K_u [e.u] u +
    # K_n [e.n] n (u along the line between the feet, n across it). A CoP stabilises the DCM only
    # with a total gain above 1; across the line the ankles' intrinsic stiffness gives
    # k(phi) / (m g h) of it and the CNS (100 ms delayed) the rest up to dcm_gain_across (a one-mode
    # delay model with 40 ms activation: 1.4-1.6 decay at 1.1-2.1 1/s, 2.4 is unstable at 150 ms).
    # Internal model (Kuo 1995; van der Kooij et al. 1999): the CNS runs its delayed view of the CoM
    # on over the delay as a linear inverted pendulum on the CMPs it commanded since (an efference
    # copy), and feeds that back. Without it the CoP after a touchdown answers the DCM of 100 ms
    # before and the DCM runs off over the new foot.
    predict_over_delay: true
    dcm_gain_across: 1.5
    dcm_gain_along: 0.8         # CNS gain along the line: the legs are stiff there (weight shifts, re-centring)
    sole_margin_m: 0.01         # the CoP is kept this far inside each sole
    # Sway: motor noise on the CMP the CNS asks for, an Ornstein-Uhlenbeck process seeded from the
    # scenario's seed (quiet-standing CoP sways a few mm: see docs/human_model.md, Y1)
    sway_cmp_ap_m: 0.005        # along the heading
    sway_cmp_ml_m: 0.002        # across it
    sway_time_s: 0.5
    com_ref_margin_m: 0.03      # after a step the CoM reference starts this far inside the new support ...
    com_ref_speed_mps: 0.1      # ... and moves to the middle of the feet at most this fast
    trunk_kp_nm_per_rad: 150    # B4: the trunk upright, through a CoP off the CMP (the CoM sees none of it)
    trunk_kd_nm_s_per_rad: 40
    trunk_yaw_scale: 0.1        # heading through the hip rotators at this fraction of the gains
    hip_strategy_fraction_of_strength: 0.3  # when the CoP saturates: a trunk moment up to 0.3 x hip strength,
    hip_strategy_max_trunk_deg: 25          # while the trunk leans less than this,
    hip_strategy_max_s: 0.3                 # for at most this long
  stepping:
    # HUMAN_MODEL.md B5. Capture test (Hof & Curtze 2016, 0-step with the CoP's delay): the DCM run
    # on from the support's edge for cns_delay_s + capture_horizon_s; a step when it leaves the
    # support shrunk by capture_margin_on_m; the recovery ends once the DCM stayed inside the
    # support shrunk by capture_margin_off_m for capture_hold_s at a CoM speed below
    # capture_speed_mps. Foot-off: 100 ms CNS + reaction_delay_s + unloading (prepare_s, lifted at
    # prepare_max_s whatever the load) ~ 0.28-0.33 s after the push (Y6: 337 +- 88 ms in older
    # non-fallers). Placement: Hof's rule (Hof 2008): margin_m beyond the xCoM. Later steps follow
    # at once from the trailing foot while the DCM is not captured, up to max_steps (Koolen 2012:
    # a second step adds 15-30 % of capturability, a third 5-9 %).
    enabled: true               # scenarios can switch it off (a user who does not step)
    reaction_delay_s: 0.06
    prepare_s: 0.07
    prepare_max_s: 0.12
    swing_duration_s: 0.35
    load_accept_s: 0.12
    margin_m: 0.04
    capture_horizon_s: 0.10
    capture_margin_on_m: 0.02
    capture_margin_off_m: 0.03
    capture_hold_s: 0.3
    capture_speed_mps: 0.1
    clearance_m: 0.05
    max_step_length_m: 0.7
    step_length_gain: 1.0       # < 1: shorter steps than the xCoM asks (an impairment knob)
    max_steps: 4
    # A long step is out of the swing leg's reach once the body rolls over the stance toes and the
    # pelvis rises: the stance knee bends (a lunge) so that the target stays within reach with the
    # swing knee 15 deg flexed, fully by this fraction of the swing.
    lunge_fraction: 0.7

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
