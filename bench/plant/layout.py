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

from bench.device.model import Device, Range, ServoDrive
from bench.errors import PlantError

SIDES = ("left", "right")
GRAVITY_M_S2 = 9.81

# Winter D.A. 2009, Table 4.1: head+neck 0.081, thorax+abdomen 0.355, pelvis 0.142 of body mass.
# The patient file lists arm and leg segments only; the rest of the body is split between the
# abdominal support (head, thorax, abdomen) and the tail stage (pelvis) in Winter's proportion.
TRUNK_ON_SUPPORT_FRACTION = (0.081 + 0.355) / (0.081 + 0.355 + 0.142)
SUPPORT_SLED_MASS_FRACTION = 0.25  # of machine.abdominal_support.mass_kg; the rest is the pad
SEGMENT_RADIUS_FRACTION = 0.15  # limb segment radius / length, for axial inertia and visuals
KNEE_PAD_Y_FRACTION = 0.25  # |Y| of a knee pad as a fraction of the bed width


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


def build_layout(device: Device) -> Layout:
    """The whole tree for ``device`` and its patient (machine and patient together)."""
    m = device.machine
    p = device.patient
    seg = p.segments
    bed, sup, hnd, knee, tail, drv = (
        m.bed,
        m.abdominal_support,
        m.handle,
        m.knee_pad,
        m.tail,
        m.drives,
    )
    y_plane = handle_plane_y(device)

    links: list[LinkSpec] = []
    joints: list[JointSpec] = []

    def add(link: LinkSpec, joint: JointSpec | None = None) -> None:
        links.append(link)
        if joint is not None:
            joints.append(joint)

    # --- fixed base: floor plate, handle rails and masts are drawn on the carriages ----------
    add(
        LinkSpec(
            "machine_base",
            None,
            (
                Visual(
                    "box",
                    (bed.length_m, bed.width_m, 0.04),
                    (0.5 * bed.length_m, 0.0, 0.02),
                    material="frame",
                ),
                Visual(
                    "box",
                    (0.12, 0.12, bed.lift_m.min),
                    (0.15, 0.0, 0.5 * bed.lift_m.min),
                    material="frame",
                ),
                Visual(
                    "box",
                    (0.12, 0.12, bed.lift_m.min),
                    (bed.length_m - 0.15, 0.0, 0.5 * bed.lift_m.min),
                    material="frame",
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
    )
    # --- bed lift ----------------------------------------------------------------------------
    frame_size = (bed.length_m, bed.width_m, 0.08)
    add(
        LinkSpec(
            "bed_frame",
            _box_inertial(bed.frame_mass_kg, frame_size, (0.5 * bed.length_m, 0.0, -0.04)),
            _bed_frame_visuals(bed.length_m, bed.width_m, m.tail.pivot_x_m),
        ),
        JointSpec(
            "bed_lift",
            "prismatic",
            "machine_base",
            "bed_frame",
            (0.0, 0.0, 0.0),
            (0.0, 0.0, 1.0),
            bed.lift_m.min,
            bed.lift_m.max,
            m.setup_axes.bed_lift.max_force_N,
            m.setup_axes.bed_lift.max_speed_m_s,
        ),
    )
    # --- abdominal support: fore-aft sled, height column, pad --------------------------------
    sled_mass = SUPPORT_SLED_MASS_FRACTION * sup.mass_kg
    sled_size = (0.30, 0.40, 0.04)
    add(
        LinkSpec(
            "support_sled",
            _box_inertial(sled_mass, sled_size, (0.0, 0.0, 0.02)),
            (Visual("box", sled_size, (0.0, 0.0, 0.02), material="steel"),),
        ),
        JointSpec(
            "support_fore_aft",
            "prismatic",
            "bed_frame",
            "support_sled",
            (0.0, 0.0, 0.0),
            (1.0, 0.0, 0.0),
            sup.fore_aft_m.min,
            sup.fore_aft_m.max,
            m.setup_axes.support_fore_aft.max_force_N,
            m.setup_axes.support_fore_aft.max_speed_m_s,
        ),
    )
    pad_thickness = 0.08
    pad_size = (0.35, 0.45, pad_thickness)
    trunk_half_thickness = 0.10
    pad_z = sup.pivot_offset_m - trunk_half_thickness - 0.5 * pad_thickness
    add(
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
        JointSpec(
            "support_height",
            "prismatic",
            "support_sled",
            "abdominal_support",
            (0.0, 0.0, 0.0),
            (0.0, 0.0, 1.0),
            sup.height_m.min,
            sup.height_m.max,
            m.setup_axes.support_height.max_force_N,
            m.setup_axes.support_height.max_speed_m_s,
        ),
    )
    # --- patient trunk resting on the support; its frame is the chain frame P's origin -------
    body = p.body_mass_kg
    arm_mass = sum(p.segment_mass_kg(s) for s in ("upper_arm", "forearm", "hand"))
    leg_mass = p.segment_mass_kg("thigh") + p.segment_mass_kg("shank")
    rest_mass = body - 2.0 * arm_mass - 2.0 * leg_mass
    if rest_mass <= 0.0:
        raise PlantError(f"patient {p.name}: segment mass fractions leave no trunk mass")
    trunk_mass = TRUNK_ON_SUPPORT_FRACTION * rest_mass
    pelvis_mass = rest_mass - trunk_mass
    l1 = p.abdomen_to_shoulder_m
    trunk_size = (l1 + 0.15, 2.0 * p.half_shoulder_width_m, 2.0 * trunk_half_thickness)
    trunk_com = (0.5 * (l1 - 0.15), 0.0, 0.0)
    head_r = 0.1
    add(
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
        JointSpec(
            "trunk_rest",
            "fixed",
            "abdominal_support",
            "patient_trunk",
            (0.0, 0.0, sup.pivot_offset_m),
        ),
    )
    # --- tail lateral-bend stage with the pelvis and the knee pads ---------------------------
    stage_r = 0.25
    pad_x_home = knee.home_x_m - tail.pivot_x_m
    knee_y = KNEE_PAD_Y_FRACTION * bed.width_m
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
    stage_izz = max(tail.stage_inertia_kgm2 - attached, 0.05) + stepper_reflected_inertia(device)
    stage_inertial = Inertial(
        tail.stage_mass_kg,
        (0.0, 0.0, 0.02),
        0.6 * stage_izz,
        0.6 * stage_izz,
        stage_izz,
    )
    add(
        LinkSpec(
            "tail_stage",
            stage_inertial,
            (Visual("cylinder", (stage_r, 0.04), (0.0, 0.0, 0.02), material="drive"),),
        ),
        JointSpec(
            "tail_bend",
            "revolute",
            "bed_frame",
            "tail_stage",
            (tail.pivot_x_m, 0.0, 0.0),
            (0.0, 0.0, 1.0),
            tail.bend_rad.min,
            tail.bend_rad.max,
            m.stepper.holding_torque_Nm * tail.gear_ratio,
            m.stepper.max_step_rate_hz
            / (m.stepper.steps_per_rev * m.stepper.microsteps)
            * 2
            * math.pi
            / tail.gear_ratio,
        ),
    )
    pelvis_size = (0.25, 2.0 * 0.8 * p.half_shoulder_width_m, 0.2)
    pelvis_com = (0.1, 0.0, knee.height_above_frame_m + 0.1)
    add(
        LinkSpec(
            "patient_pelvis",
            _box_inertial(pelvis_mass, pelvis_size, pelvis_com),
            (Visual("box", pelvis_size, pelvis_com, material="cloth"),),
        ),
        JointSpec("pelvis_rest", "fixed", "tail_stage", "patient_pelvis", (0.0, 0.0, 0.04)),
    )
    knee_size = (0.14, 0.12, 0.05)
    for side, sy in zip(SIDES, (1.0, -1.0), strict=True):
        add(
            LinkSpec(
                f"{side}_knee_pad",
                _box_inertial(knee.mass_kg, knee_size, (0.0, 0.0, 0.0)),
                (Visual("box", knee_size, (0.0, 0.0, 0.0), material="pad"),),
            ),
            JointSpec(
                f"{side}_knee_pad",
                "prismatic",
                "tail_stage",
                f"{side}_knee_pad",
                (-tail.pivot_x_m, sy * knee_y, knee.height_above_frame_m),
                (1.0, 0.0, 0.0),
                knee.travel_x_m.min,
                knee.travel_x_m.max,
                servo_effort_limit(drv.handle_x) / knee.belt_ratio,
                servo_speed_limit(drv.handle_x) * knee.belt_ratio,
            ),
        )
        leg_r = SEGMENT_RADIUS_FRACTION * thigh_l * 0.6
        add(
            LinkSpec(
                f"{side}_leg",
                Inertial(
                    leg_mass,
                    (leg_com_x, 0.0, leg_r + 0.025),
                    0.5 * leg_mass * leg_r * leg_r,
                    leg_izz_own,
                    leg_izz_own,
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
            JointSpec(
                f"{side}_knee_rest", "fixed", f"{side}_knee_pad", f"{side}_leg", (0.0, 0.0, 0.0)
            ),
        )
    # --- handle mechanisms with the arms hanging from the grips ------------------------------
    shoulder_in_trunk: dict[str, tuple[float, float, float]] = {}
    shoulder_in_upper_arm: dict[str, tuple[float, float, float]] = {}
    planes: dict[str, float] = {}
    l2, l3, l4 = p.upper_arm_m, p.forearm_m, p.wrist_to_grip_m
    mast_h = hnd.travel_z_m.max - hnd.travel_z_m.min
    for side, sy in zip(SIDES, (1.0, -1.0), strict=True):
        y = sy * y_plane
        planes[side] = y
        xc_mass = hnd.carriage_x_mass_kg + reflected_inertia(drv.handle_x)
        xc_size = (0.20, 0.08, 0.08)
        add(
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
            JointSpec(
                f"{side}_handle_x",
                "prismatic",
                "machine_base",
                f"{side}_handle_x_carriage",
                (0.0, y, 0.0),
                (1.0, 0.0, 0.0),
                hnd.travel_x_m.min,
                hnd.travel_x_m.max,
                servo_effort_limit(drv.handle_x),
                servo_speed_limit(drv.handle_x),
            ),
        )
        zc_mass = hnd.carriage_z_mass_kg + reflected_inertia(drv.handle_z)
        zc_size = (0.10, 0.06, 0.12)
        add(
            LinkSpec(
                f"{side}_handle_z_carriage",
                _box_inertial(zc_mass, zc_size, (0.0, sy * 0.06, 0.0)),
                (Visual("box", zc_size, (0.0, sy * 0.06, 0.0), material="drive"),),
            ),
            JointSpec(
                f"{side}_handle_z",
                "prismatic",
                f"{side}_handle_x_carriage",
                f"{side}_handle_z_carriage",
                (0.0, 0.0, 0.0),
                (0.0, 0.0, 1.0),
                hnd.travel_z_m.min,
                hnd.travel_z_m.max,
                servo_effort_limit(drv.handle_z),
                servo_speed_limit(drv.handle_z),
            ),
        )
        grip_len = 0.12
        r = hnd.grip_radius_m
        gm = hnd.grip_mass_kg
        g_axial = 0.5 * gm * r * r
        g_trans = gm * (3 * r * r + grip_len**2) / 12.0
        g_rot = reflected_inertia(drv.handle_phi)
        add(
            LinkSpec(
                f"{side}_grip",
                # the reflected rotor inertia turns with phi (about y); x and z are raised so the
                # tensor stays physical (ixx + izz >= iyy); they only load constrained directions
                Inertial(
                    gm,
                    (0.0, 0.0, 0.0),
                    g_trans + 0.5 * g_rot,
                    g_axial + g_rot,
                    g_trans + 0.5 * g_rot,
                ),
                (
                    Visual(
                        "cylinder", (r, grip_len), (0.0, 0.0, 0.0), (math.pi / 2, 0.0, 0.0), "grip"
                    ),
                ),
            ),
            JointSpec(
                f"{side}_handle_phi",
                "revolute",
                f"{side}_handle_z_carriage",
                f"{side}_grip",
                (0.0, 0.0, 0.0),
                (0.0, 1.0, 0.0),
                hnd.phi_rad.min,
                hnd.phi_rad.max,
                servo_effort_limit(drv.handle_phi),
                servo_speed_limit(drv.handle_phi),
            ),
        )
        # the hand is rigid with the grip: wrist at -l4 along the grip's x (direction phi in P)
        hand_in = _segment_inertial(
            p.segment_mass_kg("hand"),
            p.hand_m,
            seg.hand.com_fraction,
            seg.hand.gyration_fraction,
            1.0,
        )
        hand_in = Inertial(
            hand_in.mass, (hand_in.com[0] - l4, 0.0, 0.0), hand_in.ixx, hand_in.iyy, hand_in.izz
        )
        add(
            LinkSpec(
                f"{side}_hand",
                hand_in,
                (
                    Visual(
                        "box",
                        (p.hand_m, 0.03, 0.08),
                        (0.5 * p.hand_m - l4, 0.0, 0.0),
                        material="skin",
                    ),
                ),
            ),
            JointSpec(
                f"{side}_hand_grip", "fixed", f"{side}_grip", f"{side}_hand", (0.0, 0.0, 0.0)
            ),
        )
        fa = _segment_inertial(
            p.segment_mass_kg("forearm"),
            l3,
            1.0 - seg.forearm.com_fraction,
            seg.forearm.gyration_fraction,
            -1.0,
        )
        lim = p.joint_limits_rad
        dmp = p.joint_damping_Nms_per_rad
        add(
            LinkSpec(
                f"{side}_forearm",
                fa,
                (_rod_x(-l3, 0.0, SEGMENT_RADIUS_FRACTION * l3, "skin"),),
            ),
            JointSpec(
                f"{side}_wrist",
                "revolute",
                f"{side}_hand",
                f"{side}_forearm",
                (-l4, 0.0, 0.0),
                (0.0, -1.0, 0.0),
                lim.wrist.min,
                lim.wrist.max,
                0.0,
                0.0,
                dmp.wrist,
            ),
        )
        ua = _segment_inertial(
            p.segment_mass_kg("upper_arm"),
            l2,
            1.0 - seg.upper_arm.com_fraction,
            seg.upper_arm.gyration_fraction,
            -1.0,
        )
        add(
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
            JointSpec(
                f"{side}_elbow",
                "revolute",
                f"{side}_forearm",
                f"{side}_upper_arm",
                (-l3, 0.0, 0.0),
                (0.0, -1.0, 0.0),
                lim.elbow.min,
                lim.elbow.max,
                0.0,
                0.0,
                dmp.elbow,
            ),
        )
        shoulder_in_trunk[side] = (l1, y, 0.0)
        shoulder_in_upper_arm[side] = (-l2, 0.0, 0.0)
    return Layout(
        name=device.name,
        links=tuple(links),
        joints=tuple(joints),
        shoulder_in_trunk=shoulder_in_trunk,
        shoulder_in_upper_arm=shoulder_in_upper_arm,
        handle_plane_y=planes,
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
