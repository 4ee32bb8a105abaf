"""Building a run record while the run goes on (:class:`RecordBuilder`)."""

from __future__ import annotations

import logging
import math
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from bench.device.axes import SIDES
from bench.device.model import ArmModel
from bench.scenario.record.model import (
    BUS_FAULT_END,
    BUS_FAULT_START,
    DEFAULT_DT_S,
    DRIVE_FAULT,
    ESTOP_PRESS,
    ESTOP_RELEASE,
    EVENT_KINDS,
    FORCE_CAP_EXCEEDED,
    HEARTBEAT_LOSS_END,
    HEARTBEAT_LOSS_START,
    HMI_COMMAND,
    SETUP_TARGETS,
    CommandSeries,
    Event,
    FloatArray,
    Limits,
    Refusal,
    Rejection,
    Reply,
    RunRecord,
    SetupRecord,
    SideRecord,
    TailRecord,
    Timeline,
    ranges_array,
)

log = logging.getLogger(__name__)


_NAN3 = (math.nan, math.nan, math.nan)


@dataclass(frozen=True)
class SideSample:
    """One side at one sample time. ``handle_speed_m_s`` None: from the pose's differences."""

    q_meas_rad: Sequence[float]
    handle_pose: Sequence[float]
    handle_force_N: float = 0.0
    handle_speed_m_s: float | None = None
    drives_enabled: bool = True
    q_pred_rad: Sequence[float] | None = None
    handle_force_xz_N: tuple[float, float] = (math.nan, math.nan)
    #: the handle axes X, Z, phi as the drives measure them (m, m, rad)
    axis_pos: tuple[float, float, float] = _NAN3
    #: the true patient against its anatomical range and on the machine (ArmTruth; NaN: unknown)
    passive_moment_Nm: tuple[float, float, float] = _NAN3
    range_excursion_rad: tuple[float, float, float] = _NAN3
    glenohumeral_offset_m: tuple[float, float, float] = _NAN3
    hand_on_grip_shift_m: tuple[float, float] = (math.nan, math.nan)

    @classmethod
    def from_truth(
        cls,
        arm: Any,
        *,
        handle_force_N: float = 0.0,
        handle_speed_m_s: float | None = None,
        drives_enabled: bool = True,
        q_pred_rad: Sequence[float] | None = None,
        handle_force_xz_N: tuple[float, float] = (math.nan, math.nan),
        axis_pos: tuple[float, float, float] = _NAN3,
    ) -> SideSample:
        """From a :class:`bench.plant.truth.ArmTruth` (``ground_truth.arms[side]``)."""
        return cls(
            q_meas_rad=tuple(arm.q_rad),
            handle_pose=tuple(arm.handle_pose),
            handle_force_N=handle_force_N,
            handle_speed_m_s=handle_speed_m_s,
            drives_enabled=drives_enabled,
            q_pred_rad=q_pred_rad,
            handle_force_xz_N=handle_force_xz_N,
            axis_pos=axis_pos,
            passive_moment_Nm=getattr(arm, "passive_moment_Nm", _NAN3),
            range_excursion_rad=getattr(arm, "range_excursion_rad", _NAN3),
            glenohumeral_offset_m=getattr(arm, "glenohumeral_offset_m", _NAN3),
            hand_on_grip_shift_m=getattr(arm, "hand_on_grip_shift_m", (math.nan, math.nan)),
        )


@dataclass(frozen=True)
class TailSample:
    true_rad: float
    reported_rad: float
    target_rad: float = math.nan


class RecordBuilder:
    """Collects a run incrementally; :meth:`finalise` gives the :class:`RunRecord`.

    Typical use by the runner::

        b = RecordBuilder(device.arm, scenario=s.full_id, limits=Limits.from_device(device))
        every control period:   b.sample(t, left=SideSample(...), right=SideSample(...),
                                         tail=TailSample(...), setup=(lift, height, fore_aft))
        every bench-side frame: b.rx(rx_frame)          # times, rejections, state, replies,
                                                        # the controller's commands
        every frame it sends:   b.tx(message, t)        # send times
        on a START:             b.set_rom(step.rom)
        what the bench does:    b.hmi_command(t, ...) / b.estop(t, True) / b.heartbeat_loss(...)
                                b.bus_fault(t, step.fault) / b.drive_fault(t, axis)
        once a second:          b.bus_load_sample(t, 100 * meter.load(t))
        at the end:             b.rx_stats(port.stats); b.bus_load_mean(100 * meter.mean_load(T))
                                b.predict(plan, start_s)   # a session's predicted motion
                                record = b.finalise()

    Frames are classified by their roles (:class:`bench.protocol.views.Views` of ``binding``),
    never by a DBC message name.
    """

    def __init__(
        self,
        arm: ArmModel,
        *,
        scenario: str = "",
        dt_s: float = DEFAULT_DT_S,
        limits: Limits | None = None,
        binding: Any = None,
        codec: Any = None,
        sides: Sequence[str] = SIDES,
        true_arm: ArmModel | None = None,
        trajectory: Any = None,
        clock: str = "virtual",
        patient_model: str = "rigid",
        anatomical_range_rad: Any = None,
    ) -> None:
        self.arm = arm
        self.patient_model = patient_model
        self.anatomical_range_rad = ranges_array(anatomical_range_rad)
        self.trajectory = trajectory
        self.clock = clock
        self.true_arm = true_arm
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
        self._setup: list[tuple[float, float, float]] = []
        self._timeline: list[tuple[float, int, int, int, int, float]] = []
        self._replies: list[Reply] = []
        self._last_reply: tuple[float, ...] | None = None
        self._events: list[Event] = []
        self._frames: dict[str, list[float]] = {}
        self._frames_tx: dict[str, list[float]] = {}
        #: the handle force frames the bench's sensors sent: side -> [t_s, fx, fz] per frame
        self._force_tx: dict[str, list[tuple[float, float, float]]] = {}
        self._force_msgs: dict[int, tuple[str, Any]] = {}  # frame id -> (side, view)
        self._codec: Any = None
        self._commands: dict[str, list[tuple[float, int, float, float]]] = {}
        self._rejections: list[Rejection] = []
        self._rx_rejected: Counter[str] = Counter()
        self._load_t: list[float] = []
        self._load: list[float] = []
        self._load_mean = math.nan
        self._lag: list[tuple[float, float]] = []
        self._heartbeat: list[tuple[float, float, float]] = []
        self._telemetry: list[tuple[float, float, float, float]] = []
        self._plans: list[tuple[Any, float, float | None]] = []
        self.alignment: list[dict[str, Any]] = []
        self.cycle_s: dict[str, float] = {}
        self.send_type: dict[str, str] = {}
        self.senders: dict[str, str] = {}
        self._names: dict[int, str] = {}
        self._views: Any = None
        self.protocol_dbc: tuple[int, int, int] = (0, 0, 0)
        self._protocol: list[list[float]] = []
        self._last_protocol: dict[str, tuple[float, ...]] = {}
        self._protocol_info(binding, codec)

    def _protocol_info(self, binding: Any, codec: Any) -> None:
        if binding is None:
            try:
                from bench.canbus.binding import load_binding

                binding = load_binding()
            except Exception as exc:  # no DBC: cycle times and roles stay unknown
                log.warning("run record without the protocol: %s", exc)
                return
        from bench.protocol.views import Views

        self._views = Views(binding)
        codec = codec or binding.codec
        self._codec = codec
        self.protocol_dbc = tuple(codec.protocol_version)
        for spec in codec.messages:
            self._names[spec.frame_id] = spec.name
            view = self._views.view(spec.name)
            if view is not None and view.group == "reading" and view.device.endswith(".force"):
                self._force_msgs[spec.frame_id] = (view.device.split(".")[0], view)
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
        setup: tuple[float, float, float] | None = None,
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
        self._setup.append(setup or (math.nan, math.nan, math.nan))

    def set_rom(self, rom: Any) -> None:
        """The session's range of motion (RangeOfMotion or JointRanges; None: the machine's)."""
        self.limits.rom_rad = ranges_array(rom)

    def predict(self, plan: Any, start_s: float, end_s: float | None = None) -> None:
        """Predicted joints from a session's motion (a :class:`bench.kinematics.session.CrawlPlan`)
        started at bench time ``start_s``.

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
        return tuple(Refusal(r.t_s, r.command, r.reason) for r in self._replies if _refused(r))

    @property
    def replies(self) -> tuple[Reply, ...]:
        return tuple(self._replies)

    def refusal(self, t_s: float, command: int, reason: int) -> None:
        """A refused command (for tests and records built by hand)."""
        seq = self._replies[-1].sequence + 1 if self._replies else 1
        self._replies.append(Reply(float(t_s), int(command), False, int(reason), seq))

    def carry_over_replies(self) -> tuple[Reply, ...]:
        """Take the replies recorded so far out of the answers and return them: before the
        console's first command they are a long-running firmware's last answer from before
        this record, repeated on the reply's cycle (its CAN frames stay in the log). The last
        one stays the reference a new answer differs from."""
        gone, self._replies = tuple(self._replies), []
        return gone

    def reply(self, t_s: float, command: int, accepted: bool, reason: int, sequence: int) -> None:
        self._replies.append(
            Reply(float(t_s), int(command), bool(accepted), int(reason), int(sequence))
        )

    def command(
        self, axis: str, t_s: float, command: int, position: float, velocity: float
    ) -> None:
        """One command frame of the controller for ``axis`` (a setpoint, a stepper command)."""
        self._commands.setdefault(axis, []).append(
            (float(t_s), int(command), float(position), float(velocity))
        )

    def rx(self, f: Any) -> None:
        """One :class:`bench.canbus.port.RxFrame` from the bench side's ``poll``.

        Counts its time, or its rejection; the controller's state goes into the timeline, its
        command replies into the replies (a new Sequence or Command), its setpoints and stepper
        commands into the commands. Frames that failed their checks count only as rejections.
        """
        t = float(f.time_s)
        if f.decoded is None:
            self.rejection(t, f.kind, f.name)
            return
        name = f.decoded.name
        self.frame(name, t)
        view = self._views.view(name) if self._views is not None else None
        if view is None:
            return
        v = view.values(f.decoded.values)
        dev, group = view.device, view.group
        if dev == "controller":
            if group == "state":
                self.controller_state(
                    t,
                    int(v.get("state", 0)),
                    int(v.get("mode", 0)),
                    int(v.get("fault", 0)),
                    int(v.get("cycle_count", 0)),
                    float(v.get("phase", 0.0)),
                )
            elif group == "reply":
                key = (float(v.get("sequence", 0)), float(v.get("command", 0)))
                if key != self._last_reply:
                    self._last_reply = key
                    self.reply(
                        t,
                        int(v.get("command", 0)),
                        bool(int(v.get("accepted", 0))),
                        int(v.get("reason", 0)),
                        int(v.get("sequence", 0)),
                    )
            if group == "telemetry":
                self._telemetry.append((
                    t,
                    float(v.get("tracking_error_left", math.nan)),
                    float(v.get("tracking_error_right", math.nan)),
                    float(v.get("peak_force", math.nan)),
                ))  # fmt: skip
            if group == "heartbeat":
                self._heartbeat.append(
                    (t, float(v.get("state", math.nan)), float(v.get("fault", math.nan)))
                )
            if group in ("protocol", "heartbeat"):
                major = v.get("major", v.get("protocol_major"))
                minor = v.get("minor", v.get("protocol_minor"))
                if major is not None and minor is not None:
                    got = (float(major), float(minor), float(v.get("patch", -1)))
                    if got != self._last_protocol.get(group):
                        self._last_protocol[group] = got
                        self._protocol.append([t, *got])
        elif group == "setpoint":
            self.command(
                dev,
                t,
                int(v.get("command", -1)),
                float(v.get("position", math.nan)),
                float(v.get("velocity", math.nan)),
            )
        elif dev == "tail.bend" and group == "command":
            self.command(
                dev,
                t,
                int(v.get("command", -1)),
                float(v.get("target", math.nan)),
                float(v.get("max_velocity", math.nan)),
            )

    def tx(self, msg: Any, t_s: float) -> None:
        """A frame the bench side sent (a ``CanPort.tx_taps`` callback)."""
        name = self._names.get(msg.arbitration_id)
        if name is not None:
            self._frames_tx.setdefault(name, []).append(float(t_s))
        force = self._force_msgs.get(msg.arbitration_id)
        if force is not None:
            side, view = force
            try:
                v = view.values(self._codec.decode(msg.arbitration_id, msg.data).values)
            except Exception:  # a frame the bench corrupted on purpose: not a reading
                return
            self._force_tx.setdefault(side, []).append(
                (float(t_s), float(v.get("fx", math.nan)), float(v.get("fz", math.nan)))
            )

    def rx_stats(self, stats: Any) -> None:
        """Totals of a :class:`bench.canbus.port.RxStats` (rejected frames by kind)."""
        self._rx_rejected = Counter({str(k): int(n) for k, n in stats.rejected.items()})

    def bus_load_sample(self, t_s: float, pct: float) -> None:
        """The sliding-window bus load (``100 * BusLoadMeter.load(t)``) at ``t_s``."""
        self._load_t.append(float(t_s))
        self._load.append(float(pct))

    def wall_clock_lag(self, rows: Sequence[tuple[float, float]]) -> None:
        """On the realtime clock: the rig's lateness, [t_s, lag_s] per window."""
        self._lag = [(float(t), float(lag)) for t, lag in rows]

    def bus_load_mean(self, pct: float) -> None:
        self._load_mean = float(pct)

    # -- events ---------------------------------------------------------------------------
    def event(self, t_s: float, kind: str, detail: str = "", **info: Any) -> None:
        if kind not in EVENT_KINDS:
            raise ValueError(f"unknown event kind '{kind}' (kinds: {', '.join(EVENT_KINDS)})")
        self._events.append(Event(float(t_s), kind, detail, info))

    def hmi_command(self, t_s: float, command: int, name: str, **params: Any) -> None:
        """A console command the bench sent (``name``: its lower-case name), with its values."""
        text = " ".join(
            f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in params.items()
        )
        self.event(
            t_s,
            HMI_COMMAND,
            f"hmi {name} {text}".strip(),
            command=int(command),
            name=name,
            **params,
        )

    def setup_targets(self, t_s: float, targets: Mapping[str, float]) -> None:
        self.event(t_s, SETUP_TARGETS, "setup targets", **dict(targets))

    def estop(self, t_s: float, pressed: bool) -> None:
        self.event(t_s, ESTOP_PRESS if pressed else ESTOP_RELEASE, "e-stop button")

    def heartbeat_loss(
        self, t_s: float, node: str, for_s: float | None = None, message: str | None = None
    ) -> None:
        """The heartbeat (``message``) of ``node`` stops at ``t_s``; resumes ``for_s`` later."""
        info = {"node": node, "message": message} if message else {"node": node}
        self.event(t_s, HEARTBEAT_LOSS_START, f"{node} heartbeat stops", **info)
        if for_s is not None:
            self.event(t_s + for_s, HEARTBEAT_LOSS_END, f"{node} heartbeat resumes", **info)

    def bus_fault(self, t_s: float, fault: Any, **about: Any) -> None:
        """A :class:`bench.scenario.BusFault` injected at ``t_s`` (start and, with for_s, end);
        ``about``: what the fault's frames are (``group``, ``device``, ``heartbeat``)."""
        info = {
            "fault": fault.kind,
            "message": fault.message,
            "node": fault.node,
            "direction": fault.direction,
            "every": fault.every,
            **about,
        }
        what = fault.message or fault.node or "every message"
        self.event(t_s, BUS_FAULT_START, f"{fault.kind} {what} ({fault.direction})", **info)
        if fault.for_s is not None:
            self.event(t_s + fault.for_s, BUS_FAULT_END, f"{fault.kind} {what} ends", **info)

    def drive_fault(
        self,
        t_s: float,
        axis: str,
        status_message: str | None = None,
        for_s: float | None = None,
    ) -> None:
        info: dict[str, Any] = {"axis": axis}
        if status_message:
            info["status_message"] = status_message
        if for_s is not None:
            info["for_s"] = for_s  # no FaultReset clears it before t_s + for_s
        self.event(t_s, DRIVE_FAULT, f"drive fault on {axis}", **info)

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
                handle_force_xz_N=_rows(ss, "handle_force_xz_N", n, 2),
                axis_pos=_rows(ss, "axis_pos", n, 3),
                passive_moment_Nm=_rows(ss, "passive_moment_Nm", n, 3),
                range_excursion_rad=_rows(ss, "range_excursion_rad", n, 3),
                glenohumeral_offset_m=_rows(ss, "glenohumeral_offset_m", n, 3),
                hand_on_grip_shift_m=_rows(ss, "hand_on_grip_shift_m", n, 2),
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
            margin = self.limits.force_cap_margin_N
            events = sorted(
                [*events, *force_cap_events(t, sides, cap, margin)], key=lambda e: e.t_s
            )
        commands = {
            axis: CommandSeries(
                t_s=np.array([r[0] for r in rows], dtype=np.float64),
                command=np.array([r[1] for r in rows], dtype=np.int64),
                position=np.array([r[2] for r in rows], dtype=np.float64),
                velocity=np.array([r[3] for r in rows], dtype=np.float64),
            )
            for axis, rows in self._commands.items()
        }
        setup = SetupRecord(np.array(self._setup, dtype=np.float64).reshape(n, 3))
        return RunRecord(
            scenario=self.scenario,
            arm=self.arm,
            dt_s=self.dt_s,
            t_s=t,
            sides=sides,
            tail=tail,
            timeline=timeline,
            limits=self.limits,
            refusals=list(self.refusals),
            events=events,
            frames={k: np.asarray(v, dtype=np.float64) for k, v in self._frames.items()},
            cycle_s=dict(self.cycle_s),
            send_type=dict(self.send_type),
            senders=dict(self.senders),
            rejections=sorted(self._rejections, key=lambda r: r.t_s),
            rx_rejected=dict(self._rx_rejected),
            bus_load_t_s=np.asarray(self._load_t, dtype=np.float64),
            bus_load_pct=np.asarray(self._load, dtype=np.float64),
            bus_load_mean_pct=self._load_mean,
            replies=list(self._replies),
            commands=commands,
            frames_tx={k: np.asarray(v, dtype=np.float64) for k, v in self._frames_tx.items()},
            force_frames={
                k: np.asarray(v, dtype=np.float64).reshape(-1, 3) for k, v in self._force_tx.items()
            },
            setup=setup,
            true_arm=self.true_arm,
            patient_model=self.patient_model,
            anatomical_range_rad=self.anatomical_range_rad,
            alignment=list(self.alignment),
            trajectory=self.trajectory,
            clock=self.clock,
            protocol_dbc=self.protocol_dbc,
            protocol_seen=[list(x) for x in self._protocol],
            lag_t_s=np.array([r[0] for r in self._lag], dtype=np.float64),
            lag_s=np.array([r[1] for r in self._lag], dtype=np.float64),
            controller_heartbeat=np.array(self._heartbeat, dtype=np.float64).reshape(-1, 3),
            controller_telemetry=np.array(self._telemetry, dtype=np.float64).reshape(-1, 4),
        )


def _rows(samples: Sequence[SideSample], attr: str, n: int, width: int) -> FloatArray:
    """(n, width): one field of every sample."""
    return np.array([getattr(s, attr) for s in samples], dtype=np.float64).reshape(n, width)


def _refused(r: Reply) -> bool:
    # the reply before any command says Accepted 0, Reason NONE
    return not r.accepted and r.reason != 0


def handle_speed_from_pose(t_s: FloatArray, pose: FloatArray) -> FloatArray:
    """|d(px, py)/dt| by central differences (one-sided at the ends)."""
    if len(t_s) < 2:
        return np.zeros(len(t_s))
    v = np.gradient(pose[:, :2], t_s, axis=0)
    return np.asarray(np.hypot(v[:, 0], v[:, 1]), dtype=np.float64)


def force_cap_events(
    t_s: FloatArray, sides: Mapping[str, SideRecord], cap_N: float, margin_N: float = 0.0
) -> list[Event]:
    """The first sample where any handle's force exceeds ``cap_N`` by ``margin_N`` (the noise
    margin, :attr:`Limits.force_cap_margin_N`), as an event (or none)."""
    best: tuple[float, str, float] | None = None
    for name, s in sides.items():
        over = np.flatnonzero(np.nan_to_num(s.handle_force_N, nan=0.0) > cap_N + margin_N)
        if over.size and (best is None or t_s[over[0]] < best[0]):
            best = (float(t_s[over[0]]), name, float(s.handle_force_N[over[0]]))
    if best is None:
        return []
    t, side, force = best
    beyond = f" + {margin_N:.2f} N of sensor noise" if margin_N > 0 else ""
    detail = f"{side} handle force {force:.1f} N > cap {cap_N:g} N{beyond}"
    return [Event(t, FORCE_CAP_EXCEEDED, detail, {"side": side, "force_N": force})]


__all__ = [
    "BUS_FAULT_END",
    "BUS_FAULT_START",
    "DRIVE_FAULT",
    "ESTOP_PRESS",
    "ESTOP_RELEASE",
    "HEARTBEAT_LOSS_END",
    "HEARTBEAT_LOSS_START",
    "RecordBuilder",
    "SideSample",
    "TailSample",
    "force_cap_events",
    "handle_speed_from_pose",
]
