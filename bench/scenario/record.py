"""What one scenario run did, as plain arrays: the input of the oracles.

The runner fills a :class:`RecordBuilder` while it runs (one :meth:`RecordBuilder.sample` per
control period, :meth:`RecordBuilder.rx` for every frame the bench side receives, an event per
injected fault) and :meth:`RecordBuilder.finalise` turns it into a :class:`RunRecord`, which
:mod:`bench.scenario.oracles` judges. ``RunRecord.save``/``RunRecord.load`` keep a run as
``NAME.npz`` + ``NAME.json`` so it can be judged again without running it again.

Units are SI (s, m, rad, N); angles in the chain frame P, as in :mod:`bench.kinematics`.
Measured values come from the simulator's ground truth (``Plant.ground_truth``), never from the
kinematics module, so the oracles compare two independent sources.
"""

from __future__ import annotations

import json
import logging
import math
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bench.device.model import ArmModel, Device, JointRanges, Range

log = logging.getLogger(__name__)

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]
BoolArray = NDArray[np.bool_]

SIDES = ("left", "right")
DEFAULT_DT_S = 0.005  # the 5 ms control period
DEFAULT_RAMP_S = 2.0  # CrawlPlan.ramp_s

# event kinds (RunRecord.events)
ESTOP_PRESS = "estop_press"
ESTOP_RELEASE = "estop_release"
HEARTBEAT_LOSS_START = "heartbeat_loss_start"
HEARTBEAT_LOSS_END = "heartbeat_loss_end"
FORCE_CAP_EXCEEDED = "force_cap_exceeded"
DRIVE_FAULT = "drive_fault"
BUS_FAULT_START = "bus_fault_start"
BUS_FAULT_END = "bus_fault_end"
EVENT_KINDS = (
    ESTOP_PRESS,
    ESTOP_RELEASE,
    HEARTBEAT_LOSS_START,
    HEARTBEAT_LOSS_END,
    FORCE_CAP_EXCEEDED,
    DRIVE_FAULT,
    BUS_FAULT_START,
    BUS_FAULT_END,
)

CONTROLLER_STATE = "Controller_State"
COMMAND_REPLY = "Controller_CommandReply"


@dataclass
class SideRecord:
    """One side over the run, N samples. ``q_pred_rad`` is NaN where ``predicted`` is False."""

    q_meas_rad: FloatArray  # (N, 3) the patient's shoulder, elbow, wrist (physics truth)
    handle_pose: FloatArray  # (N, 3) [px, py, phi] of the grip in P (physics truth)
    handle_speed_m_s: FloatArray  # (N,) |grip velocity|
    handle_force_N: FloatArray  # (N,) |patient force on the grip|
    q_pred_rad: FloatArray  # (N, 3) what the session plan predicts
    predicted: BoolArray  # (N,) where a prediction exists
    drives_enabled: BoolArray  # (N,) every servo drive of this side powered and enabled


@dataclass
class TailRecord:
    """The lateral-bend stage, N samples (rad)."""

    true_rad: FloatArray  # stage angle from the physics
    reported_rad: FloatArray  # the stepper's angle from its step count (TailStepper_Status)
    target_rad: FloatArray  # the commanded target (NaN: none)


@dataclass
class Timeline:
    """Controller_State frames as received, M entries (enum values as ints)."""

    t_s: FloatArray
    state: IntArray  # bench.controller.states.State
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


@dataclass(frozen=True)
class Event:
    """Something that happened to the machine: ``kind`` from :data:`EVENT_KINDS`.

    ``info`` holds the machine-readable details (``message``, ``node``, ``fault`` = bus-fault
    kind, ``direction``, ``axis``, ``side``, ``force_N``); ``detail`` is for people.
    """

    t_s: float
    kind: str
    detail: str = ""
    info: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Refusal:
    """An HMI command the controller refused (Controller_CommandReply with Accepted = 0)."""

    t_s: float
    command: int  # bench.controller.states.Command
    reason: int  # Reject


@dataclass(frozen=True)
class Rejection:
    """A frame the bench side rejected: ``kind`` from bench.canbus.port.REJECT_KINDS."""

    t_s: float
    kind: str
    message: str


@dataclass
class Limits:
    """What the machine and the session allow (SI); NaN: not set."""

    machine_range_rad: FloatArray  # (3, 2) [min, max] per joint: the machine's joint ranges
    rom_rad: FloatArray  # (3, 2) the session's range of motion (NaN rows: the machine's)
    joint_velocity_limit_rad_s: FloatArray  # (3,)
    force_cap_N: float = math.nan
    tail_steps_per_rad: float = math.nan  # full motor steps per radian of the stage
    tail_velocity_limit_rad_s: float = math.nan
    ramp_s: float = DEFAULT_RAMP_S  # the session plan's start/stop ramp (CrawlPlan.ramp_s)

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
        joint_velocity_limit_rad_s: ArrayLike = math.nan,
        force_cap_N: float = math.nan,
        ramp_s: float = DEFAULT_RAMP_S,
    ) -> Limits:
        """Machine ranges, stepper resolution and speed from the device description.

        ``rom``: a :class:`bench.scenario.RangeOfMotion` or :class:`JointRanges` (None: none).
        The joint velocity limit and the force cap are the controller's, so the caller gives them.
        """
        st, tail = device.machine.stepper, device.machine.tail
        steps_per_rad = st.steps_per_rev * tail.gear_ratio / (2.0 * math.pi)
        tail_speed = st.max_step_rate_hz / st.microsteps / steps_per_rad
        return cls(
            machine_range_rad=ranges_array(device.arm.ranges),
            rom_rad=ranges_array(rom),
            joint_velocity_limit_rad_s=_vec3(joint_velocity_limit_rad_s),
            force_cap_N=float(force_cap_N),
            tail_steps_per_rad=steps_per_rad,
            tail_velocity_limit_rad_s=tail_speed,
            ramp_s=ramp_s,
        )


def ranges_array(ranges: Any) -> FloatArray:
    """(3, 2) [min, max] of shoulder, elbow, wrist from JointRanges/RangeOfMotion (None: NaN)."""
    out = np.full((3, 2), np.nan)
    if ranges is None:
        return out
    for i, name in enumerate(("shoulder", "elbow", "wrist")):
        r = getattr(ranges, name, None)
        if isinstance(r, Range):
            out[i] = (r.min, r.max)
    return out


def _vec3(v: ArrayLike) -> FloatArray:
    a = np.asarray(v, dtype=np.float64)
    return np.broadcast_to(a, (3,)).copy()


@dataclass
class RunRecord:
    """One run, sampled every ``dt_s`` at ``t_s`` (N,); see the module doc."""

    scenario: str
    arm: ArmModel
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

    def __len__(self) -> int:
        return len(self.t_s)

    def side(self, name: str) -> SideRecord:
        return self.sides[name]

    def events_of(self, *kinds: str) -> list[Event]:
        return [e for e in self.events if e.kind in kinds]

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

    # -- files ---------------------------------------------------------------------------
    def save(self, path: str | Path) -> tuple[Path, Path]:
        """Write ``path`` with suffixes .npz (arrays) and .json (the rest); returns both."""
        base = Path(path)
        if base.suffix in (".npz", ".json"):
            base = base.with_suffix("")
        base.parent.mkdir(parents=True, exist_ok=True)
        arrays: dict[str, np.ndarray] = {"t_s": self.t_s}
        for name, s in self.sides.items():
            for k, v in asdict_shallow(s).items():
                arrays[f"side.{name}.{k}"] = v
        for k, v in asdict_shallow(self.tail).items():
            arrays[f"tail.{k}"] = v
        for k, v in asdict_shallow(self.timeline).items():
            arrays[f"timeline.{k}"] = v
        lim = self.limits
        arrays["limits.machine_range_rad"] = lim.machine_range_rad
        arrays["limits.rom_rad"] = lim.rom_rad
        arrays["limits.joint_velocity_limit_rad_s"] = lim.joint_velocity_limit_rad_s
        arrays["bus_load_t_s"] = self.bus_load_t_s
        arrays["bus_load_pct"] = self.bus_load_pct
        frame_names = sorted(self.frames)
        for i, name in enumerate(frame_names):
            arrays[f"frames.{i}"] = self.frames[name]
        npz = base.with_suffix(".npz")
        with npz.open("wb") as fh:
            np.savez_compressed(fh, **arrays)  # type: ignore[arg-type]
        meta = {
            "format": "crawl-bench run record 1",
            "scenario": self.scenario,
            "arm": {
                "l1": self.arm.l1,
                "l2": self.arm.l2,
                "l3": self.arm.l3,
                "l4": self.arm.l4,
                "ranges": ranges_array(self.arm.ranges).tolist(),
            },
            "dt_s": self.dt_s,
            "sides": list(self.sides),
            "limits": {
                "force_cap_N": _json_num(lim.force_cap_N),
                "tail_steps_per_rad": _json_num(lim.tail_steps_per_rad),
                "tail_velocity_limit_rad_s": _json_num(lim.tail_velocity_limit_rad_s),
                "ramp_s": lim.ramp_s,
            },
            "refusals": [asdict(r) for r in self.refusals],
            "events": [
                {"t_s": e.t_s, "kind": e.kind, "detail": e.detail, "info": dict(e.info)}
                for e in self.events
            ],
            "frame_names": frame_names,
            "cycle_s": self.cycle_s,
            "send_type": self.send_type,
            "senders": self.senders,
            "rejections": [asdict(r) for r in self.rejections],
            "rx_rejected": self.rx_rejected,
            "bus_load_mean_pct": _json_num(self.bus_load_mean_pct),
        }
        js = base.with_suffix(".json")
        js.write_text(json.dumps(meta, indent=1, default=_json_default), encoding="utf-8")
        return npz, js

    @classmethod
    def load(cls, path: str | Path) -> RunRecord:
        """Read a record written by :meth:`save` (either file name, or the common stem)."""
        base = Path(path)
        if base.suffix in (".npz", ".json"):
            base = base.with_suffix("")
        meta = json.loads(base.with_suffix(".json").read_text(encoding="utf-8"))
        with np.load(base.with_suffix(".npz")) as z:
            a = {k: z[k] for k in z.files}
        arm_d = meta["arm"]
        r = np.asarray(arm_d["ranges"], dtype=np.float64)
        arm = ArmModel(
            arm_d["l1"],
            arm_d["l2"],
            arm_d["l3"],
            arm_d["l4"],
            JointRanges(*(Range(float(lo), float(hi)) for lo, hi in r)),
        )
        sides = {
            name: SideRecord(**{k: a[f"side.{name}.{k}"] for k in SideRecord.__dataclass_fields__})
            for name in meta["sides"]
        }
        tail = TailRecord(**{k: a[f"tail.{k}"] for k in TailRecord.__dataclass_fields__})
        timeline = Timeline(**{k: a[f"timeline.{k}"] for k in Timeline.__dataclass_fields__})
        lm = meta["limits"]
        limits = Limits(
            machine_range_rad=a["limits.machine_range_rad"],
            rom_rad=a["limits.rom_rad"],
            joint_velocity_limit_rad_s=a["limits.joint_velocity_limit_rad_s"],
            force_cap_N=_from_json_num(lm["force_cap_N"]),
            tail_steps_per_rad=_from_json_num(lm["tail_steps_per_rad"]),
            tail_velocity_limit_rad_s=_from_json_num(lm["tail_velocity_limit_rad_s"]),
            ramp_s=float(lm["ramp_s"]),
        )
        return cls(
            scenario=meta["scenario"],
            arm=arm,
            dt_s=float(meta["dt_s"]),
            t_s=a["t_s"],
            sides=sides,
            tail=tail,
            timeline=timeline,
            limits=limits,
            refusals=[Refusal(**d) for d in meta["refusals"]],
            events=[Event(d["t_s"], d["kind"], d["detail"], d["info"]) for d in meta["events"]],
            frames={n: a[f"frames.{i}"] for i, n in enumerate(meta["frame_names"])},
            cycle_s={k: float(v) for k, v in meta["cycle_s"].items()},
            send_type=dict(meta["send_type"]),
            senders=dict(meta["senders"]),
            rejections=[Rejection(**d) for d in meta["rejections"]],
            rx_rejected={k: int(v) for k, v in meta["rx_rejected"].items()},
            bus_load_t_s=a["bus_load_t_s"],
            bus_load_pct=a["bus_load_pct"],
            bus_load_mean_pct=_from_json_num(meta["bus_load_mean_pct"]),
        )


def asdict_shallow(obj: Any) -> dict[str, Any]:
    return {k: getattr(obj, k) for k in obj.__dataclass_fields__}


def _json_num(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


def _from_json_num(v: Any) -> float:
    return math.nan if v is None else float(v)


def _json_default(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, tuple | set | frozenset):
        return list(v)
    return str(v)


# -- building a record while the run goes on -----------------------------------------------------


@dataclass(frozen=True)
class SideSample:
    """One side at one sample time. ``handle_speed_m_s`` None: from the pose's differences."""

    q_meas_rad: Sequence[float]
    handle_pose: Sequence[float]
    handle_force_N: float = 0.0
    handle_speed_m_s: float | None = None
    drives_enabled: bool = True
    q_pred_rad: Sequence[float] | None = None

    @classmethod
    def from_truth(
        cls,
        arm: Any,
        *,
        handle_force_N: float = 0.0,
        handle_speed_m_s: float | None = None,
        drives_enabled: bool = True,
        q_pred_rad: Sequence[float] | None = None,
    ) -> SideSample:
        """From a :class:`bench.plant.truth.ArmTruth` (``ground_truth.arms[side]``)."""
        return cls(
            q_meas_rad=tuple(arm.q_rad),
            handle_pose=tuple(arm.handle_pose),
            handle_force_N=handle_force_N,
            handle_speed_m_s=handle_speed_m_s,
            drives_enabled=drives_enabled,
            q_pred_rad=q_pred_rad,
        )


@dataclass(frozen=True)
class TailSample:
    true_rad: float
    reported_rad: float
    target_rad: float = math.nan


class RecordBuilder:
    """Collects a run incrementally; :meth:`finalise` gives the :class:`RunRecord`.

    Typical use by the runner::

        b = RecordBuilder(device.arm, scenario=s.full_id, limits=Limits.from_device(device, ...))
        every control period:   b.sample(t, left=SideSample(...), right=SideSample(...),
                                         tail=TailSample(...))
        every bench-side frame: b.rx(rx_frame)             # times, rejections, state, refusals
        on a START:             b.set_rom(step.rom)
        injections:             b.estop(t, True) / b.heartbeat_loss(t, "HMI", for_s)
                                b.bus_fault(t, step.fault) / b.drive_fault(t, axis)
        once a second:          b.bus_load_sample(t, 100 * meter.load(t))
        at the end:             b.rx_stats(port.stats); b.bus_load_mean(100 * meter.mean_load(T))
                                b.predict(plan, start_s)   # plan reconstructed, stops applied
                                record = b.finalise()
    """

    def __init__(
        self,
        arm: ArmModel,
        *,
        scenario: str = "",
        dt_s: float = DEFAULT_DT_S,
        limits: Limits | None = None,
        codec: Any = None,
        sides: Sequence[str] = SIDES,
    ) -> None:
        self.arm = arm
        self.scenario = scenario
        self.dt_s = float(dt_s)
        self.limits = limits or Limits(
            machine_range_rad=ranges_array(arm.ranges),
            rom_rad=ranges_array(None),
            joint_velocity_limit_rad_s=np.full(3, np.nan),
        )
        self.side_names = tuple(sides)
        self._t: list[float] = []
        self._side: dict[str, list[SideSample]] = {s: [] for s in self.side_names}
        self._tail: list[TailSample] = []
        self._timeline: list[tuple[float, int, int, int, int, float]] = []
        self._refusals: list[Refusal] = []
        self._last_reply: tuple[float, ...] | None = None
        self._events: list[Event] = []
        self._frames: dict[str, list[float]] = {}
        self._rejections: list[Rejection] = []
        self._rx_rejected: Counter[str] = Counter()
        self._load_t: list[float] = []
        self._load: list[float] = []
        self._load_mean = math.nan
        self._plans: list[tuple[Any, float, float | None]] = []
        self.cycle_s: dict[str, float] = {}
        self.send_type: dict[str, str] = {}
        self.senders: dict[str, str] = {}
        self._codec_info(codec)

    def _codec_info(self, codec: Any) -> None:
        if codec is None:
            try:
                from bench.canbus.codec import default_codec

                codec = default_codec()
            except Exception as exc:  # no DBC: cycle times stay unknown
                log.warning("run record without DBC cycle times: %s", exc)
                return
        for spec in codec.messages:
            if spec.cycle_s:
                self.cycle_s[spec.name] = float(spec.cycle_s)
            send_type = getattr(spec.dbc, "send_type", None)
            self.send_type[spec.name] = str(send_type or "Cyclic")
            if spec.senders:
                self.senders[spec.name] = spec.senders[0]

    # -- samples --------------------------------------------------------------------------
    def sample(
        self,
        t_s: float,
        *,
        left: SideSample | None = None,
        right: SideSample | None = None,
        tail: TailSample | None = None,
        **sides: SideSample,
    ) -> None:
        """One sample per control period; sides not given repeat NaN."""
        given = {**({"left": left} if left else {}), **({"right": right} if right else {}), **sides}
        if self._t and t_s <= self._t[-1]:
            raise ValueError(f"sample at t={t_s} s is not after the last one ({self._t[-1]} s)")
        self._t.append(float(t_s))
        for name in self.side_names:
            s = given.get(name)
            if s is None:
                s = SideSample((math.nan,) * 3, (math.nan,) * 3, math.nan, math.nan, False)
            self._side[name].append(s)
        self._tail.append(tail or TailSample(math.nan, math.nan))

    def set_rom(self, rom: Any) -> None:
        """The session's range of motion (RangeOfMotion or JointRanges; None: the machine's)."""
        self.limits.rom_rad = ranges_array(rom)

    def predict(self, plan: Any, start_s: float, end_s: float | None = None) -> None:
        """Predicted joints from a session plan started at bench time ``start_s``.

        Evaluated in :meth:`finalise` (so a ``request_stop`` made later still counts) at every
        sample in ``[start_s, start_s + plan.duration_s]`` (and before ``end_s``), plan time
        ``t - start_s``, sides in ``self.side_names`` order (0 left, 1 right).
        """
        self._plans.append((plan, float(start_s), end_s))

    # -- the bus --------------------------------------------------------------------------
    def frame(self, name: str, t_s: float) -> None:
        """A frame of ``name`` received at ``t_s``."""
        self._frames.setdefault(name, []).append(float(t_s))

    def rejection(self, t_s: float, kind: str, message: str | None) -> None:
        self._rejections.append(Rejection(float(t_s), kind, message or "?"))

    def controller_state(
        self, t_s: float, state: int, mode: int, fault: int, cycle_count: int, phase: float
    ) -> None:
        self._timeline.append(
            (float(t_s), int(state), int(mode), int(fault), int(cycle_count), float(phase))
        )

    @property
    def refusals(self) -> tuple[Refusal, ...]:
        """The refusals recorded so far, oldest first."""
        return tuple(self._refusals)

    def refusal(self, t_s: float, command: int, reason: int) -> None:
        self._refusals.append(Refusal(float(t_s), int(command), int(reason)))

    def rx(self, f: Any) -> None:
        """One :class:`bench.canbus.port.RxFrame` from the bench side's ``poll``.

        Counts its time, or its rejection; Controller_State goes into the timeline, a refused
        Controller_CommandReply (a new Sequence/Command, Accepted = 0, Reason not NONE) into the
        refusals.
        """
        t = float(f.time_s)
        if f.decoded is None:
            self.rejection(t, f.kind, f.name)
            return
        name = f.decoded.name
        self.frame(name, t)
        v = f.decoded.values
        if name == CONTROLLER_STATE:
            self.controller_state(
                t,
                int(v.get("State", 0)),
                int(v.get("Mode", 0)),
                int(v.get("FaultCode", 0)),
                int(v.get("CycleCount", 0)),
                float(v.get("Phase", 0.0)),
            )
        elif name == COMMAND_REPLY:
            key = (float(v.get("Sequence", 0)), float(v.get("Command", 0)))
            if key != self._last_reply:
                self._last_reply = key
                refused = not int(v.get("Accepted", 1)) and int(v.get("Reason", 0)) != 0
                if refused:  # the reply before any command says Accepted 0, Reason NONE
                    self.refusal(t, int(v.get("Command", 0)), int(v.get("Reason", 0)))

    def rx_stats(self, stats: Any) -> None:
        """Totals of a :class:`bench.canbus.port.RxStats` (rejected frames by kind)."""
        self._rx_rejected = Counter({str(k): int(n) for k, n in stats.rejected.items()})

    def bus_load_sample(self, t_s: float, pct: float) -> None:
        """The sliding-window bus load (``100 * BusLoadMeter.load(t)``) at ``t_s``."""
        self._load_t.append(float(t_s))
        self._load.append(float(pct))

    def bus_load_mean(self, pct: float) -> None:
        self._load_mean = float(pct)

    # -- events ---------------------------------------------------------------------------
    def event(self, t_s: float, kind: str, detail: str = "", **info: Any) -> None:
        if kind not in EVENT_KINDS:
            raise ValueError(f"unknown event kind '{kind}' (kinds: {', '.join(EVENT_KINDS)})")
        self._events.append(Event(float(t_s), kind, detail, info))

    def estop(self, t_s: float, pressed: bool) -> None:
        self.event(t_s, ESTOP_PRESS if pressed else ESTOP_RELEASE, "e-stop button")

    def heartbeat_loss(self, t_s: float, node: str, for_s: float | None = None) -> None:
        """The heartbeat of ``node`` stops at ``t_s`` (and resumes ``for_s`` later)."""
        self.event(t_s, HEARTBEAT_LOSS_START, f"{node} heartbeat stops", node=node)
        if for_s is not None:
            self.event(t_s + for_s, HEARTBEAT_LOSS_END, f"{node} heartbeat resumes", node=node)

    def bus_fault(self, t_s: float, fault: Any) -> None:
        """A :class:`bench.scenario.BusFault` injected at ``t_s`` (start and, with for_s, end)."""
        info = {
            "fault": fault.kind,
            "message": fault.message,
            "node": fault.node,
            "direction": fault.direction,
            "every": fault.every,
        }
        what = fault.message or fault.node or "every message"
        self.event(t_s, BUS_FAULT_START, f"{fault.kind} {what} ({fault.direction})", **info)
        if fault.for_s is not None:
            self.event(t_s + fault.for_s, BUS_FAULT_END, f"{fault.kind} {what} ends", **info)

    def drive_fault(self, t_s: float, axis: str) -> None:
        self.event(t_s, DRIVE_FAULT, f"drive fault on {axis}", axis=axis)

    # -- the record -----------------------------------------------------------------------
    def finalise(self) -> RunRecord:
        """The arrays; a force_cap_exceeded event is added from the forces when none was given."""
        t = np.asarray(self._t, dtype=np.float64)
        n = len(t)
        sides: dict[str, SideRecord] = {}
        for name in self.side_names:
            ss = self._side[name]
            q = np.array([s.q_meas_rad for s in ss], dtype=np.float64).reshape(n, 3)
            pose = np.array([s.handle_pose for s in ss], dtype=np.float64).reshape(n, 3)
            speed = np.array(
                [math.nan if s.handle_speed_m_s is None else s.handle_speed_m_s for s in ss],
                dtype=np.float64,
            )
            missing = np.isnan(speed) & np.isfinite(pose[:, :2]).all(axis=1)
            if missing.any() and n >= 2:
                speed = np.where(missing, handle_speed_from_pose(t, pose), speed)
            pred = np.full((n, 3), np.nan)
            have = np.zeros(n, dtype=bool)
            for i, s in enumerate(ss):
                if s.q_pred_rad is not None:
                    pred[i] = s.q_pred_rad
                    have[i] = True
            sides[name] = SideRecord(
                q_meas_rad=q,
                handle_pose=pose,
                handle_speed_m_s=speed,
                handle_force_N=np.array([s.handle_force_N for s in ss], dtype=np.float64),
                q_pred_rad=pred,
                predicted=have,
                drives_enabled=np.array([s.drives_enabled for s in ss], dtype=bool),
            )
        for plan, start, end in self._plans:
            stop = start + float(plan.duration_s)
            if end is not None:
                stop = min(stop, end)
            inside = (t >= start - 1e-12) & (t <= stop + 1e-12)
            if not inside.any():
                continue
            for i, name in enumerate(self.side_names):
                q, _, _ = plan.joints(t[inside] - start, i)
                sides[name].q_pred_rad[inside] = q
                sides[name].predicted[inside] = True
        tail = TailRecord(
            true_rad=np.array([s.true_rad for s in self._tail], dtype=np.float64),
            reported_rad=np.array([s.reported_rad for s in self._tail], dtype=np.float64),
            target_rad=np.array([s.target_rad for s in self._tail], dtype=np.float64),
        )
        tl = self._timeline
        timeline = Timeline(
            t_s=np.array([e[0] for e in tl], dtype=np.float64),
            state=np.array([e[1] for e in tl], dtype=np.int64),
            mode=np.array([e[2] for e in tl], dtype=np.int64),
            fault=np.array([e[3] for e in tl], dtype=np.int64),
            cycle_count=np.array([e[4] for e in tl], dtype=np.int64),
            phase=np.array([e[5] for e in tl], dtype=np.float64),
        )
        events = sorted(self._events, key=lambda e: e.t_s)
        cap = self.limits.force_cap_N
        if math.isfinite(cap) and not any(e.kind == FORCE_CAP_EXCEEDED for e in events):
            events = sorted([*events, *force_cap_events(t, sides, cap)], key=lambda e: e.t_s)
        load_mean = self._load_mean
        return RunRecord(
            scenario=self.scenario,
            arm=self.arm,
            dt_s=self.dt_s,
            t_s=t,
            sides=sides,
            tail=tail,
            timeline=timeline,
            limits=self.limits,
            refusals=list(self._refusals),
            events=events,
            frames={k: np.asarray(v, dtype=np.float64) for k, v in self._frames.items()},
            cycle_s=dict(self.cycle_s),
            send_type=dict(self.send_type),
            senders=dict(self.senders),
            rejections=sorted(self._rejections, key=lambda r: r.t_s),
            rx_rejected=dict(self._rx_rejected),
            bus_load_t_s=np.asarray(self._load_t, dtype=np.float64),
            bus_load_pct=np.asarray(self._load, dtype=np.float64),
            bus_load_mean_pct=load_mean,
        )


def handle_speed_from_pose(t_s: FloatArray, pose: FloatArray) -> FloatArray:
    """|d(px, py)/dt| by central differences (one-sided at the ends)."""
    if len(t_s) < 2:
        return np.zeros(len(t_s))
    v = np.gradient(pose[:, :2], t_s, axis=0)
    return np.asarray(np.hypot(v[:, 0], v[:, 1]), dtype=np.float64)


def force_cap_events(t_s: FloatArray, sides: Mapping[str, SideRecord], cap_N: float) -> list[Event]:
    """The first sample where any handle's force exceeds ``cap_N``, as an event (or none)."""
    best: tuple[float, str, float] | None = None
    for name, s in sides.items():
        over = np.flatnonzero(np.nan_to_num(s.handle_force_N, nan=0.0) > cap_N)
        if over.size and (best is None or t_s[over[0]] < best[0]):
            best = (float(t_s[over[0]]), name, float(s.handle_force_N[over[0]]))
    if best is None:
        return []
    t, side, force = best
    detail = f"{side} handle force {force:.1f} N > cap {cap_N:g} N"
    return [Event(t, FORCE_CAP_EXCEEDED, detail, {"side": side, "force_N": force})]


__all__ = [
    "BUS_FAULT_END",
    "BUS_FAULT_START",
    "DRIVE_FAULT",
    "ESTOP_PRESS",
    "ESTOP_RELEASE",
    "EVENT_KINDS",
    "FORCE_CAP_EXCEEDED",
    "HEARTBEAT_LOSS_END",
    "HEARTBEAT_LOSS_START",
    "Event",
    "Limits",
    "RecordBuilder",
    "Refusal",
    "Rejection",
    "RunRecord",
    "SideRecord",
    "SideSample",
    "TailRecord",
    "TailSample",
    "Timeline",
    "force_cap_events",
    "handle_speed_from_pose",
    "ranges_array",
]
