# yaml-language-server: $schema=../../bench/schemas/patient.schema.json
# Patient file: replaces the patient section of assets/device.yaml (bench run ... --patient female_p05).
name: female_p05
description: 5th-percentile Chinese adult woman (18-55 y)
sources:
  - "GB/T 10000-1988 Human dimensions of Chinese adults, women 18-55 y, P5: stature 1484 mm, mass 42 kg, upper arm 262 mm, forearm 193 mm, hand length 159 mm, shoulder breadth 320 mm, thigh 402 mm, calf 313 mm (transcribed from secondary ergonomics tables; not checked against the standard's own text)."
  - "abdomen_to_shoulder_m: the paper's 45 cm for the P90 man (stature 1754 mm) scaled by stature; the standard has no such measure."
  - "wrist_to_grip_m: 0.4 x hand length, the bench's grip assumption (see assets/device.yaml)."
  - "Segment fractions: Winter D.A., Biomechanics and Motor Control of Human Movement, 4th ed., 2009, Table 4.1 (after Dempster 1955)."
stature_m: 1.484
body_mass_kg: 42.0
abdomen_to_shoulder_m: 0.3807
half_shoulder_width_m: 0.1600
upper_arm_m: 0.262
forearm_m: 0.193
hand_m: 0.159
wrist_to_grip_m: 0.0636
thigh_m: 0.402
shank_m: 0.313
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
  shoulder: 0.6
  elbow: 0.4
  wrist: 0.15
