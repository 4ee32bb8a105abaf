"""The machine and patient as a tree of links and joints, derived from the device description.

This is the one place that turns device/patient numbers into geometry. The URDF generator
(:mod:`bench.plant.urdf`) renders it, the PyBullet plant reads joint names and frames from it,
and the URDF consistency check compares a URDF against it.

Frames follow assets/device.yaml: machine frame M (X headward, Y to the patient's left, Z up).
Each handle mechanism stands in the plane |Y| = patient.half_shoulder_width_m (a per-patient
setup inside machine.handle.lateral_range_m), so the arm chain is planar. The arm hangs from
the handle: grip -> hand (rigid) -> wrist -> forearm -> elbow -> upper arm; the loop is closed at
the shoulder by a point-to-point (ball) constraint to the trunk (DEVICE.md part C).
The wrist and elbow joints turn about -Y, so their joint values are the planar-chain angles
q3 and q2 of bench.kinematics; the grip joint turns about +Y, so its value is phi.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from bench.device.axes import SIDES
from bench.device.model import PATIENT_MODELS, Device, Range, ServoDrive, SetupAxis
from bench.errors import PlantError

GRAVITY_M_S2 = 9.81

# Winter D.A. 2009, Table 4.1: head+neck 0.081, thorax+abdomen 0.355, pelvis 0.142 of body mass.
# The patient file lists arm and leg segments only; the rest of the body is split between the
# abdominal support (head, thorax, abdomen) and the tail stage (pelvis) in Winter's proportion.
TRUNK_ON_SUPPORT_FRACTION = (0.081 + 0.355) / (0.081 + 0.355 + 0.142)
SUPPORT_SLED_MASS_FRACTION = 0.25  # of machine.abdominal_support.mass_kg; the rest is the pad
SEGMENT_RADIUS_FRACTION = 0.15  # limb segment radius / length, for axial inertia and visuals
KNEE_PAD_Y_FRACTION = 0.25  # |Y| of a knee pad as a fraction of the bed width
PAD_THICKNESS_M = 0.08  # abdominal support pad
TRUNK_HALF_THICKNESS_M = 0.10  # the trunk's half depth: the chain base is its mid-plane
# the wrist and elbow turn about -Y, so their joint values are the chain's q3 and q2
PATIENT_HINGE_AXIS = (0.0, -1.0, 0.0)
# the realistic patient's slides (bench.plant.person), URDF travel each way
GIRDLE_TRAVEL_M = 0.08
SHIFT_TRAVEL_M = 0.03
SLIDE_LINK_MASS_FRACTION = 0.05  # the link between the hand's two slides, of the hand's mass


@dataclass(frozen=True)
class Inertial:
    mass: float
    com: tuple[float, float, float]
    ixx: float
    iyy: float
    izz: float


@dataclass(frozen=True)
class Visual:
    shape: str  # "box" (size = x, y, z), "cylinder" (radius, length; along z), "sphere" (radius,)
    size: tuple[float, ...]
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    material: str = "steel"


@dataclass(frozen=True)
class LinkSpec:
    name: str
    inertial: Inertial | None  # None: the fixed base
    visuals: tuple[Visual, ...]


@dataclass(frozen=True)
class JointSpec:
    name: str
    type: str  # "prismatic", "revolute" or "fixed"
    parent: str
    child: str
    xyz: tuple[float, float, float]
    axis: tuple[float, float, float] = (1.0, 0.0, 0.0)
    lower: float = 0.0
    upper: float = 0.0
    effort: float = 0.0
    velocity: float = 0.0
    damping: float = 0.0


@dataclass(frozen=True)
class Layout:
    """Links and joints in tree order, and the shoulder constraints that close the arm loops."""

    name: str
    links: tuple[LinkSpec, ...]
    joints: tuple[JointSpec, ...]
    # per side: shoulder point in the trunk link frame and in the upper-arm link frame
    shoulder_in_trunk: dict[str, tuple[float, float, float]]
    shoulder_in_upper_arm: dict[str, tuple[float, float, float]]
    handle_plane_y: dict[str, float]

    def joint(self, name: str) -> JointSpec:
        for j in self.joints:
            if j.name == name:
                return j
        raise PlantError(f"layout has no joint '{name}'")

    def link(self, name: str) -> LinkSpec:
        for lk in self.links:
            if lk.name == name:
                return lk
        raise PlantError(f"layout has no link '{name}'")


MATERIALS = {
    "steel": (0.55, 0.57, 0.60, 1.0),
    "frame": (0.25, 0.30, 0.38, 1.0),
    "pad": (0.15, 0.35, 0.65, 1.0),
    "drive": (0.90, 0.55, 0.10, 1.0),
    "grip": (0.10, 0.10, 0.10, 1.0),
    "skin": (0.93, 0.76, 0.62, 1.0),
    "cloth": (0.35, 0.55, 0.45, 1.0),
}


def drive_ratio(drive: ServoDrive) -> float:
    """Motor radians per load unit (m or rad): load effort = motor torque * ratio."""
    return 2.0 * math.pi / drive.transmission_per_rev


def reflected_inertia(drive: ServoDrive) -> float:
    """The rotor inertia seen at the load (kg for a linear axis, kg m^2 for a rotary one)."""
    return drive.rotor_inertia_kgm2 * drive_ratio(drive) ** 2


def servo_effort_limit(drive: ServoDrive) -> float:
    return drive.peak_torque_Nm * drive_ratio(drive)


def servo_speed_limit(drive: ServoDrive) -> float:
    return drive.max_speed_rpm / 60.0 * drive.transmission_per_rev


def stepper_reflected_inertia(device: Device) -> float:
    m = device.machine
    return m.stepper.rotor_inertia_kgm2 * m.tail.gear_ratio**2


def _box_inertial(
    mass: float, size: tuple[float, float, float], com: tuple[float, float, float]
) -> Inertial:
    x, y, z = size
    return Inertial(
        mass,
        com,
        mass * (y * y + z * z) / 12.0,
        mass * (x * x + z * z) / 12.0,
        mass * (x * x + y * y) / 12.0,
    )


def _segment_inertial(
    mass: float, length: float, com_frac: float, gyr_frac: float, sign: float
) -> Inertial:
    """A limb segment along the link's x axis; ``sign`` -1 puts it on the negative x side."""
    k = gyr_frac * length
    r = SEGMENT_RADIUS_FRACTION * length
    com_x = sign * com_frac * length
    return Inertial(mass, (com_x, 0.0, 0.0), 0.5 * mass * r * r, mass * k * k, mass * k * k)


def _rod_x(x0: float, x1: float, radius: float, material: str) -> Visual:
    """A cylinder along the link's x axis from x0 to x1."""
    return Visual(
        "cylinder",
        (radius, abs(x1 - x0)),
        (0.5 * (x0 + x1), 0.0, 0.0),
        (0.0, math.pi / 2, 0.0),
        material,
    )


def _bed_frame_visuals(length: float, width: float, tail_x: float) -> tuple[Visual, ...]:
    """Side rails and cross members: the middle stays open for the arms reaching the handles."""
    t = 0.08
    rails = tuple(
        Visual(
            "box",
            (length, t, t),
            (0.5 * length, sy * (0.5 * width - 0.5 * t), -0.5 * t),
            material="frame",
        )
        for sy in (1.0, -1.0)
    )
    cross = tuple(
        Visual("box", (t, width, t), (x, 0.0, -0.5 * t), material="frame")
        for x in (0.5 * t, tail_x, length - 0.5 * t)
    )
    return rails + cross


def handle_plane_y(device: Device) -> float:
    """|Y| of the handle planes for this patient; raises when the machine cannot be set so."""
    hsw = device.patient.half_shoulder_width_m
    rng = device.machine.handle.lateral_range_m
    if not rng.contains(hsw, tol=1e-12):
        raise PlantError(
            f"patient {device.patient.name}: half_shoulder_width_m {hsw:g} outside the handle "
            f"lateral_range_m [{rng.min:g}, {rng.max:g}] of {device.name}"
        )
    return hsw


def slide(
    name: str,
    parent: str,
    child: str,
    xyz: tuple[float, float, float],
    axis: tuple[float, float, float],
    travel: Range,
    effort: float,
    speed: float,
) -> JointSpec:
    """A prismatic joint moving ``child`` along ``axis`` within ``travel`` (m)."""
    return JointSpec(
        name, "prismatic", parent, child, xyz, axis, travel.min, travel.max, effort, speed
    )


def hinge(
    name: str,
    parent: str,
    child: str,
    xyz: tuple[float, float, float],
    axis: tuple[float, float, float],
    travel: Range,
    effort: float = 0.0,
    speed: float = 0.0,
    damping: float = 0.0,
) -> JointSpec:
    """A revolute joint turning ``child`` about ``axis`` within ``travel`` (rad); a patient's
    joint has no effort or speed limit, only its ``damping``."""
    return JointSpec(
        name, "revolute", parent, child, xyz, axis, travel.min, travel.max, effort, speed, damping
    )


def fixed(name: str, parent: str, child: str, xyz: tuple[float, float, float]) -> JointSpec:
    return JointSpec(name, "fixed", parent, child, xyz)


class _Tree:
    """Links and joints in tree order, as the section builders add them."""

    def __init__(self) -> None:
        self.links: list[LinkSpec] = []
        self.joints: list[JointSpec] = []

    def add(self, link: LinkSpec, joint: JointSpec | None = None) -> None:
        self.links.append(link)
        if joint is not None:
            self.joints.append(joint)


@dataclass(frozen=True)
class _BodyMasses:
    """The patient's mass outside the limbs, split between the support and the tail stage."""

    trunk: float  # on the abdominal support (head, thorax, abdomen)
    pelvis: float  # on the tail stage
    leg: float  # one leg (thigh + shank)


def _body_masses(device: Device) -> _BodyMasses:
    p = device.patient
    arm_mass = sum(p.segment_mass_kg(s) for s in ("upper_arm", "forearm", "hand"))
    leg_mass = p.segment_mass_kg("thigh") + p.segment_mass_kg("shank")
    rest_mass = p.body_mass_kg - 2.0 * arm_mass - 2.0 * leg_mass
    if rest_mass <= 0.0:
        raise PlantError(f"patient {p.name}: segment mass fractions leave no trunk mass")
    trunk_mass = TRUNK_ON_SUPPORT_FRACTION * rest_mass
    return _BodyMasses(trunk_mass, rest_mass - trunk_mass, leg_mass)


def build_layout(device: Device, patient_model: str = "rigid") -> Layout:
    """The whole tree for ``device`` and its patient (machine and patient together).

    ``patient_model`` "realistic" adds the shoulder girdle's slides to the trunk and the hand's
    slides on the grip (bench.plant.person); "rigid" is the chain the firmware is told about.
    """
    if patient_model not in PATIENT_MODELS:
        raise PlantError(
            f"unknown patient model '{patient_model}' (models: {', '.join(PATIENT_MODELS)})"
        )
    realistic = patient_model == "realistic"
    real = device.patient.realistic
    if realistic and real is None:
        raise PlantError(
            f"patient {device.patient.name} ({device.patient_path}): the realistic model needs "
            "the patient's 'realistic' section"
        )
    y_plane = handle_plane_y(device)
    masses = _body_masses(device)
    tree = _Tree()
    tree.add(_machine_base(device, y_plane))
    _add_bed_lift(tree, device)
    _add_abdominal_support(tree, device)
    girdle_mass = real.shoulder_girdle.mass_kg if realistic and real is not None else 0.0
    _add_trunk(tree, device, masses.trunk - len(SIDES) * girdle_mass)
    if realistic:
        for side, sy in zip(SIDES, (1.0, -1.0), strict=True):
            _add_girdle(tree, device, side, sy * y_plane, girdle_mass)
    _add_tail(tree, device, masses)
    shoulder_in_trunk: dict[str, tuple[float, float, float]] = {}
    shoulder_in_upper_arm: dict[str, tuple[float, float, float]] = {}
    planes: dict[str, float] = {}
    for side, sy in zip(SIDES, (1.0, -1.0), strict=True):
        y = sy * y_plane
        planes[side] = y
        _add_handle(tree, device, side, sy, y)
        _add_arm(tree, device, side, realistic)
        shoulder_in_trunk[side] = (device.patient.abdomen_to_shoulder_m, y, 0.0)
        shoulder_in_upper_arm[side] = (-device.patient.upper_arm_m, 0.0, 0.0)
    return Layout(
        name=device.name,
        links=tuple(tree.links),
        joints=tuple(tree.joints),
        shoulder_in_trunk=shoulder_in_trunk,
        shoulder_in_upper_arm=shoulder_in_upper_arm,
        handle_plane_y=planes,
    )


def _machine_base(device: Device, y_plane: float) -> LinkSpec:
    """The fixed base: floor plate, bed-lift columns and the handle rails."""
    bed, hnd = device.machine.bed, device.machine.handle
    column = (0.12, 0.12, bed.lift_m.min)
    return LinkSpec(
        "machine_base",
        None,
        (
            Visual(
                "box",
                (bed.length_m, bed.width_m, 0.04),
                (0.5 * bed.length_m, 0.0, 0.02),
                material="frame",
            ),
            Visual("box", column, (0.15, 0.0, 0.5 * bed.lift_m.min), material="frame"),
            Visual(
                "box", column, (bed.length_m - 0.15, 0.0, 0.5 * bed.lift_m.min), material="frame"
            ),
        )
        + tuple(
            Visual(
                "box",
                (hnd.travel_x_m.span + 0.2, 0.06, 0.04),
                (hnd.travel_x_m.centre, sy * y_plane, 0.06),
                material="steel",
            )
            for sy in (1.0, -1.0)
        ),
    )


def _add_bed_lift(tree: _Tree, device: Device) -> None:
    m = device.machine
    bed = m.bed
    frame_size = (bed.length_m, bed.width_m, 0.08)
    tree.add(
        LinkSpec(
            "bed_frame",
            _box_inertial(bed.frame_mass_kg, frame_size, (0.5 * bed.length_m, 0.0, -0.04)),
            _bed_frame_visuals(bed.length_m, bed.width_m, m.tail.pivot_x_m),
        ),
        _setup_slide("bed_lift", "machine_base", "bed_frame", (0.0, 0.0, 1.0), bed.lift_m, device),
    )


def _setup_slide(
    name: str,
    parent: str,
    child: str,
    axis: tuple[float, float, float],
    travel: Range,
    device: Device,
) -> JointSpec:
    """A setup axis (machine.setup_axes.<name>) at the parent's origin."""
    sa: SetupAxis = getattr(device.machine.setup_axes, name)
    return slide(name, parent, child, (0.0, 0.0, 0.0), axis, travel, sa.max_force_N,
                 sa.max_speed_m_s)  # fmt: skip


def _add_abdominal_support(tree: _Tree, device: Device) -> None:
    """Fore-aft sled, height column and pad."""
    sup = device.machine.abdominal_support
    sled_mass = SUPPORT_SLED_MASS_FRACTION * sup.mass_kg
    sled_size = (0.30, 0.40, 0.04)
    tree.add(
        LinkSpec(
            "support_sled",
            _box_inertial(sled_mass, sled_size, (0.0, 0.0, 0.02)),
            (Visual("box", sled_size, (0.0, 0.0, 0.02), material="steel"),),
        ),
        _setup_slide(
            "support_fore_aft", "bed_frame", "support_sled", (1.0, 0.0, 0.0), sup.fore_aft_m, device
        ),
    )
    pad_size = (0.35, 0.45, PAD_THICKNESS_M)
    pad_z = sup.pivot_offset_m - TRUNK_HALF_THICKNESS_M - 0.5 * PAD_THICKNESS_M
    tree.add(
        LinkSpec(
            "abdominal_support",
            _box_inertial(sup.mass_kg - sled_mass, pad_size, (0.0, 0.0, pad_z)),
            (
                Visual("box", pad_size, (0.0, 0.0, pad_z), material="pad"),
                Visual(
                    "cylinder",
                    (0.04, pad_z + sup.height_m.min),
                    (0.0, 0.0, 0.5 * (pad_z - sup.height_m.min)),
                    material="steel",
                ),
            ),
        ),
        _setup_slide(
            "support_height",
            "support_sled",
            "abdominal_support",
            (0.0, 0.0, 1.0),
            sup.height_m,
            device,
        ),
    )


def _add_trunk(tree: _Tree, device: Device, trunk_mass: float) -> None:
    """The patient's trunk resting on the support; its frame is the chain frame P's origin."""
    p = device.patient
    l1 = p.abdomen_to_shoulder_m
    trunk_size = (l1 + 0.15, 2.0 * p.half_shoulder_width_m, 2.0 * TRUNK_HALF_THICKNESS_M)
    trunk_com = (0.5 * (l1 - 0.15), 0.0, 0.0)
    head_r = 0.1
    tree.add(
        LinkSpec(
            "patient_trunk",
            _box_inertial(trunk_mass, trunk_size, trunk_com),
            (
                Visual(
                    "box",
                    (trunk_size[0], 0.85 * trunk_size[1], trunk_size[2]),
                    trunk_com,
                    material="cloth",
                ),
                Visual("sphere", (head_r,), (l1 + 0.05 + head_r, 0.0, 0.02), material="skin"),
            ),
        ),
        fixed(
            "trunk_rest",
            "abdominal_support",
            "patient_trunk",
            (0.0, 0.0, device.machine.abdominal_support.pivot_offset_m),
        ),
    )


def _add_tail(tree: _Tree, device: Device, masses: _BodyMasses) -> None:
    """The tail lateral-bend stage with the pelvis, the knee pads and the legs."""
    m, p = device.machine, device.patient
    bed, knee, tail, st = m.bed, m.knee_pad, m.tail, m.stepper
    legs = _leg_model(device, masses.leg)
    stage_izz = max(tail.stage_inertia_kgm2 - legs.attached_izz, 0.05)
    stage_izz += stepper_reflected_inertia(device)
    stage_inertial = Inertial(
        tail.stage_mass_kg, (0.0, 0.0, 0.02), 0.6 * stage_izz, 0.6 * stage_izz, stage_izz
    )
    stage_speed = st.max_step_rate_hz / (st.steps_per_rev * st.microsteps) * 2 * math.pi
    stage_speed /= tail.gear_ratio
    tree.add(
        LinkSpec(
            "tail_stage",
            stage_inertial,
            (Visual("cylinder", (0.25, 0.04), (0.0, 0.0, 0.02), material="drive"),),
        ),
        hinge(
            "tail_bend",
            "bed_frame",
            "tail_stage",
            (tail.pivot_x_m, 0.0, 0.0),
            (0.0, 0.0, 1.0),
            tail.bend_rad,
            st.holding_torque_Nm * tail.gear_ratio,
            stage_speed,
        ),
    )
    pelvis_size = (0.25, 2.0 * 0.8 * p.half_shoulder_width_m, 0.2)
    pelvis_com = (0.1, 0.0, knee.height_above_frame_m + 0.1)
    tree.add(
        LinkSpec(
            "patient_pelvis",
            _box_inertial(masses.pelvis, pelvis_size, pelvis_com),
            (Visual("box", pelvis_size, pelvis_com, material="cloth"),),
        ),
        fixed("pelvis_rest", "tail_stage", "patient_pelvis", (0.0, 0.0, 0.04)),
    )
    knee_y = KNEE_PAD_Y_FRACTION * bed.width_m
    for side, sy in zip(SIDES, (1.0, -1.0), strict=True):
        _add_knee_pad_and_leg(tree, device, side, sy * knee_y, legs)


@dataclass(frozen=True)
class _Legs:
    """One leg in the knee-pad frame (thigh headward to the hip, shank footward)."""

    mass: float
    com_x: float
    izz_own: float  # about its own centre of mass, vertical axis
    attached_izz: float  # both legs and knee pads about the bend axis, at home


def _leg_model(device: Device, leg_mass: float) -> _Legs:
    m, p = device.machine, device.patient
    seg, knee, tail = p.segments, m.knee_pad, m.tail
    pad_x_home = knee.home_x_m - tail.pivot_x_m
    knee_y = KNEE_PAD_Y_FRACTION * m.bed.width_m
    # the device's stage inertia includes the patient's legs: subtract what the tree adds
    thigh_l, shank_l = p.thigh_m, p.shank_m
    m_thigh, m_shank = p.segment_mass_kg("thigh"), p.segment_mass_kg("shank")
    # leg frame at the knee: the thigh runs headward (+x) to the hip, the shank footward (-x)
    thigh_x = (1.0 - seg.thigh.com_fraction) * thigh_l
    shank_x = -seg.shank.com_fraction * shank_l
    leg_com_x = (m_thigh * thigh_x + m_shank * shank_x) / leg_mass
    leg_izz_own = m_thigh * (
        (seg.thigh.gyration_fraction * thigh_l) ** 2 + (thigh_x - leg_com_x) ** 2
    )
    leg_izz_own += m_shank * (
        (seg.shank.gyration_fraction * shank_l) ** 2 + (shank_x - leg_com_x) ** 2
    )
    attached = 2.0 * (
        leg_izz_own
        + leg_mass * ((pad_x_home + leg_com_x) ** 2 + knee_y**2)
        + knee.mass_kg * (pad_x_home**2 + knee_y**2)
    )
    return _Legs(leg_mass, leg_com_x, leg_izz_own, attached)


def _add_knee_pad_and_leg(tree: _Tree, device: Device, side: str, y: float, legs: _Legs) -> None:
    """A knee pad carriage on the tail stage (belt-driven: its joint has the belt's limits)."""
    m, p = device.machine, device.patient
    knee, tail, drv = m.knee_pad, m.tail, m.drives
    knee_size = (0.14, 0.12, 0.05)
    tree.add(
        LinkSpec(
            f"{side}_knee_pad",
            _box_inertial(knee.mass_kg, knee_size, (0.0, 0.0, 0.0)),
            (Visual("box", knee_size, (0.0, 0.0, 0.0), material="pad"),),
        ),
        slide(
            f"{side}_knee_pad",
            "tail_stage",
            f"{side}_knee_pad",
            (-tail.pivot_x_m, y, knee.height_above_frame_m),
            (1.0, 0.0, 0.0),
            knee.travel_x_m,
            servo_effort_limit(drv.handle_x) / knee.belt_ratio,
            servo_speed_limit(drv.handle_x) * knee.belt_ratio,
        ),
    )
    thigh_l, shank_l = p.thigh_m, p.shank_m
    leg_r = SEGMENT_RADIUS_FRACTION * thigh_l * 0.6
    tree.add(
        LinkSpec(
            f"{side}_leg",
            Inertial(
                legs.mass,
                (legs.com_x, 0.0, leg_r + 0.025),
                0.5 * legs.mass * leg_r * leg_r,
                legs.izz_own,
                legs.izz_own,
            ),
            (
                Visual(
                    "cylinder",
                    (leg_r, thigh_l),
                    (0.5 * thigh_l, 0.0, leg_r + 0.025),
                    (0.0, math.pi / 2, 0.0),
                    "cloth",
                ),
                Visual(
                    "cylinder",
                    (0.8 * leg_r, shank_l),
                    (-0.5 * shank_l, 0.0, leg_r + 0.025),
                    (0.0, math.pi / 2, 0.0),
                    "skin",
                ),
            ),
        ),
        fixed(f"{side}_knee_rest", f"{side}_knee_pad", f"{side}_leg", (0.0, 0.0, 0.0)),
    )


def _add_handle(tree: _Tree, device: Device, side: str, sy: float, y: float) -> None:
    """A handle mechanism in the plane Y = ``y``: X carriage, Z carriage (mast), grip (phi)."""
    hnd, drv = device.machine.handle, device.machine.drives
    mast_h = hnd.travel_z_m.max - hnd.travel_z_m.min
    xc_mass = hnd.carriage_x_mass_kg + reflected_inertia(drv.handle_x)
    xc_size = (0.20, 0.08, 0.08)
    tree.add(
        LinkSpec(
            f"{side}_handle_x_carriage",
            _box_inertial(xc_mass, xc_size, (0.0, 0.0, 0.08)),
            (
                Visual("box", xc_size, (0.0, 0.0, 0.08), material="drive"),
                Visual(
                    "box",
                    (0.05, 0.05, mast_h),
                    (0.0, sy * 0.06, hnd.travel_z_m.centre),
                    material="steel",
                ),
            ),
        ),
        _servo_slide(side, "handle_x", "machine_base", (0.0, y, 0.0), (1.0, 0.0, 0.0), device),
    )
    zc_mass = hnd.carriage_z_mass_kg + reflected_inertia(drv.handle_z)
    zc_size = (0.10, 0.06, 0.12)
    tree.add(
        LinkSpec(
            f"{side}_handle_z_carriage",
            _box_inertial(zc_mass, zc_size, (0.0, sy * 0.06, 0.0)),
            (Visual("box", zc_size, (0.0, sy * 0.06, 0.0), material="drive"),),
        ),
        _servo_slide(
            side, "handle_z", f"{side}_handle_x_carriage", (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), device
        ),
    )
    grip_len = 0.12
    r = hnd.grip_radius_m
    gm = hnd.grip_mass_kg
    g_axial = 0.5 * gm * r * r
    g_trans = gm * (3 * r * r + grip_len**2) / 12.0
    g_rot = reflected_inertia(drv.handle_phi)
    tree.add(
        LinkSpec(
            f"{side}_grip",
            # the reflected rotor inertia turns with phi (about y); x and z are raised so the
            # tensor stays physical (ixx + izz >= iyy); they only load constrained directions
            Inertial(
                gm, (0.0, 0.0, 0.0), g_trans + 0.5 * g_rot, g_axial + g_rot, g_trans + 0.5 * g_rot
            ),
            (Visual("cylinder", (r, grip_len), (0.0, 0.0, 0.0), (math.pi / 2, 0.0, 0.0), "grip"),),
        ),
        hinge(
            f"{side}_handle_phi",
            f"{side}_handle_z_carriage",
            f"{side}_grip",
            (0.0, 0.0, 0.0),
            (0.0, 1.0, 0.0),
            hnd.phi_rad,
            servo_effort_limit(drv.handle_phi),
            servo_speed_limit(drv.handle_phi),
        ),
    )


def _servo_slide(
    side: str,
    axis: str,
    parent: str,
    xyz: tuple[float, float, float],
    direction: tuple[float, float, float],
    device: Device,
) -> JointSpec:
    """A handle servo axis (``handle_x`` or ``handle_z``) with its drive's limits."""
    drive: ServoDrive = getattr(device.machine.drives, axis)
    travel: Range = getattr(device.machine.handle, f"travel_{axis[-1]}_m")
    return slide(
        f"{side}_{axis}",
        parent,
        f"{side}_{axis}_carriage",
        xyz,
        direction,
        travel,
        servo_effort_limit(drive),
        servo_speed_limit(drive),
    )


def _add_girdle(tree: _Tree, device: Device, side: str, y: float, mass: float) -> None:
    """The realistic shoulder girdle: two slides from the trunk's nominal shoulder point (M.X,
    then M.Z) carrying the glenoid point that the shoulder's ball joint holds."""
    l1 = device.patient.abdomen_to_shoulder_m
    travel = Range(-GIRDLE_TRAVEL_M, GIRDLE_TRAVEL_M)
    tiny = Inertial(0.5 * mass, (0.0, 0.0, 0.0), 1e-5, 1e-5, 1e-5)
    tree.add(
        LinkSpec(f"{side}_girdle", tiny, ()),
        slide(
            f"{side}_girdle_x",
            "patient_trunk",
            f"{side}_girdle",
            (l1, y, 0.0),
            (1.0, 0.0, 0.0),
            travel,
            0.0,
            0.0,
        ),  # fmt: skip
    )
    tree.add(
        LinkSpec(
            f"{side}_glenoid",
            tiny,
            (Visual("sphere", (0.03,), (0.0, 0.0, 0.0), material="skin"),),
        ),
        slide(
            f"{side}_girdle_z",
            f"{side}_girdle",
            f"{side}_glenoid",
            (0.0, 0.0, 0.0),
            (0.0, 0.0, 1.0),
            travel,
            0.0,
            0.0,
        ),  # fmt: skip
    )


def _add_arm(tree: _Tree, device: Device, side: str, realistic: bool = False) -> None:
    """The arm hanging from the grip: hand (rigid with the grip; realistic: on two slides along
    the grip's x and z), wrist, forearm, elbow, upper arm. The hand's wrist end is at -l4 along
    the grip's x (direction phi in P)."""
    p = device.patient
    seg = p.segments
    l2, l3, l4 = p.upper_arm_m, p.forearm_m, p.wrist_to_grip_m
    lim = p.joint_limits_rad
    dmp = p.joint_damping_Nms_per_rad
    hand_in = _segment_inertial(
        p.segment_mass_kg("hand"), p.hand_m, seg.hand.com_fraction, seg.hand.gyration_fraction, 1.0
    )
    hand_in = Inertial(
        hand_in.mass, (hand_in.com[0] - l4, 0.0, 0.0), hand_in.ixx, hand_in.iyy, hand_in.izz
    )
    hand_parent = f"{side}_grip"
    if realistic:
        # the link between the two slides takes a little of the hand's mass
        m_slide = SLIDE_LINK_MASS_FRACTION * hand_in.mass
        f = 1.0 - SLIDE_LINK_MASS_FRACTION
        hand_in = Inertial(hand_in.mass * f, hand_in.com, hand_in.ixx * f, hand_in.iyy * f,
                           hand_in.izz * f)  # fmt: skip
        tree.add(
            LinkSpec(
                f"{side}_hand_slide", Inertial(m_slide, (0.0, 0.0, 0.0), 1e-6, 1e-6, 1e-6), ()
            ),
            slide(
                f"{side}_hand_shift_x",
                hand_parent,
                f"{side}_hand_slide",
                (0.0, 0.0, 0.0),
                (1.0, 0.0, 0.0),
                Range(-SHIFT_TRAVEL_M, SHIFT_TRAVEL_M),
                0.0,
                0.0,
            ),  # fmt: skip
        )
        hand_parent = f"{side}_hand_slide"
    hand_link = LinkSpec(
        f"{side}_hand",
        hand_in,
        (Visual("box", (p.hand_m, 0.03, 0.08), (0.5 * p.hand_m - l4, 0.0, 0.0), material="skin"),),
    )
    if realistic:
        tree.add(
            hand_link,
            slide(
                f"{side}_hand_shift_z",
                hand_parent,
                f"{side}_hand",
                (0.0, 0.0, 0.0),
                (0.0, 0.0, 1.0),
                Range(-SHIFT_TRAVEL_M, SHIFT_TRAVEL_M),
                0.0,
                0.0,
            ),  # fmt: skip
        )
    else:
        tree.add(
            hand_link, fixed(f"{side}_hand_grip", hand_parent, f"{side}_hand", (0.0, 0.0, 0.0))
        )
    fa = _segment_inertial(
        p.segment_mass_kg("forearm"),
        l3,
        1.0 - seg.forearm.com_fraction,
        seg.forearm.gyration_fraction,
        -1.0,
    )
    tree.add(
        LinkSpec(f"{side}_forearm", fa, (_rod_x(-l3, 0.0, SEGMENT_RADIUS_FRACTION * l3, "skin"),)),
        hinge(
            f"{side}_wrist",
            f"{side}_hand",
            f"{side}_forearm",
            (-l4, 0.0, 0.0),
            PATIENT_HINGE_AXIS,
            lim.wrist,
            damping=dmp.wrist,
        ),
    )
    ua = _segment_inertial(
        p.segment_mass_kg("upper_arm"),
        l2,
        1.0 - seg.upper_arm.com_fraction,
        seg.upper_arm.gyration_fraction,
        -1.0,
    )
    tree.add(
        LinkSpec(
            f"{side}_upper_arm",
            ua,
            (
                _rod_x(-l2, 0.0, SEGMENT_RADIUS_FRACTION * l2, "cloth"),
                Visual(
                    "sphere",
                    (SEGMENT_RADIUS_FRACTION * l2 * 1.2,),
                    (-l2, 0.0, 0.0),
                    material="cloth",
                ),
            ),
        ),
        hinge(
            f"{side}_elbow",
            f"{side}_forearm",
            f"{side}_upper_arm",
            (-l3, 0.0, 0.0),
            PATIENT_HINGE_AXIS,
            lim.elbow,
            damping=dmp.elbow,
        ),
    )


def range_of(joint: JointSpec) -> Range:
    return Range(joint.lower, joint.upper)


def split_layout(layout: Layout, first_joints: tuple[str, ...], name: str) -> Layout:
    """The sub-tree of ``layout`` hanging from the base through ``first_joints``, on its own copy
    of the fixed base (the plant simulates the machine and the handle mechanisms as separate
    multibodies: a constraint then spans fewer links, which makes a physics step cheaper)."""
    base = layout.links[0]
    by_parent: dict[str, list[JointSpec]] = {}
    for j in layout.joints:
        by_parent.setdefault(j.parent, []).append(j)
    joints: list[JointSpec] = []
    todo = [layout.joint(n) for n in first_joints]
    while todo:
        j = todo.pop(0)
        joints.append(j)
        todo.extend(by_parent.get(j.child, []))
    names = {j.child for j in joints}
    links = (base,) + tuple(lk for lk in layout.links if lk.name in names)
    order = {lk.name: i for i, lk in enumerate(layout.links)}
    joints.sort(key=lambda j: order[j.child])
    return Layout(
        name=name,
        links=links,
        joints=tuple(joints),
        shoulder_in_trunk=layout.shoulder_in_trunk,
        shoulder_in_upper_arm=layout.shoulder_in_upper_arm,
        handle_plane_y=layout.handle_plane_y,
    )
