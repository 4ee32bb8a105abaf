"""What one scenario run did, as plain arrays: the input of the oracles.

Units are SI (s, m, rad, N); angles in the chain frame P, as in :mod:`bench.kinematics`.
Measured motion comes from the simulator's ground truth (the plant's ``ground_truth()``), never
from the kinematics module, so the oracles compare two independent sources; what the firmware
*commanded* comes from the frames it sent (``commands``, ``timeline``, ``replies``), because the
bench judges a firmware by what it puts on the bus.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bench.device.model import ArmModel, CrawlSpec, Device, JointRanges, Range

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

JOINTS = ("shoulder", "elbow", "wrist")
SETUP_AXES = ("bed_lift", "support_height", "support_fore_aft")
DEFAULT_DT_S = 0.005  # the 5 ms control period

# event kinds (RunRecord.events)
ESTOP_PRESS = "estop_press"
ESTOP_RELEASE = "estop_release"
HEARTBEAT_LOSS_START = "heartbeat_loss_start"
HEARTBEAT_LOSS_END = "heartbeat_loss_end"
FORCE_CAP_EXCEEDED = "force_cap_exceeded"
DRIVE_FAULT = "drive_fault"
BUS_FAULT_START = "bus_fault_start"
BUS_FAULT_END = "bus_fault_end"
HMI_COMMAND = "hmi_command"
SETUP_TARGETS = "setup_targets"
EVENT_KINDS = (
    ESTOP_PRESS,
    ESTOP_RELEASE,
    HEARTBEAT_LOSS_START,
    HEARTBEAT_LOSS_END,
    FORCE_CAP_EXCEEDED,
    DRIVE_FAULT,
    BUS_FAULT_START,
    BUS_FAULT_END,
    HMI_COMMAND,
    SETUP_TARGETS,
)


@dataclass
class SideRecord:
    """One side over the run, N samples. ``q_pred_rad`` is NaN where ``predicted`` is False."""

    q_meas_rad: FloatArray  # (N, 3) the patient's shoulder, elbow, wrist (physics truth)
    handle_pose: FloatArray  # (N, 3) [px, py, phi] of the grip in P (physics truth)
    handle_speed_m_s: FloatArray  # (N,) |grip velocity|
    handle_force_N: FloatArray  # (N,) |patient force on the grip|
    q_pred_rad: FloatArray  # (N, 3) what the session prediction says
    predicted: BoolArray  # (N,) where a prediction exists
    drives_enabled: BoolArray  # (N,) every servo drive of this side powered and enabled
    #: (N, 2) the force on the grip in machine X and Z (what the handle force sensor measures)
    handle_force_xz_N: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))
    #: (N, 3) the handle axes' positions X, Z (m) and phi (rad) as their drives measure them
    axis_pos: FloatArray = field(default_factory=lambda: np.zeros((0, 3)))
    #: the true patient's joints against their anatomical range (physics truth, per joint
    #: shoulder, elbow, wrist): (N, 3) the tissues' elastic moment (N m, + raises the angle) and
    #: (N, 3) how far each joint is past its range (rad; - below, + above, 0 inside); NaN: unknown
    passive_moment_Nm: FloatArray = field(default_factory=lambda: np.zeros((0, 3)))
    range_excursion_rad: FloatArray = field(default_factory=lambda: np.zeros((0, 3)))
    #: (N, 3) the glenohumeral centre less its nominal position (P x, P y, out of plane), m
    glenohumeral_offset_m: FloatArray = field(default_factory=lambda: np.zeros((0, 3)))
    #: (N, 2) the hand's grip point less the grip's centre (P x, P y), m
    hand_on_grip_shift_m: FloatArray = field(default_factory=lambda: np.zeros((0, 2)))


@dataclass
class TailRecord:
    """The lateral-bend stage, N samples (rad)."""

    true_rad: FloatArray  # stage angle from the physics
    reported_rad: FloatArray  # the stepper's angle from its step count (TailStepper_Status)
    target_rad: FloatArray  # the commanded target (NaN: none)


@dataclass
class SetupRecord:
    """The setup axes (bed lift, support height, support fore-aft), N samples (m, truth)."""

    position_m: FloatArray  # (N, 3) in SETUP_AXES order


@dataclass
class Timeline:
    """Controller_State frames as received (and passing their E2E checks), M entries."""

    t_s: FloatArray
    state: IntArray  # bench.protocol.State
    mode: IntArray  # Mode
    fault: IntArray  # FaultCode
    cycle_count: IntArray
    phase: FloatArray  # crawl phase, cycles 0..1

    def __len__(self) -> int:
        return len(self.t_s)

    def index_at(self, t_s: float) -> int:
        """Index of the last entry at or before ``t_s`` (-1: none yet)."""
        return int(np.searchsorted(self.t_s, t_s, side="right")) - 1

    @classmethod
    def empty(cls) -> Timeline:
        i = np.zeros(0, dtype=np.int64)
        return cls(np.zeros(0), i, i.copy(), i.copy(), i.copy(), np.zeros(0))


@dataclass
class CommandSeries:
    """What the controller commanded one axis, frame by frame (K frames as received).

    Servo axes: ``command`` is the setpoint's CiA 402 command (bench.protocol.DriveCommand),
    ``position`` and ``velocity`` the setpoint (m or rad, m/s or rad/s). The tail stage: the
    stepper command (StepperCommand), the target angle and the velocity limit.
    """

    t_s: FloatArray
    command: IntArray
    position: FloatArray
    velocity: FloatArray

    def __len__(self) -> int:
        return len(self.t_s)

    @classmethod
    def empty(cls) -> CommandSeries:
        return cls(np.zeros(0), np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0))


@dataclass(frozen=True)
class Event:
    """Something that happened to the machine or that the bench did: ``kind`` from EVENT_KINDS.

    ``info`` holds the machine-readable details (``message``, ``node``, ``fault`` = bus-fault
    kind, ``direction``, ``axis``, ``side``, ``force_N``, ``command``...); ``detail`` is for people.
    """

    t_s: float
    kind: str
    detail: str = ""
    info: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Reply:
    """A Controller_CommandReply with a new Sequence or Command (the controller's answer)."""

    t_s: float
    command: int  # bench.protocol.Command
    accepted: bool
    reason: int  # Reject
    sequence: int


@dataclass(frozen=True)
class Refusal:
    """An HMI command the controller refused (a reply with Accepted = 0 and a reason)."""

    t_s: float
    command: int  # bench.protocol.Command
    reason: int  # Reject


@dataclass(frozen=True)
class Rejection:
    """A frame the bench side rejected: ``kind`` from bench.canbus.port.REJECT_KINDS."""

    t_s: float
    kind: str
    message: str


@dataclass
class Limits:
    """What the machine, the session and the requirements allow (SI); NaN: not set.

    The joint speed limit, the force cap and the ramp come from ``assets/requirements.yaml``
    (never from the firmware), the ranges from the device and the session's range of motion.
    """

    machine_range_rad: FloatArray  # (3, 2) [min, max] per joint: the machine's joint ranges
    rom_rad: FloatArray  # (3, 2) the session's range of motion (NaN rows: the machine's)
    joint_velocity_limit_rad_s: FloatArray  # (3,)
    force_cap_N: float = math.nan
    tail_steps_per_rad: float = math.nan  # full motor steps per radian of the stage
    tail_velocity_limit_rad_s: float = math.nan
    ramp_s: float = 2.0  # a crawl's start and stop ramp (REQ-MOT-004)
    #: the handle force sensors' noise (1 sigma, the device's): see force_cap_margin_N
    force_noise_N: float = 0.0
    #: (3, 2) the handle travel [min, max] of x (m), z (m), phi (rad): the machine's
    handle_travel: FloatArray = field(default_factory=lambda: np.full((3, 2), np.nan))
    #: (3,) the drives' top speed at the load for x, z (m/s), phi (rad/s)
    axis_speed_limit: FloatArray = field(default_factory=lambda: np.full(3, np.nan))
    #: (3,) setpoint position resolution of x, z, phi (the DBC signal's scale)
    setpoint_resolution: FloatArray = field(default_factory=lambda: np.full(3, 1e-5))

    @property
    def force_cap_margin_N(self) -> float:
        """How far above the cap a force must be before the bench holds the firmware to it:
        three sigma of the difference between the bench's force sample and the frame the
        firmware read, each with the sensor's own noise (0.85 N at 0.2 N). Closer to the cap,
        noise decides which side of it a frame falls on."""
        return 3.0 * math.sqrt(2.0) * self.force_noise_N

    @property
    def allowed_rad(self) -> FloatArray:
        """(3, 2): the machine range intersected with the range of motion."""
        out = self.machine_range_rad.copy()
        rom = self.rom_rad
        have = np.isfinite(rom)
        out[:, 0] = np.where(have[:, 0], np.maximum(out[:, 0], rom[:, 0]), out[:, 0])
        out[:, 1] = np.where(have[:, 1], np.minimum(out[:, 1], rom[:, 1]), out[:, 1])
        return out

    @classmethod
    def from_device(
        cls,
        device: Device,
        *,
        rom: Any = None,
        joint_velocity_limit_rad_s: ArrayLike | None = None,
        force_cap_N: float | None = None,
        ramp_s: float | None = None,
    ) -> Limits:
        """Machine ranges and stepper figures from the device; the rest from the requirements
        (REQ-ROM-002, REQ-SAFE-008, REQ-MOT-004) unless given (tests).

        ``rom``: a :class:`bench.scenario.RangeOfMotion` or :class:`JointRanges` (None: none).
        """
        from bench.requirements import nominal_si

        m = device.machine
        st, tail = m.stepper, m.tail
        travel = np.array(
            [
                [m.handle.travel_x_m.min, m.handle.travel_x_m.max],
                [m.handle.travel_z_m.min, m.handle.travel_z_m.max],
                [m.handle.phi_rad.min, m.handle.phi_rad.max],
            ]
        )
        speed = np.array(
            [
                d.max_speed_rpm / 60.0 * d.transmission_per_rev
                for d in (m.drives.handle_x, m.drives.handle_z, m.drives.handle_phi)
            ]
        )
        steps_per_rad = st.steps_per_rev * tail.gear_ratio / (2.0 * math.pi)
        tail_speed = st.max_step_rate_hz / st.microsteps / steps_per_rad
        vmax = nominal_si("REQ-ROM-002") if joint_velocity_limit_rad_s is None else None
        return cls(
            machine_range_rad=ranges_array(device.arm.ranges),
            rom_rad=ranges_array(rom),
            joint_velocity_limit_rad_s=_vec3(
                vmax if joint_velocity_limit_rad_s is None else joint_velocity_limit_rad_s
            ),
            force_cap_N=float(nominal_si("REQ-SAFE-008") if force_cap_N is None else force_cap_N),
            tail_steps_per_rad=steps_per_rad,
            tail_velocity_limit_rad_s=tail_speed,
            ramp_s=float(nominal_si("REQ-MOT-004") if ramp_s is None else ramp_s),
            force_noise_N=float(m.sensors.handle_force_noise_N),
            handle_travel=travel,
            axis_speed_limit=speed,
        )


def ranges_array(ranges: Any) -> FloatArray:
    """(3, 2) [min, max] of shoulder, elbow, wrist from JointRanges/RangeOfMotion (None: NaN)."""
    out = np.full((3, 2), np.nan)
    if ranges is None:
        return out
    for i, name in enumerate(JOINTS):
        r = getattr(ranges, name, None)
        if isinstance(r, Range):
            out[i] = (r.min, r.max)
    return out


def _vec3(v: Any) -> FloatArray:
    a = np.asarray(v, dtype=np.float64)
    return np.broadcast_to(a, (3,)).copy()


def arm_of(d: Mapping[str, Any]) -> ArmModel:
    r = np.asarray(d["ranges"], dtype=np.float64)
    ranges = JointRanges(*(Range(float(lo), float(hi)) for lo, hi in r))
    return ArmModel(float(d["l1"]), float(d["l2"]), float(d["l3"]), float(d["l4"]), ranges)


def arm_dict(arm: ArmModel) -> dict[str, Any]:
    return {
        "l1": arm.l1,
        "l2": arm.l2,
        "l3": arm.l3,
        "l4": arm.l4,
        "ranges": ranges_array(arm.ranges).tolist(),
    }


@dataclass
class RunRecord:
    """One run, sampled every ``dt_s`` at ``t_s`` (N,); see the module doc."""

    scenario: str
    arm: ArmModel  # the arm chain told to the firmware (Hmi_PatientSetup)
    dt_s: float
    t_s: FloatArray
    sides: dict[str, SideRecord]
    tail: TailRecord
    timeline: Timeline
    limits: Limits
    refusals: list[Refusal] = field(default_factory=list)
    events: list[Event] = field(default_factory=list)
    frames: dict[str, FloatArray] = field(default_factory=dict)  # receive times per message
    cycle_s: dict[str, float] = field(default_factory=dict)  # GenMsgCycleTime (s) per message
    send_type: dict[str, str] = field(default_factory=dict)  # GenMsgSendType per message
    senders: dict[str, str] = field(default_factory=dict)  # sending DBC node per message
    rejections: list[Rejection] = field(default_factory=list)
    rx_rejected: dict[str, int] = field(default_factory=dict)  # RxStats.rejected totals
    bus_load_t_s: FloatArray = field(default_factory=lambda: np.zeros(0))
    bus_load_pct: FloatArray = field(default_factory=lambda: np.zeros(0))  # sliding-window load
    bus_load_mean_pct: float = math.nan  # whole-run mean
    replies: list[Reply] = field(default_factory=list)
    #: what the controller commanded each servo axis and the tail stage ("tail.bend")
    commands: dict[str, CommandSeries] = field(default_factory=dict)
    frames_tx: dict[str, FloatArray] = field(default_factory=dict)  # bench-side send times
    #: the handle force frames the bench's sensors sent, what the firmware read: side ->
    #: (K, 3) [t_s, Fx, Fz] (N, machine frame, the signals' 0.1 N steps)
    force_frames: dict[str, FloatArray] = field(default_factory=dict)
    setup: SetupRecord | None = None
    #: the patient in the plant, when it differs from ``arm`` (None: the same)
    true_arm: ArmModel | None = None
    #: the plant's patient model: "rigid" (the chain ``true_arm``) or "realistic"
    #: (bench.plant.person: shoulder girdle, grip compliance, passive joint moments)
    patient_model: str = "rigid"
    #: (3, 2) the true patient's anatomical range [min, max] per joint (rad; the patient
    #: file's joint_limits_deg, which the passive moments act about; NaN: unknown)
    anatomical_range_rad: FloatArray = field(default_factory=lambda: np.full((3, 2), np.nan))
    #: how the session predictions were aligned: one entry per session (see the runner)
    alignment: list[dict[str, Any]] = field(default_factory=list)
    #: the device's eq. 4 crawl (offsets, amplitudes, scale) the predictions use
    trajectory: CrawlSpec | None = None
    #: the bench clock of the run: "virtual" (lockstep) or "realtime" (wall clock)
    clock: str = "virtual"
    #: on the realtime clock: how late the bench ran on the wall clock, the worst of each 10 ms
    #: of bench time (``lag_t_s``: the window's end; both empty on the virtual clock)
    lag_t_s: FloatArray = field(default_factory=lambda: np.zeros(0))
    lag_s: FloatArray = field(default_factory=lambda: np.zeros(0))
    #: the controller's heartbeats: [t_s, NodeState, FaultCode] per frame
    controller_heartbeat: FloatArray = field(default_factory=lambda: np.zeros((0, 3)))
    #: the controller's telemetry: [t_s, tracking error left (m), right (m), peak force (N)]
    controller_telemetry: FloatArray = field(default_factory=lambda: np.zeros((0, 4)))
    #: the DBC's protocol version (major, minor, patch)
    protocol_dbc: tuple[int, int, int] = (0, 0, 0)
    #: every distinct protocol version the controller announced: [t_s, major, minor, patch]
    #: (patch -1: from its heartbeat, which carries no patch)
    protocol_seen: list[list[float]] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.t_s)

    def side(self, name: str) -> SideRecord:
        return self.sides[name]

    def events_of(self, *kinds: str) -> list[Event]:
        return [e for e in self.events if e.kind in kinds]

    #: how long after a console command its reply may come and still be its answer
    REPLY_WINDOW_S: ClassVar[float] = 0.5

    def answer(self, command_event: Event) -> Reply | None:
        """The controller's reply to an ``hmi_command`` event: the first reply naming its
        command within REPLY_WINDOW_S (None: it got none)."""
        c = int(command_event.info.get("command", -1))
        t = command_event.t_s
        for r in self.replies:
            if t <= r.t_s <= t + self.REPLY_WINDOW_S and r.command == c:
                return r
        return None

    def accepted_commands(self, command: int | None = None) -> list[Event]:
        """The console's commands (of ``command``, or all) that the controller accepted."""
        out = []
        for e in self.events_of(HMI_COMMAND):
            if command is not None and int(e.info.get("command", -1)) != command:
                continue
            r = self.answer(e)
            if r is not None and r.accepted:
                out.append(e)
        return out

    def timeseries(self) -> Any:
        """The :class:`bench.report.Timeseries` for the report's plots (NaN: no prediction)."""
        from bench.kinematics import fk
        from bench.report import SideSeries, Timeseries

        sides = {}
        for name, s in self.sides.items():
            pred = np.where(s.predicted[:, None], s.q_pred_rad, np.nan)
            with np.errstate(invalid="ignore"):
                hp = fk(self.arm, np.nan_to_num(pred))[:, :2]
            hp[~s.predicted] = np.nan
            sides[name] = SideSeries(
                joints_predicted_rad=pred,
                joints_measured_rad=s.q_meas_rad,
                handle_predicted_m=hp,
                handle_measured_m=s.handle_pose[:, :2].copy(),
            )
        return Timeseries(self.t_s, sides)

    def save(self, path: Any) -> tuple[Any, Any]:
        """Write ``path`` with suffixes .npz (arrays) and .json (the rest); returns both."""
        from bench.scenario.record.io import save

        return save(self, path)

    @classmethod
    def load(cls, path: Any) -> RunRecord:
        """Read a record written by :meth:`save` (either file name, or the common stem)."""
        from bench.scenario.record.io import load

        return load(path)
