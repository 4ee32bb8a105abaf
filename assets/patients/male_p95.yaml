# yaml-language-server: $schema=../../bench/schemas/patient.schema.json
# Patient file: replaces the patient section of assets/device.yaml (bench run ... --patient male_p95).
name: male_p95
description: 95th-percentile Chinese adult man (18-60 y)
sources:
  - "GB/T 10000-1988 Human dimensions of Chinese adults, men 18-60 y, P95: stature 1775 mm, mass 75 kg, upper arm 338 mm, forearm 258 mm, hand length 196 mm, shoulder breadth 403 mm, thigh 505 mm, calf 403 mm (transcribed from secondary ergonomics tables; not checked against the standard's own text)."
  - "abdomen_to_shoulder_m: the paper's 45 cm for the P90 man (stature 1754 mm) scaled by stature; the standard has no such measure."
  - "wrist_to_grip_m: 0.4 x hand length, the bench's grip assumption (see assets/device.yaml)."
  - "Segment fractions: Winter D.A., Biomechanics and Motor Control of Human Movement, 4th ed., 2009, Table 4.1 (after Dempster 1955)."
stature_m: 1.775
body_mass_kg: 75.0
abdomen_to_shoulder_m: 0.4554
half_shoulder_width_m: 0.2015
upper_arm_m: 0.338
forearm_m: 0.258
hand_m: 0.196
wrist_to_grip_m: 0.0784
thigh_m: 0.505
shank_m: 0.403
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
  shoulder: 0.85
  elbow: 0.55
  wrist: 0.22
