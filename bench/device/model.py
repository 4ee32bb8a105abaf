"""Typed, immutable view of the device description (SI units, radians)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

JOINTS = ("shoulder", "elbow", "wrist")


@dataclass(frozen=True)
class Range:
    """A closed interval [min, max] in SI units."""

    min: float
    max: float

    @property
    def span(self) -> float:
        return self.max - self.min

    @property
    def centre(self) -> float:
        return 0.5 * (self.min + self.max)

    def contains(self, value: float, tol: float = 0.0) -> bool:
        return bool(self.min - tol <= value <= self.max + tol)

    def clip(self, value: float) -> float:
        return float(min(max(value, self.min), self.max))


@dataclass(frozen=True)
class JointRanges:
    shoulder: Range
    elbow: Range
    wrist: Range

    def as_tuple(self) -> tuple[Range, Range, Range]:
        return (self.shoulder, self.elbow, self.wrist)


@dataclass(frozen=True)
class JointValues:
    shoulder: float
    elbow: float
    wrist: float

    def as_tuple(self) -> tuple[float, float, float]:
        return (self.shoulder, self.elbow, self.wrist)


@dataclass(frozen=True)
class DHLink:
    """One row of a modified (Craig) DH table: T = RotX(alpha) TransX(a) RotZ(theta) TransZ(d)."""

    a: float
    alpha: float
    d: float
    theta_offset: float = 0.0
    revolute: bool = True


@dataclass(frozen=True)
class ArmModel:
    """The paper's planar upper-limb chain: base (abdomen) -> shoulder -> elbow -> wrist -> grip.

    ``l1`` abdomen to shoulder, ``l2`` upper arm, ``l3`` forearm, ``l4`` wrist to grip, in metres;
    ``ranges`` are the machine's training ranges (paper Table 1) in radians.
    """

    l1: float
    l2: float
    l3: float
    l4: float
    ranges: JointRanges

    @property
    def lengths(self) -> tuple[float, float, float, float]:
        return (self.l1, self.l2, self.l3, self.l4)

    @property
    def q_min(self) -> np.ndarray:
        return np.array([r.min for r in self.ranges.as_tuple()])

    @property
    def q_max(self) -> np.ndarray:
        return np.array([r.max for r in self.ranges.as_tuple()])

    @property
    def dh(self) -> tuple[DHLink, ...]:
        """Table 1 as modified-DH rows; the last row is the fixed handle frame."""
        return (
            DHLink(self.l1, 0.0, 0.0),
            DHLink(self.l2, 0.0, 0.0),
            DHLink(self.l3, 0.0, 0.0),
            DHLink(self.l4, 0.0, 0.0, revolute=False),
        )


@dataclass(frozen=True)
class CrawlSpec:
    """The eq. 4 crawl trajectory's form and the bench's zero offsets (radians, seconds)."""

    periods_s: tuple[float, float, float]
    amplitudes_rad: tuple[float, float, float]
    waves: tuple[str, str, str]
    offsets_rad: tuple[float, float, float]
    default_amplitude_scale: float


@dataclass(frozen=True)
class Segment:
    mass_fraction: float
    com_fraction: float
    gyration_fraction: float


@dataclass(frozen=True)
class Segments:
    upper_arm: Segment
    forearm: Segment
    hand: Segment
    thigh: Segment
    shank: Segment


@dataclass(frozen=True)
class ClavicleRegression:
    """One clavicle angle as a linear regression on the humerus orientation (de Groot & Brand
    2001): constant + per_plane * plane + per_elevation * elevation + per_rest * rest, where rest
    is the clavicle's own angle with the arm at rest (angles in radians, gains in rad/rad)."""

    constant_rad: float
    per_plane: float
    per_elevation: float
    per_rest: float
    rest_rad: float

    def at(self, plane_rad: float, elevation_rad: float) -> float:
        return (
            self.constant_rad
            + self.per_plane * plane_rad
            + self.per_elevation * elevation_rad
            + self.per_rest * self.rest_rad
        )


@dataclass(frozen=True)
class ShoulderGirdle:
    """The glenohumeral centre on a rigid lever from the sternoclavicular joint, turned by the
    clavicle's protraction and elevation as the arm elevates (the shoulder rhythm), held there
    by a stiff spring-damper (the girdle's compliance)."""

    source: str
    sc_to_gh_m: float  # sternoclavicular joint to glenohumeral centre
    plane_of_elevation_rad: float  # the humerus's plane of elevation (90 deg: forward flexion)
    reference_elevation_rad: float  # the arm posture at which abdomen_to_shoulder_m holds
    clavicle_protraction: ClavicleRegression  # about the thorax's vertical axis (+: forward)
    clavicle_elevation: ClavicleRegression  # then up out of the transverse plane (+: up)
    mass_kg: float  # the moving part of the girdle (carried by the spring)
    stiffness_N_per_m: float
    damping_Ns_per_m: float
    #: the share of the rhythm's excursion (measured in active elevation) that the relaxed arm
    #: of a patient moved by the machine shows (1: the regression as published)
    passive_fraction: float = 1.0


@dataclass(frozen=True)
class GripCompliance:
    """The hand on the grip: a stiff spring and damper in the handle plane."""

    basis: str
    stiffness_N_per_m: float
    damping_Ns_per_m: float


@dataclass(frozen=True)
class PassiveMoment:
    """Passive elastic moment of one joint about its anatomical range [lo, hi] (a double
    exponential): M(q) = k1 exp(-k2 (q - lo)) - k3 exp(-k4 (hi - q)), N m, + raises q."""

    k1_Nm: float
    k2_per_rad: float
    k3_Nm: float
    k4_per_rad: float

    def at(self, q: float, lo: float, hi: float) -> float:
        return self.k1_Nm * math.exp(-self.k2_per_rad * (q - lo)) - self.k3_Nm * math.exp(
            -self.k4_per_rad * (hi - q)
        )


@dataclass(frozen=True)
class PassiveMoments:
    source: str
    shoulder: PassiveMoment
    elbow: PassiveMoment
    wrist: PassiveMoment

    def as_tuple(self) -> tuple[PassiveMoment, PassiveMoment, PassiveMoment]:
        return (self.shoulder, self.elbow, self.wrist)


@dataclass(frozen=True)
class RealisticPatient:
    """What the realistic patient model adds to the rigid chain (see bench.plant.person)."""

    shoulder_girdle: ShoulderGirdle
    grip: GripCompliance
    passive_moments: PassiveMoments


PATIENT_MODELS = ("rigid", "realistic")


@dataclass(frozen=True)
class Patient:
    name: str
    description: str
    sources: tuple[str, ...]
    stature_m: float
    body_mass_kg: float
    abdomen_to_shoulder_m: float
    half_shoulder_width_m: float
    upper_arm_m: float
    forearm_m: float
    hand_m: float
    wrist_to_grip_m: float
    thigh_m: float
    shank_m: float
    segments: Segments
    joint_limits_rad: JointRanges
    joint_damping_Nms_per_rad: JointValues
    # the anatomical range of each joint is joint_limits_rad; the realistic model's parameters
    realistic: RealisticPatient | None = None
    model: str = "rigid"  # the plant's default patient model for this patient (PATIENT_MODELS)

    def segment_mass_kg(self, segment: str) -> float:
        seg: Segment = getattr(self.segments, segment)
        return seg.mass_fraction * self.body_mass_kg


@dataclass(frozen=True)
class Kinematics:
    joint_ranges_rad: JointRanges
    ergonomic_ranges_rad: ErgonomicRanges


@dataclass(frozen=True)
class ErgonomicRanges:
    shoulder: Range
    elbow: Range


@dataclass(frozen=True)
class Bed:
    length_m: float
    width_m: float
    frame_mass_kg: float
    lift_m: Range
    lift_default_m: float


@dataclass(frozen=True)
class AbdominalSupport:
    height_m: Range
    height_default_m: float
    pivot_offset_m: float
    fore_aft_m: Range
    fore_aft_default_m: float
    mass_kg: float


@dataclass(frozen=True)
class Handle:
    travel_x_m: Range
    travel_z_m: Range
    phi_rad: Range
    lateral_range_m: Range  # |Y| of a handle plane, set per patient to the half shoulder width
    carriage_x_mass_kg: float
    carriage_z_mass_kg: float
    grip_mass_kg: float
    grip_radius_m: float


@dataclass(frozen=True)
class KneePad:
    belt_ratio: float
    coupling: str
    travel_x_m: Range
    home_x_m: float
    handle_home_x_m: float
    height_above_frame_m: float
    mass_kg: float


@dataclass(frozen=True)
class Tail:
    bend_rad: Range
    pivot_x_m: float
    gear_ratio: float
    stage_mass_kg: float
    stage_inertia_kgm2: float


@dataclass(frozen=True)
class ServoDrive:
    transmission_per_rev: float
    kind: str
    peak_torque_Nm: float
    rated_torque_Nm: float
    max_speed_rpm: float
    encoder_counts_per_rev: int
    rotor_inertia_kgm2: float
    coulomb_friction_Nm: float
    viscous_friction_Nms: float


@dataclass(frozen=True)
class Drives:
    handle_x: ServoDrive
    handle_z: ServoDrive
    handle_phi: ServoDrive


@dataclass(frozen=True)
class SetupAxis:
    max_speed_m_s: float
    max_force_N: float
    resolution_m: float


@dataclass(frozen=True)
class SetupAxes:
    bed_lift: SetupAxis
    support_height: SetupAxis
    support_fore_aft: SetupAxis


@dataclass(frozen=True)
class Stepper:
    steps_per_rev: int
    microsteps: int
    max_step_rate_hz: float
    max_accel_hz_s: float
    pull_out_torque_Nm: float
    holding_torque_Nm: float
    rotor_inertia_kgm2: float


@dataclass(frozen=True)
class Sensors:
    handle_force_range_N: float
    handle_force_resolution_N: float
    handle_force_noise_N: float
    handle_torque_range_Nm: float
    handle_torque_resolution_Nm: float


@dataclass(frozen=True)
class Machine:
    bed: Bed
    abdominal_support: AbdominalSupport
    handle: Handle
    knee_pad: KneePad
    tail: Tail
    drives: Drives
    setup_axes: SetupAxes
    stepper: Stepper
    sensors: Sensors


@dataclass(frozen=True)
class Device:
    """The whole device description with the patient it was loaded with."""

    name: str
    description: str
    kinematics: Kinematics
    trajectory: CrawlSpec
    machine: Machine
    patient: Patient
    path: str = ""
    patient_path: str = ""

    @property
    def arm(self) -> ArmModel:
        """The paper's planar chain for this patient, bounded by the machine's Table 1 ranges."""
        p = self.patient
        return ArmModel(
            l1=p.abdomen_to_shoulder_m,
            l2=p.upper_arm_m,
            l3=p.forearm_m,
            l4=p.wrist_to_grip_m,
            ranges=self.kinematics.joint_ranges_rad,
        )
