# ExoRecovery controller configuration, loaded by exo::controller::load_controller_config.
# SI units and radians unless a key names its unit. Every key is required; unknown keys are
# rejected with the file, key, value and what was expected.
# "paper" = ../shared/paper/ExoRecovery.tex (Orhan et al., ExoRecovery).

control:
  rate_hz: 1000                 # control loop rate; the paper's controller runs at 1 kHz

lipm:
  gravity_m_per_s2: 9.81
  # LIPM height dz of eq. 1 and length of the rigid pendulum of the CoM estimate (paper III-B:
  # the CoM is taken at the IMU on the back module). 0.55 x 1.68 m, the whole-body CoM height
  # of Winter's anthropometric tables for the paper's mean subject (1.68 m).
  com_height_m: 0.92

estimator:
  # Mahony complementary filter on the back-module IMU (paper III-B uses accelerometer + gyro of
  # an MPU6050). kp sets the gyro/accelerometer crossover (kp / (2 pi) ~ 0.05 Hz: sway-induced
  # accelerations barely leak in); ki estimates the gyro bias (time constant kp / ki = 3 s).
  # Chosen on the synthetic sway of controller/tests/attitude_test.cpp: 0.17 / 0.21 deg RMS
  # roll / pitch error with 0.01 rad/s gyro bias and MPU6050-class noise.
  mahony_kp: 0.3
  mahony_ki: 0.1
  accel_gate_g: 0.2             # accelerometer ignored while | |a| - g | > 0.2 g (impacts)
  com_velocity_cutoff_hz: 15.0  # low-pass on the finite-difference CoM velocity
  # trunk_pendulum: the paper's CoM, a rigid pendulum of length com_height_m over the support tilted
  # by the back module's roll and pitch. leg_kinematics: the pelvis reached from the loaded ankle
  # (the anchor foot) through the legs' encoders and the IMU tilt, so a trunk bending at the hips
  # is not a leaning body. fused: the pendulum's DCM detects the balance loss, the legs' chooses
  # the leg and plans. Measured on 24 pushes (docs/controller.md, "Leg and direction"): DCM error
  # RMS 0.077 m (trunk_pendulum) vs 0.024 m (legs, fused); detection 47 ms (trunk_pendulum, fused)
  # vs 68 ms (legs). Kept: with the legs' plans the run.sh pair recovers in 11 of 40 seeds, with
  # the pendulum's in 26 (zero torque 21; before the feet's static friction, which gives 22 and 18).
  com_model: trunk_pendulum

balance_loss:
  # paper III "Balance Loss Detection": 95 % sway ellipse of the DCM from quiet standing
  calibration_s: 2.0            # quiet-standing window at start-up
  chi_square_95: 5.991          # 95 % chi-square quantile, 2 degrees of freedom (fixed)
  threshold_scale: 4.0          # trigger at m^2 > 4 x 5.991: the 95 % ellipse alone is crossed 5 % of the time
  trigger_cycles: 10            # consecutive cycles above the threshold (10 ms)
  release_scale: 0.5            # release below 0.5 x the trigger threshold ...
  release_cycles: 100           # ... for 100 consecutive cycles (hysteresis)
  min_std_m: 0.002              # added to the calibrated standard deviations (a still stance is not singular)
  # after calibration the ellipse follows quiet standing: its mean and covariance are averaged
  # over this time constant from the samples well inside it (below the release threshold), so a
  # slow drift or a sway larger than in the first 2 s is not a balance loss. 0: fixed at
  # calibration (the paper). Measured 2026-12-18 (docs/controller.md): 10 min of quiet standing in
  # zero torque, 1.60 / 1.75 / 1.90 m: 31 / 14 / 11 false detections fixed, 0 / 0 / 0 with 20 s;
  # detection 47 ms after the push start either way (median of 24 pushes, 250-450 N, 8 directions).
  tracking_s: 20.0

step:
  # Weight sets of the paper's Fig. optWeights (alpha1 cop, alpha2 DCM offset, alpha3 sigma of
  # eq. costStep). The paper gives no numbers; these reproduce its ordering: w1 chases a zero DCM
  # offset (long, quick steps), w3 stays close to the nominal step and duration (shorter steps,
  # longer durations), w2 lies between. The paper used w3 in its experiments. Measured with
  # `exo_plan --preset wN --push-velocity 0.5,0`: step 0.59 / 0.59 / 0.40 m, T 0.413 / 0.446 /
  # 0.450 s, |gamma_T| 0.12 / 0.14 / 0.30 m. Durations barely exceed T_nom: a longer step time lets
  # the DCM run further, which only a longer step can catch.
  weight_presets:
    w1: {cop: 1.0, offset: 100.0, sigma: 0.1}
    w2: {cop: 2.0, offset: 10.0, sigma: 2.0}
    w3: {cop: 10.0, offset: 5.0, sigma: 50.0}
  weight_preset: w3
  nominal_length_m: 0.30        # nominal recovery step from the swing foot along the DCM direction
  nominal_duration_s: 0.45      # T_nom; swing of a recovery step 0.35-0.45 s (HUMAN_MODEL.md, Hof 2010)
  nominal_offset_m: 0.0         # |gamma_nom|: the paper minimises the DCM offset
  duration_min_s: 0.30          # T_min, fastest step the actuators follow
  duration_max_s: 0.80          # T_max
  min_remaining_s: 0.10         # the plan is frozen when less than this remains
  max_forward_m: 0.60           # cop_T bounds around the stance foot centre (leg reach ~0.6 m)
  max_backward_m: 0.30
  min_width_m: 0.12             # swing foot at least this far to its own side of the stance foot
  max_width_m: 0.50
  lateral_deadband_m: 0.02      # lateral DCM below this: the less loaded leg swings
  preferred_leg: right          # ... and this one when both are equally loaded
  touchdown_min_fraction: 0.5   # foot contact before half the step duration is not a touchdown
  touchdown_force_n: 100.0      # swing-foot load that counts as contact (~15 % body weight)
  liftoff_force_n: 50.0         # ... after the load has fallen below this once (the foot lifted)
  touchdown_timeout_s: 0.20     # no contact 0.2 s after T: the step ends anyway (reason step_timeout)
  rearm_delay_s: 0.30           # after touchdown, no new recovery step for this long
  # when a recovery step begins. detection (the paper): at the balance loss, with the leg on the
  # DCM's side, ended (no_lift_off) when the foot has not lifted by touchdown_min_fraction of T.
  # lift_off: the balance loss arms it, and it begins when the person lifts a foot (with that leg,
  # its clock and plan from that moment); none within lift_off_wait_s ends it (no_lift_off).
  # Measured 2026-12-18 on those 24 pushes in assist (docs/controller.md): the person's steps
  # assisted 23 of 26 with lift_off against 8 of 31 with detection, recovery-step episodes that
  # ended without a lift-off 24 of 62 against 161 of 186; the person lifts 0.21 s (median) after
  # the detection, 0.36 s at the 95th percentile, 0.41 s at most (702 grid runs); the impaired
  # user of forward_push_400n_impaired_exo_assist_falls (0.25 s step reaction) 0.54 s after it,
  # which a 0.45 s wait missed: 1.0 s.
  start: lift_off
  lift_off_wait_s: 1.0
  # start: lift_off begins the step when the less loaded foot falls below unloading_force_n while
  # the other carries touchdown_force_n; at liftoff_force_n (50 N) that is its lift-off. Above
  # it, the person's unloading, 60-120 ms earlier. Measured 2026-12-25 before the feet's static
  # friction (docs/controller.md, "Leading
  # the step"), recovered of 40 seeds at 50 / 100 / 150 N: the run.sh pair 26 / 30 / 35, the
  # default user 450 N forward 23 / 27 / 20, 400 N to the left 17 / 5 / 6, the 0.6 user 373 N at
  # 45 deg 5 / 2 / 5: a sideways push unloads the far foot by itself, so the step begins at the
  # detection, before the person's choice. Kept at the lift-off.
  unloading_force_n: 50.0
  # start: lift_off, a person who has not lifted a foot lead_after_s after the detection: the exo
  # leads the step as the paper's does (the leg its rule picks from the DCM of then, its clock from
  # then, no_lift_off at touchdown_min_fraction of T). At most lift_off_wait_s; equal, it never leads.
  # Measured 2026-12-25, before the feet's static friction, on the run.sh pair's 40 seeds
  # (docs/controller.md, "Leading the step"):
  # never 26 recover; 0 s 33, 0.05 s 31, 0.10 s 13, 0.15 s 11, 0.25-0.45 s 25-26. A lead before the
  # person's own decision is the paper's step (its forward gain and its 8.75 N s backward loss on
  # the capture maps), one after it contends with the person's own step: never.
  lead_after_s: 1.0
  # a swing leg whose DCM lies beyond the stance foot (a crossover: the person steps with the far
  # leg because the near one carries the body) crosses in front of the stance foot, at least
  # crossover_ahead_m ahead, toward the fall; false (the paper): it stays on its own side at
  # min_width_m or more, inward of the fall. Measured 2026-12-18 on the 24 pushes of
  # models/sweeps/controller_rules.yaml with start lift_off: true assisted 19 of 27 of the
  # person's steps and 4 runs fell, false 23 of 26 and 3 (docs/controller.md): not adopted.
  crossover: false
  crossover_ahead_m: 0.15

swing:
  apex_height_m: 0.07           # paper III "Foot Trajectory Design": peak 0.07 m ...
  apex_fraction: 0.40           # ... at 40 % of the duration

legs:
  # eq. IK segment lengths for the paper's mean subject (1.68 m), adjustable per user.
  l0_m: 0.05                    # trunk middle -> hip abd/add axis
  l1_m: 0.04                    # abd/add axis -> flex/ext joint (lateral); feet 2 (l0 + l1) = 0.18 m apart
  l2_m: 0.41                    # thigh, 0.245 x height (Winter)
  l3_m: 0.41                    # shank, 0.246 x height (Winter)
  min_knee_deg: 2.0             # workspace clamp: never a fully straight (singular) knee
  max_knee_deg: 110.0
  foot_centre_forward_m: 0.05   # foot centre (CoP target) ahead of the ankle (0.152 H foot, ankle at ~1/4)

impedance:
  stiffness_nm_per_deg: [1.5, 0.4, 0.4]   # paper III "Impedance Controller": hip abd/add, hip and knee flex/ext
  damping_nm_s_per_deg: [0.0, 0.0, 0.0]   # the paper renders a pure spring
  torque_loop_kp: [0.0, 1.0, 1.0]         # inner P torque loop on hip/knee flex/ext (torque sensors)
  # the stance hip takes the swing hip's reaction: while one leg is assisted, the other hip renders
  # the opposite torque (same world axis), so the exo puts no net torque on its pelvis and through
  # it on the person's trunk. false (the paper): the stance leg is transparent.
  stance_hip_reaction: false

actuators:
  # Joint torque per motor current, kt x transmission x efficiency. Flex/ext: a BP4-class brushless
  # motor (kt ~ 0.03 Nm/A, assumed), 108:1 gearbox and 2.6:1 cable (paper), 0.6 efficiency (assumed)
  # -> 0.03 x 280.8 x 0.6 = 5.05. Abd/add: ball screw, assumed 3.0 Nm/A.
  torque_per_amp_nm_per_a: [3.0, 5.05, 5.05]
  has_torque_sensor: [false, true, true]  # paper: no torque sensor at hip abd/add

limits:
  max_torque_nm: [40.0, 60.0, 60.0]       # assumed actuator limits at the joint
  min_position_deg: [-20.0, -30.0, 0.0]   # range of motion: abduction, flexion, knee flexion
  max_position_deg: [30.0, 110.0, 110.0]

# Presets: the file with some keys set otherwise (section.key: value). A scenario picks one with
# exo: {controller: NAME}, exo_controller with --controller NAME; "default" is the file as it is.
presets:
  # the controller as published (Orhan et al., ExoRecovery): its estimate and its rules
  paper:
    estimator.com_model: trunk_pendulum
    balance_loss.tracking_s: 0.0
    step.start: detection
    step.crossover: false
    impedance.stance_hip_reaction: false
