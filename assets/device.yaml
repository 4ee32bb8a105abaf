# yaml-language-server: $schema=../bench/schemas/device.schema.json
#
# The reference crawl trainer: every number of the machine the bench models, in one place.
# Units are SI and named in the key (_m, _kg, _s, _N, _Nm); angles are in degrees at this edge
# (_deg) and radians everywhere inside the bench. A range is [min, max].
#
# Frames. Machine frame M: origin on the floor under the foot end of the bed, X headward along the
# bed, Y to the patient's left, Z up. Planar chain frame P (the paper's DH base): origin at the
# abdominal support pivot, x = M.X (headward), y = -M.Z (towards the floor), so joint angles are
# positive from headward towards the floor, about the patient's left-pointing axis M.Y.
# Paper = Wang, Xu et al., Chin. J. Med. Phys. 36(12):1466-1471, 2019.
name: reference-crawl-trainer
description: Prone crawling spine-rehabilitation trainer (reference machine of the bench)

kinematics:
  # Table 1 of the paper: machine training ranges of the planar upper-limb chain.
  joint_ranges_deg:
    shoulder: [51, 135]
    elbow: [30, 90]
    wrist: [0, 45]
  # Section 1 of the paper: ergonomic ranges of the design.
  ergonomic_ranges_deg:
    shoulder: [45, 135]
    elbow: [0, 90]

trajectory:
  # The paper's eq. 4 preset crawl trajectory keeps its form: periods and amplitudes below.
  # q_i(t) = offset_i + scale * amplitude_i * wave_i(2 pi t / period_i), wave = -cos, sin, -cos.
  # As printed, eq. 4 spans 120/90/90 deg, wider than Table 1 (84/60/45 deg), and its zero
  # offsets are not recoverable, so the bench centres each joint in its Table 1 range and scales
  # all amplitudes by one factor; 0.5 is the largest that fits the wrist (the tightest joint)
  # and would touch both its limits, so the default keeps a 2.25 deg margin at each end.
  periods_s: [24.0, 12.0, 12.0]
  amplitudes_deg: [60.0, 45.0, 45.0]
  waves: [-cos, sin, -cos]
  offsets_deg: [93.0, 60.0, 22.5]
  default_amplitude_scale: 0.45

machine:
  bed:
    length_m: 2.0
    width_m: 0.7
    frame_mass_kg: 80.0
    lift_m: [0.40, 0.70]          # bed frame height above the floor (setup axis)
    lift_default_m: 0.55
  abdominal_support:
    height_m: [0.15, 0.25]        # paper section 1: 15-25 cm
    height_default_m: 0.25
    # The chain base sits this far above the support-height reference, so that the default
    # support height puts it 0.50 m above the bed frame (the paper's Link "bed to abdominal
    # support: 50 cm").
    pivot_offset_m: 0.25
    fore_aft_m: [0.75, 1.05]      # chain base X in the machine frame (setup axis)
    fore_aft_default_m: 0.90
    mass_kg: 8.0
  handle:
    travel_x_m: [0.80, 1.60]      # paper section 1: handle travel 80-160 cm, in machine X
    travel_z_m: [0.05, 1.00]      # vertical axis, handle height above the floor
    phi_deg: [60.0, 290.0]        # grip rotation (bevel gear), planar-chain angle phi
    # |Y| adjustment range of each handle plane: a per-patient setup puts the plane through the
    # patient's shoulder (|Y| = half_shoulder_width_m), so the arm moves in the sagittal plane.
    lateral_range_m: [0.15, 0.25]
    carriage_x_mass_kg: 6.0
    carriage_z_mass_kg: 4.0
    grip_mass_kg: 0.8
    grip_radius_m: 0.016
  knee_pad:
    # Each knee pad is belt-coupled to the OTHER side's handle X drive (in crawling the
    # contralateral knee moves with a hand): left knee <- right handle, right knee <- left handle.
    belt_ratio: 0.5               # knee pad travel per handle travel
    coupling: contralateral
    travel_x_m: [0.15, 0.65]
    home_x_m: 0.40                # knee pad X when its handle is at handle_home_x_m
    handle_home_x_m: 1.20
    height_above_frame_m: 0.10
    mass_kg: 3.0
  tail:
    # Lateral-bend stage under the pelvis and legs, rotating about the vertical axis.
    bend_deg: [-15.0, 15.0]
    pivot_x_m: 0.60
    gear_ratio: 60.0              # stepper revolutions per stage revolution (worm gear)
    stage_mass_kg: 10.0
    stage_inertia_kgm2: 1.2       # about the bend axis, with the patient's legs
  drives:
    # Servo drives: rotary motor, position loop inside the drive, torque and speed limits.
    # transmission_per_rev: load travel per motor revolution, in m for a linear axis (ball
    # screw lead) and in rad for a rotary one (2*pi / gear ratio).
    handle_x:
      transmission_per_rev: 0.010
      kind: linear
      peak_torque_Nm: 2.4
      rated_torque_Nm: 1.27
      max_speed_rpm: 3000.0
      encoder_counts_per_rev: 131072
      rotor_inertia_kgm2: 1.5e-4
      coulomb_friction_Nm: 0.05
      viscous_friction_Nms: 2.0e-4
    handle_z:
      transmission_per_rev: 0.010
      kind: linear
      peak_torque_Nm: 2.4
      rated_torque_Nm: 1.27
      max_speed_rpm: 3000.0
      encoder_counts_per_rev: 131072
      rotor_inertia_kgm2: 1.5e-4
      coulomb_friction_Nm: 0.05
      viscous_friction_Nms: 2.0e-4
    handle_phi:
      transmission_per_rev: 0.12566370614359174   # 2*pi / 50 (50:1 bevel gearbox)
      kind: rotary
      peak_torque_Nm: 1.3
      rated_torque_Nm: 0.64
      max_speed_rpm: 3000.0
      encoder_counts_per_rev: 131072
      rotor_inertia_kgm2: 4.0e-5
      coulomb_friction_Nm: 0.02
      viscous_friction_Nms: 1.0e-4
  setup_axes:
    # Linear actuators with an internal position loop; force and speed limits at the load.
    bed_lift: {max_speed_m_s: 0.02, max_force_N: 4000.0, resolution_m: 1.0e-4}
    support_height: {max_speed_m_s: 0.01, max_force_N: 2000.0, resolution_m: 1.0e-4}
    support_fore_aft: {max_speed_m_s: 0.02, max_force_N: 1000.0, resolution_m: 1.0e-4}
  stepper:
    steps_per_rev: 200
    microsteps: 16
    max_step_rate_hz: 20000.0     # microsteps per second
    max_accel_hz_s: 40000.0       # microsteps per second squared
    pull_out_torque_Nm: 2.2       # at the motor shaft
    holding_torque_Nm: 2.5
    rotor_inertia_kgm2: 4.8e-5
  sensors:
    handle_force_range_N: 500.0
    handle_force_resolution_N: 0.1
    handle_force_noise_N: 0.2     # standard deviation, when noise is enabled
    handle_torque_range_Nm: 50.0
    handle_torque_resolution_Nm: 0.01

# The default patient: the paper's MATLAB model (section A.3), consistent with the
# 90th-percentile adult man of GB/T 10000-1988. Other patients live in assets/patients/.
patient:
  name: male-p90-paper
  description: The paper's simulated patient (90th-percentile Chinese adult man)
  sources:
    - "Paper section 2 (Robotics Toolbox links): abdomen-shoulder 45 cm, half shoulder width 19.85 cm, upper arm 33.3 cm, forearm 25.3 cm."
    - "GB/T 10000-1988 Human dimensions of Chinese adults, men 18-60 y, P90: stature 1754 mm, mass 70 kg, hand length 193 mm, thigh 496 mm, calf 396 mm (transcribed from secondary ergonomics tables; not checked against the standard's own text)."
    - "Segment mass fractions, centre-of-mass and gyration ratios: Winter D.A., Biomechanics and Motor Control of Human Movement, 4th ed., 2009, Table 4.1 (after Dempster 1955)."
  stature_m: 1.754
  body_mass_kg: 70.0
  abdomen_to_shoulder_m: 0.45
  half_shoulder_width_m: 0.1985
  upper_arm_m: 0.333
  forearm_m: 0.253
  hand_m: 0.193
  # The bench's l4: wrist axis to the grip axis, taken as 0.4 x hand length (a power grip holds
  # a cylindrical handle across the middle of the palm). The paper used a hand frame of no length.
  wrist_to_grip_m: 0.0772
  thigh_m: 0.496
  shank_m: 0.396
  segments:
    # fraction of body mass, centre of mass from the proximal joint and radius of gyration about
    # the centre of mass, both as fractions of the segment length (Winter 2009, Table 4.1).
    upper_arm: {mass_fraction: 0.028, com_fraction: 0.436, gyration_fraction: 0.322}
    forearm: {mass_fraction: 0.016, com_fraction: 0.430, gyration_fraction: 0.303}
    hand: {mass_fraction: 0.006, com_fraction: 0.506, gyration_fraction: 0.297}
    thigh: {mass_fraction: 0.100, com_fraction: 0.433, gyration_fraction: 0.323}
    shank: {mass_fraction: 0.0465, com_fraction: 0.433, gyration_fraction: 0.302}
  # Passive joint limits of the patient in the planar-chain convention (wider than the machine's
  # training ranges, so the machine, not the anatomy, bounds a healthy session).
  joint_limits_deg:
    shoulder: [0.0, 200.0]
    elbow: [0.0, 145.0]
    wrist: [-70.0, 80.0]
  joint_damping_Nms_per_rad:
    shoulder: 0.8
    elbow: 0.5
    wrist: 0.2
  # The realistic patient model (make_plant(..., patient_model="realistic"), or model: realistic
  # here): the shoulder girdle moves with the arm, the hand shifts on the grip, and each joint
  # resists being taken past its anatomical range (joint_limits_deg above). See README, "Patient
  # model". The rigid model (the default) uses none of this.
  realistic:
    shoulder_girdle:
      source: >-
        Shoulder rhythm: the clavicle regressions of de Groot J.H., Brand R. (2001), A
        three-dimensional regression model of the shoulder rhythm, Clin. Biomech. 16(9):735-743
        (clavicle angle = constant + per_plane * plane of elevation + per_elevation * humerus
        elevation + per_rest * rest angle, degrees; coefficients transcribed from a public
        implementation of the model, not checked against the paper's table). The glenohumeral
        centre is taken at the end of a rigid lever sc_to_gh_m from the sternoclavicular joint,
        turned by the two clavicle angles; the scapula's rotation about the acromioclavicular joint
        and the medial-lateral component are left out (the handle plane is fixed). The lever (half
        shoulder width less 2.5 cm for the sternum), the girdle's mass, stiffness and damping are the
        bench's assumptions: 20 kN/m lets the shoulder give 5 mm to a 100 N push.
      sc_to_gh_m: 0.1735
      plane_of_elevation_deg: 90.0     # forward flexion (0: abduction in the frontal plane)
      reference_elevation_deg: 90.0    # abdomen_to_shoulder_m holds with the arm hanging to the floor
      clavicle_protraction: {constant_deg: -4.983, per_plane: 0.120, per_elevation: -0.242, per_rest: 0.851, rest_deg: -28.573}
      clavicle_elevation: {constant_deg: 3.917, per_plane: -0.046, per_elevation: 0.123, per_rest: 0.493, rest_deg: 11.680}
      mass_kg: 0.3
      stiffness_N_per_m: 20000.0
      damping_Ns_per_m: 250.0
      # The regression is of active elevation; the machine moves a relaxed arm, and the scapula and
      # clavicle move less in passive than in active elevation (Ebaugh D.D., McClure P.W., Karduna
      # A.R. (2005), Clin. Biomech. 20(7):700-709). The share is the bench's fit, not that paper's
      # figure: 0.2 of the published excursion puts paper_validation's IK error (about 2.5 deg) at the
      # paper's anchor (at most 3 deg); the full rhythm (1.0) gives about 8 deg.
      passive_fraction: 0.2
    grip:
      basis: >-
        Bench assumption, not a measured value: a firm power grip lets the hand slide about 5 mm on
        the handle under a 50 N pull (the soft tissue of palm and fingers), damped at about 0.7 of
        critical with the hand's mass.
      stiffness_N_per_m: 10000.0
      damping_Ns_per_m: 90.0
    passive_moments:
      source: >-
        Form: the double-exponential passive elastic moment of Riener R., Edrich T. (1999),
        Identification of passive elastic joint moments in the lower extremities, J. Biomech.
        32(5):539-544, written one joint at a time about its anatomical range [lo, hi] =
        joint_limits_deg: M = k1 exp(-k2 (q - lo)) - k3 exp(-k4 (hi - q)). Parameters: the bench's
        assumptions, not fitted to upper-limb data: k1 (k3) is the moment at the range's end and it
        rises e-fold every 1/k2 (1/k4) rad beyond it (elbow: 1 N m at the end, 8 N m 10 deg past it);
        inside the range it is a few mN m.
      shoulder: {k1_Nm: 1.5, k2_per_rad: 10.0, k3_Nm: 1.5, k4_per_rad: 10.0}
      elbow: {k1_Nm: 1.0, k2_per_rad: 12.0, k3_Nm: 1.0, k4_per_rad: 12.0}
      wrist: {k1_Nm: 0.5, k2_per_rad: 15.0, k3_Nm: 0.5, k4_per_rad: 15.0}
