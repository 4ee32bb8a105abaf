# yaml-language-server: $schema=../../bench/schemas/patient.schema.json
# Patient file: replaces the patient section of assets/device.yaml (bench run ... --patient male_p50).
name: male_p50
description: 50th-percentile Chinese adult man (18-60 y)
sources:
  - "GB/T 10000-1988 Human dimensions of Chinese adults, men 18-60 y, P50: stature 1678 mm, mass 59 kg, upper arm 313 mm, forearm 237 mm, hand length 183 mm, shoulder breadth 375 mm, thigh 465 mm, calf 369 mm (transcribed from secondary ergonomics tables; not checked against the standard's own text)."
  - "abdomen_to_shoulder_m: the paper's 45 cm for the P90 man (stature 1754 mm) scaled by stature; the standard has no such measure."
  - "wrist_to_grip_m: 0.4 x hand length, the bench's grip assumption (see assets/device.yaml)."
  - "Segment fractions: Winter D.A., Biomechanics and Motor Control of Human Movement, 4th ed., 2009, Table 4.1 (after Dempster 1955)."
stature_m: 1.678
body_mass_kg: 59.0
abdomen_to_shoulder_m: 0.4305
half_shoulder_width_m: 0.1875
upper_arm_m: 0.313
forearm_m: 0.237
hand_m: 0.183
wrist_to_grip_m: 0.0732
thigh_m: 0.465
shank_m: 0.369
segments:
  # Winter D.A. 2009, Table 4.1 (after Dempster 1955): mass fraction of body mass; centre of
  # mass from the proximal joint and radius of gyration about it, as fractions of segment length.
  upper_arm: {mass_fraction: 0.028, com_fraction: 0.436, gyration_fraction: 0.322}
  forearm: {mass_fraction: 0.016, com_fraction: 0.430, gyration_fraction: 0.303}
  hand: {mass_fraction: 0.006, com_fraction: 0.506, gyration_fraction: 0.297}
  thigh: {mass_fraction: 0.100, com_fraction: 0.433, gyration_fraction: 0.323}
  shank: {mass_fraction: 0.0465, com_fraction: 0.433, gyration_fraction: 0.302}
joint_limits_deg:
  # planar-chain convention (see assets/device.yaml); wider than the machine's Table 1 ranges;
  # the anatomical range of the realistic model's passive joint moments
  shoulder: [0.0, 200.0]
  elbow: [0.0, 145.0]
  wrist: [-70.0, 80.0]
joint_damping_Nms_per_rad:
  shoulder: 0.75
  elbow: 0.45
  wrist: 0.18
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
    sc_to_gh_m: 0.1625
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
