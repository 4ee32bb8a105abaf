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
  # planar-chain convention (see assets/device.yaml); wider than the machine's Table 1 ranges
  shoulder: [0.0, 200.0]
  elbow: [0.0, 145.0]
  wrist: [-70.0, 80.0]
joint_damping_Nms_per_rad:
  shoulder: 0.75
  elbow: 0.45
  wrist: 0.18
