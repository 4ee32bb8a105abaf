"""The reference controller: what the trainer's firmware must do, speaking only CAN.

One :meth:`ReferenceController.step` is one control cycle (5 ms by default):

1. read every frame that arrived (drive, stepper, setup and force status, safety status,
   heartbeats, HMI commands), with the end-to-end checks of :class:`~bench.canbus.CanPort`;
2. monitor: e-stop, heartbeat deadlines, drive faults, handle force cap, repeated end-to-end
   failures; each drives the session state machine (:mod:`bench.controller.states`);
3. act on a new HMI command (answered on the controller's reply, ``controller.reply``);
4. compute this cycle's setpoints from the active motion (setup approach, crawl plan,
   admittance, stop ramp), check them against the range of motion, the machine ranges and the
   velocity limits, and send them with the state and heartbeat frames due this cycle.

It names no DBC message or signal: it finds them through the binding's roles
(:class:`~bench.controller.inputs.Wiring`), so it runs on another team's DBC given its binding.
It never touches the plant. It runs in-process on the bench clock (``step`` called by the bench
every period) or standalone on the wall clock (``bench firmware --bus SPEC``).

Deadlines (documented for the firmware team, checked by the scenarios):
- e-stop seen on the safety node's status: drives disabled in the same cycle;
- HMI heartbeat missing for ``hmi_timeout_s`` (0.3 s, three cycles of 100 ms): controlled stop
  along the crawl path over ``safety_ramp_s`` (0.5 s), then FAULT: still within 0.8 s;
- a node's heartbeat missing for ``node_timeout_s`` (0.3 s), or a drive's status for
  ``status_timeout_s`` (0.05 s, ten cycles of 5 ms): the same controlled stop, then FAULT;
- handle force above ``force_cap_N`` (150 N): the same controlled stop (0.5 s), then FAULT;
- ``e2e_max_in_row`` consecutive end-to-end failures of one message, or a drive in FAULT:
  FAULT at once, drives disabled.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable

import numpy as np

from bench.canbus.binding import Binding, load_binding
from bench.canbus.clock import to_ns
from bench.canbus.port import CanPort, RxFrame
from bench.controller.config import MODES, ControllerConfig
from bench.controller.geometry import (
    SetupPose,
    axes_to_pose,
    pose_to_axes,
    pose_to_axes_one,
    velocity_to_axes_one,
)
from bench.controller.inputs import DriveIn, HmiIn, Wiring
from bench.controller.limits import SetpointLimits
from bench.controller.monitor import Plausibility, Seen, monitor, passive_crawl, plausibility
from bench.controller.states import (
    Command,
    FaultCode,
    Mode,
    Outcome,
    Reject,
    SessionEvent,
    SessionStateMachine,
    State,
)
from bench.device import load_device
from bench.device.axes import SERVO_AXES, SIDES
from bench.device.model import JOINTS, ArmModel, Device, JointRanges, Range, SetupAxis
from bench.kinematics import ik
from bench.kinematics.session import (
    BendPlan,
    CrawlPlan,
    quintic_move_time,
    quintic_step_at,
    stop_ramp_at,
)
from bench.kinematics.single import (
    crawl_one,
    fk_one,
    handle_velocity_one,
)
from bench.protocol import (
    DriveCommand,
    DriveState,
    SetupCommand,
    SetupState,
    StepperCommand,
    StepperState,
)
from bench.protocol.views import Views

log = logging.getLogger(__name__)

_ENABLE_OPERATION = int(DriveCommand.ENABLE_OPERATION)
_DRIVE_FAULT = int(DriveState.FAULT)
_FAULTED_STATES = (State.FAULT, State.ESTOP_LATCHED, State.BOOT)  # every drive commanded off
#: a node left in its fault is reset before the machine is set up again, never during a session
_RESETTING_STATES = (State.IDLE, State.SETUP)
#: the share of a setup axis's top speed its path may ask (the actuator then keeps up)
_SETUP_SPEED_SHARE = 0.9
#: setup moves up to this (m) are left to the actuator (a support settling after an e-stop):
#: at its own speed it is back within half a second
_SETUP_PATH_MIN_M = 0.005
#: an approach's stop reaches its deceleration bound in this long (s), and leaves it so
_STOP_RISE_S = 0.05
#: START samples the crawl's handle path this often (s) against the machine travel
_TRAVEL_STEP_S = 0.01
#: the setup axes, as SetupPose and the device's setup_axes name them
_SETUP_AXES = ("bed_lift", "support_height", "support_fore_aft")


Motion = Callable[[float], tuple[np.ndarray, np.ndarray]]  # t -> (positions (6,), velocities)

_REPLY = "controller.reply"


class ReferenceController:
    """The executable model of the trainer firmware (see the module docstring)."""

    def __init__(
        self,
        port: CanPort,
        device: Device | None = None,
        config: ControllerConfig | None = None,
        binding: Binding | None = None,
    ) -> None:
        self.port = port
        self.clock = port.clock
        self.device = device or load_device()
        self.cfg = config or ControllerConfig()
        self.sm = SessionStateMachine()
        self.codec = port.codec
        self.wiring = Wiring(Views(binding or load_binding()))
        self.drives = {axis: DriveIn() for axis in SERVO_AXES}
        self.heartbeat_t: dict[str, float] = {}
        self.hmi = HmiIn()
        self.hmi_t: float | None = None
        self.force = {side: (0.0, 0.0) for side in SIDES}
        self.estop = False
        self.setup_meas: SetupPose | None = None
        self.stepper_pos = 0.0
        #: the stepper's and the setup actuators' last reported state (a fault is reset after
        #: RESET on a rising edge: every other frame while it lasts, see _node_fault_reset)
        self.node_state = {"tail.bend": 0, "setup": 0}
        self._reset_phase = {"tail.bend": False, "setup": False}
        self.e2e_in_row: dict[str, int] = {}
        self.start_t = self.clock.now_s
        self.reply: dict[str, float] = {"command": 0, "accepted": 0, "reason": 0, "sequence": 0}
        self._reply_due = False
        self._last_cmd = 0
        self._fault_reset_cycles = 0
        self._due: dict[str, int] = {}
        self.setpoints = np.full(6, math.nan)
        self.setpoint_vel = np.zeros(6)
        self.motion: Motion | None = None
        self.motion_end = math.inf
        self.plan: CrawlPlan | None = None
        self.plan_t0 = 0.0
        self.bend: BendPlan | None = None
        self.bend_t0 = 0.0
        self.setup_pose = SetupPose.default(self.device)
        self.active_s = 0.0  # active mode: crawl time along the path and its rate
        self.active_rate = 0.0
        self._active_stopping = False
        self._force_tare: dict[str, tuple[float, float]] | None = None
        self.cycle_count = 0
        self.phase = 0.0
        self.peak_force = 0.0
        self.errors: list[str] = []
        self._cycle_ns = to_ns(self.cfg.period_s)
        self._lost_logged: set[str] = set()
        self._over_cap = False  # the last cycle saw a handle force above the cap, moving
        self._boot_warned = False  # the slow boot was logged
        #: REQ-SAFE-013: the handle forces at the crawl's start, and since when they are off
        self._plausible = Plausibility()
        self._stop_pending = False  # a monitor stop began this cycle: ramp it in _control
        self._setup_wait_t: float | None = None  # when SETUP began waiting for drives in FAULT
        #: the tail's way back to 0 after a stopped bend: (start angle, start time, duration)
        self._bend_return: tuple[float, float, float] | None = None
        #: SETUP's path of the setup axes: (from, to, start time, duration)
        self._setup_path: tuple[SetupPose, SetupPose, float, float] | None = None
        self.limits = SetpointLimits(self.device, self.cfg)
        #: each axis's deceleration bound in an approach's stop (SERVO_AXES order)
        c = self.cfg
        self._stop_accel = np.array([c.approach_accel, c.approach_accel, c.approach_accel_rot] * 2)
        #: the messages sent at their own cycle, after the setpoints: (the message's
        #: ``device.group`` key, its values by field, its cycle in ns); _sent gives each key's
        #: view and whether its values are saturated into their signals' ranges
        cyclic: tuple[tuple[str, Callable[[], dict[str, float]], bool], ...] = (
            ("controller.state", self._state_values, False),
            (_REPLY, self._reply_values, False),
            ("controller.telemetry", self._telemetry, True),
            ("controller.heartbeat", self._heartbeat, False),
            ("controller.protocol", self._version, False),
            ("tail.bend.command", self._stepper, True),
            ("setup.command", self._setup_cmd, False),
        )
        out = self.wiring.out
        self._cyclic: list[tuple[str, Callable[[], dict[str, float]], int]] = [
            (key, values, to_ns(self.codec.spec(out(key).message).cycle_s or 0.1))
            for key, values, _ in cyclic
        ]
        self._sent = {key: (out(key), clip) for key, _, clip in cyclic}

    # ---------------------------------------------------------------------------- helpers
    @property
    def sent_messages(self) -> tuple[str, ...]:
        """The DBC messages the controller sends: its setpoints, then its cyclic messages."""
        return (*(w[0] for w in self.wiring.setpoint.values()),
                *(v.message for v, _ in self._sent.values()))  # fmt: skip

    def role_of(self, message: str) -> tuple[str, str]:
        """A message's (device, group) as the binding names it; ("", "") for one unbound."""
        view = self.wiring.views.view(message)
        return (view.device, view.group) if view is not None else ("", "")

    @property
    def arm(self) -> ArmModel:
        base = self.device.arm
        if self.hmi.patient is None:
            return base
        l1, l2, l3, l4 = self.hmi.patient
        return ArmModel(l1, l2, l3, l4, base.ranges)

    @property
    def state(self) -> State:
        return self.sm.state

    def _now(self) -> float:
        return self.clock.now_s

    # ---------------------------------------------------------------------------- receive
    def _receive(self, now: float) -> None:
        for f in self.port.poll():
            try:
                self._on_frame(f, now)
            except Exception as exc:  # a decoding surprise must not stop the control loop
                log.exception("controller: frame %s", f.name)
                self.errors.append(f"{f.name}: {exc}")

    def _on_frame(self, f: RxFrame, now: float) -> None:
        name = f.name
        if name is None:
            return
        if f.decoded is None:
            if f.kind in ("crc", "counter_repeated", "counter_skipped", "range", "dlc"):
                n = self.e2e_in_row.get(name, 0) + 1
                self.e2e_in_row[name] = n
                if n >= self.cfg.e2e_max_in_row:
                    log.error("controller: %d bad %s frames in a row (%s)", n, name, f.kind)
                    self.sm.fail(FaultCode.E2E, controlled=False)
            return
        self.e2e_in_row[name] = 0
        v = f.decoded.values
        drive = self.wiring.status.get(name)  # the drives' status: most frames of a cycle
        if drive is not None:
            axis, s_state, s_pos, s_vel, s_fault = drive
            d = self.drives[axis]
            d.state, d.position, d.velocity = int(v[s_state]), v[s_pos], v[s_vel]
            d.fault, d.status_t = int(v[s_fault]), now
            return
        view = self.wiring.inbound.get(name)
        if view is None:
            return
        dev, group = view.device, view.group
        if group == "heartbeat":
            self.heartbeat_t[dev] = now
            if dev == "hmi":
                self.hmi_t = now
            return
        x = view.values(v)
        if dev == "safety":
            self.estop = bool(x["estop_pressed"])
        elif group == "reading":  # a handle's force sensor: "left.force" -> "left"
            self.force[dev.partition(".")[0]] = (x["fx"], x["fz"])
        elif dev == "setup":
            self.setup_meas = SetupPose(x["bed_lift"], x["support_height"], x["support_fore_aft"])
            self.node_state["setup"] = int(x["state"])
        elif dev == "tail.bend":
            self.stepper_pos = x["position"]
            self.node_state["tail.bend"] = int(x["state"])
        elif group == "session":
            self._on_session(x)
        elif group == "rom":  # fields "<joint>.min", "<joint>.max"
            joint = next(iter(x)).partition(".")[0]
            self.hmi.rom[joint] = (x[f"{joint}.min"], x[f"{joint}.max"])
        elif group == "patient":
            self.hmi.patient = (
                x["abdomen_to_shoulder"],
                x["upper_arm"],
                x["forearm"],
                x["wrist_to_grip"],
            )
        elif group == "setup":
            self.hmi.setup = SetupPose(x["bed_lift"], x["support_height"], x["support_fore_aft"])

    def _on_session(self, v: dict[str, float]) -> None:
        h = self.hmi
        h.mode, h.speed_percent = int(v["mode"]), v["speed_percent"]
        h.repetitions, h.bend_rad = int(v["repetitions"]), v["bend_angle"]
        h.hold_s, h.resistance = v["hold_time"], v["resistance"]
        cmd = int(v["command"])
        if cmd != self._last_cmd:
            self._last_cmd = cmd
            if cmd != Command.NONE:
                self._command(cmd)

    # ---------------------------------------------------------------------------- commands
    def _command(self, raw: int) -> None:
        now = self._now()
        try:
            cmd = Command(raw)
        except ValueError:
            self._answer(raw, Outcome(False, Reject.UNKNOWN_COMMAND, f"command {raw}"))
            return
        mode = Mode(self.hmi.mode) if self.hmi.mode in Mode._value2member_map_ else Mode.NONE
        before = self.sm.state
        if cmd is Command.SETUP:
            problem = self._check_setup()
            if problem:  # a setup target outside the machine is never commanded
                self._answer(raw, Outcome(False, Reject.BAD_PARAMETER, problem))
                return
        if cmd is Command.START and before is State.READY:
            problem = self._check_session(mode)
            if problem:
                self._answer(raw, Outcome(False, Reject.BAD_PARAMETER, problem))
                return
        out = self.sm.command(cmd, mode)
        self._answer(raw, out)
        if not out.accepted:
            log.info("controller: %s refused in %s: %s", cmd.name, before.name, out.detail)
            return
        if cmd is Command.SETUP:
            if self._drive_in_fault():  # right after RESET: reset them first, then move
                self._setup_wait_t = now
            else:
                self._begin_setup(now)
        elif cmd is Command.START:
            self._begin_session(now, mode)
        elif cmd is Command.STOP:
            self._begin_stop(now)
        elif cmd is Command.RESET:
            self._fault_reset_cycles = 4
            self._forget_session()

    def _forget_session(self) -> None:
        """RESET: nothing of the session a fault cut short (its motion, plan, stop ramps and
        last commanded velocities) may carry into the next SETUP."""
        self.motion, self.motion_end = None, math.inf
        self.plan = self.bend = None
        self._bend_return = None
        self._stop_pending = self._active_stopping = False
        self.active_s = self.active_rate = 0.0
        self._force_tare = None
        self.setpoints = np.full(6, math.nan)
        self.setpoint_vel = np.zeros(6)

    def _answer(self, raw: int, out: Outcome) -> None:
        self.reply = {
            "command": raw if 0 <= raw <= 4 else 0,
            "accepted": int(out.accepted),
            "reason": int(out.reason),
            "sequence": (int(self.reply["sequence"]) + 1) % 256,
        }
        self._reply_due = True

    def _check_setup(self) -> str:
        """Why the console's setup targets cannot be set up, or '' when they can."""
        p = self.hmi.setup
        if p is None:
            return ""
        m = self.device.machine
        for name, value, r in (
            ("bed lift", p.bed_lift, m.bed.lift_m),
            ("support height", p.support_height, m.abdominal_support.height_m),
            ("support fore-aft", p.support_fore_aft, m.abdominal_support.fore_aft_m),
        ):
            if not r.contains(value, 1e-4):  # a DBC step of slack
                return f"{name} target {value:.4f} m outside [{r.min:g}, {r.max:g}] m"
        return ""

    def _check_session(self, mode: Mode) -> str:
        """Why the session parameters cannot run, or '' when they can."""
        if mode not in MODES:
            return "START needs a training mode"
        if mode in (Mode.PASSIVE_SYNC, Mode.PASSIVE_ALTERNATING, Mode.ACTIVE):
            try:
                plan = self._crawl_plan(mode)
            except ValueError as exc:
                return str(exc)
            return self._travel_problem(plan)
        if mode is Mode.LATERAL_BEND:
            tail = self.device.machine.tail.bend_rad
            if self.hmi.bend_rad == 0.0 or not tail.contains(self.hmi.bend_rad):
                return (
                    f"bend angle {math.degrees(self.hmi.bend_rad):.1f} deg outside "
                    f"(0, {math.degrees(tail.max):.1f}] deg"
                )
        return ""

    def _travel_problem(self, plan: CrawlPlan) -> str:
        """Whether the crawl would take a handle outside the machine's travel from this setup
        (the path is one closed loop: its start ramp and a period sampled every 10 ms)."""
        h = self.device.machine.handle
        travel = ((h.travel_x_m, "x", "m"), (h.travel_z_m, "z", "m"), (h.phi_rad, "phi", "rad"))
        end = min(plan.duration_s, plan.ramp_s + plan.period_s / plan.speed_scale)
        ts = np.arange(int(end / _TRAVEL_STEP_S) + 1) * _TRAVEL_STEP_S
        for i, side in enumerate(SIDES):
            axes = pose_to_axes(self.device, self.setup_pose, plan.handle(ts, i)[0])
            for j, (r, name, unit) in enumerate(travel):
                for value in (float(axes[:, j].min()), float(axes[:, j].max())):
                    if not r.contains(value, 1e-6):
                        return (
                            f"the crawl takes the {side} handle's {name} to {value:.3f} {unit}, "
                            f"outside the machine travel [{r.min:.3f}, {r.max:.3f}] {unit}"
                        )
        return ""

    def _rom(self) -> JointRanges | None:
        if not self.hmi.rom:
            return None
        ranges = []
        for joint, mach in zip(JOINTS, self.device.arm.ranges.as_tuple(), strict=True):
            lo, hi = self.hmi.rom.get(joint, (mach.min, mach.max))
            ranges.append(Range(lo, hi))
        return JointRanges(*ranges)

    def _crawl_plan(self, mode: Mode) -> CrawlPlan:
        return CrawlPlan(
            self.arm,
            self.device.trajectory,
            speed_scale=self.hmi.speed_percent / 100.0,
            repetitions=max(1, self.hmi.repetitions) if self.hmi.repetitions else 10_000,
            alternating=mode is Mode.PASSIVE_ALTERNATING,
            ramp_s=self.cfg.ramp_s,
            rom=self._rom(),
        )

    # ---------------------------------------------------------------------------- motions
    def _current(self) -> np.ndarray:
        """Where the handles are commanded now (or measured, before any command)."""
        meas = np.array([self.drives[a].position for a in SERVO_AXES])
        return np.where(np.isfinite(self.setpoints), self.setpoints, meas)

    def _move_to(self, now: float, target: np.ndarray, setup_to: SetupPose | None = None) -> None:
        """A quintic move of the handles to ``target`` (axis positions).

        In joint space where both ends are arm configurations inside the ranges (a box, so every
        point between stays inside: the patient is never taken out of range on the way), with the
        chain base moving along from the measured setup to ``setup_to``; in axis space otherwise.
        """
        start = self._current()
        if not np.all(np.isfinite(start)):
            start = target.copy()
        c = self.cfg
        dur = c.period_s
        for i, axis in enumerate(SERVO_AXES):
            rot = axis.endswith("phi")
            speed = c.approach_speed_rot if rot else c.approach_speed
            accel = c.approach_accel_rot if rot else c.approach_accel
            dur = max(dur, quintic_move_time(float(target[i] - start[i]), speed, accel))
        setup0 = self.setup_meas or self.setup_pose
        setup1 = setup_to or self.setup_pose
        pathed = setup_to is not None and not self._setup_near(setup0, setup1)
        if pathed:
            # the support carries the patient's shoulder: the setup axes are commanded along
            # the same quintic as the handles' base, slowly enough that they keep up
            for name, setup_axis in self._setup_axes():
                d = getattr(setup1, name) - getattr(setup0, name)
                speed = _SETUP_SPEED_SHARE * setup_axis.max_speed_m_s
                dur = max(dur, quintic_move_time(d, speed, c.approach_accel))
        arm = self.arm
        q0 = [ik(arm, axes_to_pose(self.device, setup0, start[3 * i : 3 * i + 3])) for i in (0, 1)]
        q1 = [ik(arm, axes_to_pose(self.device, setup1, target[3 * i : 3 * i + 3])) for i in (0, 1)]
        joint_space = all(bool(r.ok) for r in (*q0, *q1))
        if joint_space:
            dq = max(float(np.max(np.abs(b.q - a.q))) for a, b in zip(q0, q1, strict=True))
            dur = max(dur, quintic_move_time(dq, c.approach_speed_rot, c.approach_accel_rot))
            qa = [r.q.tolist() for r in q0]
            qb = [r.q.tolist() for r in q1]
            b0 = setup0.base(self.device)
            b1 = setup1.base(self.device)

        def motion(t: float) -> tuple[np.ndarray, np.ndarray]:
            if not joint_space:
                s, ds, _ = quintic_step_at((t - now) / dur)
                return start + (target - start) * s, (target - start) * (ds / dur)
            s1, ds1, _ = quintic_step_at((t - now) / dur)
            rate = ds1 / dur
            bx, bz = b0[0] + (b1[0] - b0[0]) * s1, b0[1] + (b1[1] - b0[1]) * s1
            dbx, dbz = (b1[0] - b0[0]) * rate, (b1[1] - b0[1]) * rate
            out: list[float] = []
            for i in (0, 1):
                a, b = qa[i], qb[i]
                q = (a[0] + (b[0] - a[0]) * s1, a[1] + (b[1] - a[1]) * s1,
                     a[2] + (b[2] - a[2]) * s1)  # fmt: skip
                qd = ((b[0] - a[0]) * rate, (b[1] - a[1]) * rate, (b[2] - a[2]) * rate)
                p = fk_one(arm, q)
                v = handle_velocity_one(arm, q, qd)
                out += (bx + p[0], bz - p[1], p[2], dbx + v[0], dbz - v[1], v[2])
            return np.array(out[0:3] + out[6:9]), np.array(out[3:6] + out[9:12])

        self.motion, self.motion_end = motion, now + dur
        self._setup_path = (setup0, setup1, now, dur) if pathed else None

    def _setup_axes(self) -> list[tuple[str, SetupAxis]]:
        axes = self.device.machine.setup_axes
        return [(n, getattr(axes, n)) for n in _SETUP_AXES]

    @staticmethod
    def _setup_near(a: SetupPose, b: SetupPose) -> bool:
        """Whether two setup poses differ by no more than ``_SETUP_PATH_MIN_M`` on every axis."""
        return all(abs(getattr(a, n) - getattr(b, n)) <= _SETUP_PATH_MIN_M for n in _SETUP_AXES)

    def _setup_command_pose(self) -> SetupPose:
        """The setup axes' target now: along the approach's path while SETUP moves them."""
        path = self._setup_path
        if path is None or self.sm.state is not State.SETUP:
            return self.setup_pose
        a, b, t0, dur = path
        s = quintic_step_at((self._now() - t0) / dur)[0]
        return SetupPose(
            *(getattr(a, n) + (getattr(b, n) - getattr(a, n)) * s for n in _SETUP_AXES)
        )

    def _start_pose_axes(self, plan: CrawlPlan, setup: SetupPose) -> np.ndarray:
        out = []
        for i, _side in enumerate(SIDES):
            pose, _ = plan.handle(np.array([0.0]), i)
            out.append(pose_to_axes(self.device, setup, pose[0]))
        return np.concatenate(out)

    def _drive_in_fault(self) -> bool:
        return any(d.state == _DRIVE_FAULT for d in self.drives.values())

    def _await_drives(self, now: float) -> None:
        """SETUP accepted while a drive still reported FAULT (its fault reset under way): start
        the approach once every drive is out of FAULT, fault drive_fault if one stays in it."""
        assert self._setup_wait_t is not None
        if not self._drive_in_fault():
            self._setup_wait_t = None
            self._begin_setup(now)
        elif now - self._setup_wait_t > self.cfg.fault_reset_timeout_s:
            axis = next(a for a, d in self.drives.items() if d.state == _DRIVE_FAULT)
            log.error("controller: %s still in FAULT after its fault reset", axis)
            self._setup_wait_t = None
            self.sm.fail(FaultCode.DRIVE_FAULT, controlled=False)

    def _begin_setup(self, now: float) -> None:
        self.setup_pose = self.hmi.setup or SetupPose.default(self.device)
        try:
            plan = CrawlPlan(self.arm, self.device.trajectory, ramp_s=self.cfg.ramp_s)
        except ValueError as exc:
            log.error("controller: no start pose for this patient: %s", exc)
            self.sm.fail(FaultCode.RANGE, controlled=False)
            return
        self._move_to(now, self._start_pose_axes(plan, self.setup_pose), self.setup_pose)

    def _begin_session(self, now: float, mode: Mode) -> None:
        self.cycle_count, self.phase, self.peak_force = 0, 0.0, 0.0
        if mode is Mode.LATERAL_BEND:
            m = self.device.machine
            rate = m.stepper.max_step_rate_hz / (m.stepper.steps_per_rev * m.stepper.microsteps)
            acc = m.stepper.max_accel_hz_s / (m.stepper.steps_per_rev * m.stepper.microsteps)
            scale = 2 * math.pi / m.tail.gear_ratio
            self.bend = BendPlan(
                abs(self.hmi.bend_rad),
                self.hmi.hold_s,
                max(1, self.hmi.repetitions),
                rate * scale,
                acc * scale,
            )
            self.bend_t0 = now
            return
        self.bend = None  # a bend session before this one ended with its plan still set
        plan = self._crawl_plan(mode)
        self.plan = plan
        start = self._start_pose_axes(plan, self.setup_pose)
        self._move_to(now, start)  # a no-op length when setup left the handles there
        self.plan_t0 = self.motion_end
        self.active_s, self.active_rate = 0.0, 0.0
        self._active_stopping, self._force_tare = False, None
        if mode is Mode.ACTIVE:
            return
        setup = self.setup_pose
        approach, approach_end = self.motion, self.motion_end

        def crawl(t: float) -> tuple[np.ndarray, np.ndarray]:
            if t < approach_end and approach is not None:
                return approach(t)
            tp = t - self.plan_t0
            pose0, vel0 = plan.handle_at(tp, 0)
            if plan.phases_rad[1] != plan.phases_rad[0]:
                pose1, vel1 = plan.handle_at(tp, 1)
            else:  # in sync mode both sides are one answer
                pose1, vel1 = pose0, vel0
            pos = pose_to_axes_one(self.device, setup, pose0) + pose_to_axes_one(
                self.device, setup, pose1
            )
            return np.array(pos), np.array(velocity_to_axes_one(vel0) + velocity_to_axes_one(vel1))

        self.motion, self.motion_end = crawl, self.plan_t0 + plan.duration_s

    def _begin_stop(self, now: float, ramp_s: float | None = None) -> None:
        if self.plan is not None and self.sm.mode is Mode.ACTIVE and now >= self.plan_t0:
            self._active_stopping = True
        elif self.plan is not None and now >= self.plan_t0:
            self.plan.request_stop(now - self.plan_t0, ramp_s)
            self.motion_end = self.plan_t0 + self.plan.duration_s
        elif self.bend is not None:
            start = self.stepper_pos
            dur = max(1.0, abs(start) / max(self.bend.max_speed_rad_s * 0.5, 1e-6))
            t0 = now
            self.bend = None
            self._bend_return = (start, t0, dur)
        else:  # an approach move: its own bounds, whatever the stop
            self._decelerate(now)

    def _decelerate(self, now: float) -> None:
        """Bring an approach move to rest within the approach's bounds (REQ-MOT-009 covers the
        stop of an approach, a safety stop's too): every axis decelerates at no more than its
        bound, rising to it and falling from it over ``_STOP_RISE_S``, so from the approach's
        top speed the handles are at rest in 0.55 s, inside a safety stop's 0.7 s (REQ-SAFE-010;
        a quintic that keeps the bound would take 0.94 s).

        The ramp starts where and when the last setpoint was (one period ago), so this cycle's
        setpoint moves on from it at its speed: a ramp starting now from the last position
        would repeat that position for a cycle, a speed jump of v0 in one period (20 m/s^2 at
        the 0.1 m/s of an approach move)."""
        p0, v0 = self._current(), self.setpoint_vel.copy()
        t0 = self._decel_origin(now)
        most = float(np.max(np.abs(v0) / self._stop_accel))  # the axis its bound binds most
        dur = max(0.2, _STOP_RISE_S + most)

        def motion(t: float) -> tuple[np.ndarray, np.ndarray]:
            share, distance = stop_ramp_at(t - t0, dur, _STOP_RISE_S)
            return p0 + v0 * distance, v0 * share

        self.motion, self.motion_end = motion, t0 + dur
        self.plan = None

    def _decel_origin(self, now: float) -> float:
        """When the last setpoint was commanded: where a deceleration ramp starts."""
        return now - self.cfg.period_s

    # ---------------------------------------------------------------------------- monitor
    def _seen(self, now: float) -> Seen:
        """What the monitor reads this cycle (see :mod:`bench.controller.monitor`)."""
        return Seen(
            now=now,
            up_s=now - self.start_t,
            estop=self.estop,
            booted=self.setup_meas is not None,
            heartbeat_t=self.heartbeat_t,
            hmi_t=self.hmi_t,
            drives=self.drives,
            setup_waiting=self._setup_wait_t is not None,
            force_N=max(self._force_N(f) for f in self.force.values()),
            over_cap=self._over_cap,
        )

    def _monitor(self, now: float) -> None:
        """Apply :func:`~bench.controller.monitor.monitor` to this cycle's inputs."""
        out = monitor(self.sm, self._seen(now), self.cfg)
        self.sm = out.sm
        self._over_cap = out.over_cap
        if out.force_N is not None:
            self.peak_force = max(self.peak_force, out.force_N)
        for f in out.found:
            if f.kind == "estop":
                log.warning("controller: e-stop at %.3f s", now)
            elif f.kind == "boot_slow" and not self._boot_warned:
                log.warning("controller: still booting, silent nodes: %s", f.what)
                self._boot_warned = True
            elif f.kind == "lost":
                self._lost(f.what, now)
            elif f.kind == "drive_fault":
                log.error("controller: %s in FAULT (code %d)", f.what, int(f.value))
            elif f.kind == "force_cap":
                log.warning("controller: handle force %.1f N over the cap at %.3f s", f.value, now)

    def _force_N(self, f: tuple[float, float]) -> float:
        """The magnitude of a handle's force (Fx, Fz) that the cap limits."""
        return math.hypot(f[0], f[1])

    def _force_plausibility(self, now: float) -> None:
        """REQ-SAFE-013 (:func:`~bench.controller.monitor.plausibility`): a controlled stop,
        then fault force_cap, when the passive crawl's handle force leaves its start value."""
        sm = self.sm
        crawling = passive_crawl(sm.state, sm.mode, self.plan is not None, now >= self.plan_t0)
        (lx, lz), (rx, rz) = self.force["left"], self.force["right"]
        self._plausible = plausibility(self._plausible, crawling, (lx, lz, rx, rz), now, self.cfg)
        problem = self._plausible.problem
        if problem:
            log.warning("controller: %s at %.3f s", problem, now)
            self.errors.append(problem)
            sm.fail(FaultCode.FORCE_CAP)

    def _lost(self, what: str, now: float) -> None:
        """Log a lost heartbeat or status once, not every cycle it stays lost."""
        if what not in self._lost_logged:
            self._lost_logged.add(what)
            log.warning("controller: %s lost at %.3f s", what, now)

    # ---------------------------------------------------------------------------- control
    def _control(self, now: float) -> None:
        sm = self.sm
        st = sm.state
        if st is State.STOPPING and self._stop_pending:
            self._begin_stop(now, self.cfg.safety_ramp_s)
            self._stop_pending = False
        if self._setup_wait_t is not None:
            if st is State.SETUP:
                self._await_drives(now)
            else:  # stopped, faulted or e-stopped while waiting
                self._setup_wait_t = None
        arrived = self.motion is not None and now >= self.motion_end
        if st is State.SETUP and arrived and self._setup_reached():
            sm.event(SessionEvent.SETUP_DONE)
        if st in (State.RUNNING, State.STOPPING) and sm.mode is Mode.ACTIVE:
            self._active(now)
        crawling = self.plan is not None and now >= self.plan_t0 and sm.mode is not Mode.ACTIVE
        if crawling and st in (State.RUNNING, State.STOPPING):
            assert self.plan is not None
            tau = self.plan.wave_time_at(now - self.plan_t0)[0]
            self.cycle_count = int(tau // self.plan.period_s + 1e-9)
            self.phase = (tau / self.plan.period_s) % 1.0
        if st is State.RUNNING:
            if self.bend is not None and now - self.bend_t0 >= self.bend.duration_s:
                self.cycle_count = self.bend.repetitions
                sm.event(SessionEvent.MOTION_DONE)
            elif crawling and self.plan is not None and self.plan.stop_time_s <= now - self.plan_t0:
                sm.event(SessionEvent.MOTION_DONE)
        if sm.state is State.STOPPING and self._still(now):
            if crawling and self.plan is not None:  # the cycles the stop ramp completed
                tau = float(self.plan.wave_time(self.plan.duration_s)[0])
                self.cycle_count = int(tau // self.plan.period_s + 1e-9)
                self.phase = (tau / self.plan.period_s) % 1.0
            sm.event(SessionEvent.STILL)
            if sm.state is State.READY:
                self.motion = None
                self.plan = None
        if self.motion is not None and sm.moving:
            pos, vel = self.motion(now)
            if not self._safe(pos, vel, now):
                return
            self.setpoints, self.setpoint_vel = pos, vel
        elif sm.state is State.READY or (sm.state is State.RUNNING and self.bend is not None):
            self.setpoint_vel = np.zeros(6)  # hold where the last motion ended

    def _setup_reached(self) -> bool:
        if self.setup_meas is None:
            return False
        tol = self.cfg.setup_tolerance_m
        a, b = self.setup_meas, self.setup_pose
        return (
            abs(a.bed_lift - b.bed_lift) < tol
            and abs(a.support_height - b.support_height) < tol
            and abs(a.support_fore_aft - b.support_fore_aft) < tol
        )

    def _still(self, now: float) -> bool:
        if now < self.motion_end:
            return False
        if self._bend_return is not None:
            start, t0, dur = self._bend_return
            if now < t0 + dur or abs(self.stepper_pos) > 2e-3:
                return False
            self._bend_return = None
        speeds = [abs(d.velocity) for d in self.drives.values()]
        return max(speeds) < self.cfg.still_speed

    def _safe(self, pos: np.ndarray, vel: np.ndarray, now: float) -> bool:
        """Check this cycle's setpoints; on a violation fault and keep the last setpoints."""
        p, v = pos.tolist(), vel.tolist()
        if not all(map(math.isfinite, p)):
            problem = "non-finite setpoint"
        else:
            plan = self.plan
            on_plan = self.sm.state is State.RUNNING and now >= self.plan_t0 and plan
            arm = plan.arm if on_plan and plan is not None else None
            problem = self.limits.problem(p, v, self.setpoint_vel.tolist(), arm, self.setup_pose)
        if problem:
            log.error("controller: %s at %.3f s", problem, now)
            self.errors.append(problem)
            self.sm.fail(FaultCode.RANGE, controlled=False)
            return False
        return True

    def _crawl_at(self, tau: float) -> tuple[np.ndarray, np.ndarray]:
        """Handle axis positions of both sides at crawl time ``tau`` and their d/dtau."""
        plan = self.plan
        assert plan is not None
        pos: list[float] = []
        der: list[float] = []
        for i in range(2):
            q, dq, _ = crawl_one(
                plan.arm,
                plan.spec,
                tau,
                amplitude_scale=plan.amplitude_scale,
                phase_offset_rad=plan.phases_rad[i],
            )
            pos += pose_to_axes_one(self.device, self.setup_pose, fk_one(plan.arm, q))
            der += velocity_to_axes_one(handle_velocity_one(plan.arm, q, dq))
        return np.array(pos), np.array(der)

    def _active(self, now: float) -> None:
        """Active mode: the handles move along the crawl path, driven by the patient's pull.

        Path admittance: the pull along the path tangent (less the forces at session start, the
        arms' own weight, and a dead band) accelerates a virtual mass against a damping that
        grows with the resistance level; the path keeps the arm inside its range of motion.
        """
        plan = self.plan
        if plan is None or now < self.plan_t0:
            return
        dt = self.cfg.period_s
        if self._force_tare is None:
            self._force_tare = dict(self.force)
        pos, der = self._crawl_at(self.active_s)
        pull = 0.0
        for i, side in enumerate(SIDES):
            d = der[3 * i : 3 * i + 2].tolist()
            norm = math.sqrt(d[0] * d[0] + d[1] * d[1])
            if norm > 1e-9:
                fx = self.force[side][0] - self._force_tare[side][0]
                fz = self.force[side][1] - self._force_tare[side][1]
                pull += (fx * d[0] + fz * d[1]) / norm
        band = self.cfg.active_dead_band_N
        pull = math.copysign(max(abs(pull) - band, 0.0), pull)
        if self._active_stopping:
            pull = 0.0
        damping = self.cfg.resistance_damping_Ns_per_level * (1.0 + self.hmi.resistance)
        accel = (pull - damping * self.active_rate) / self.cfg.active_mass_kg
        if self._active_stopping:
            accel = min(accel, -self.cfg.approach_accel)
        self.active_rate = min(max(self.active_rate + accel * dt, 0.0), 2.0)
        end = plan.period_s * max(1, self.hmi.repetitions)
        self.active_s = min(self.active_s + self.active_rate * dt, end)
        pos, der = self._crawl_at(self.active_s)
        vel = der * self.active_rate
        self.motion = lambda t: (pos, vel)
        self.motion_end = now if self.active_rate == 0.0 else math.inf
        self.cycle_count = int(self.active_s // plan.period_s)
        self.phase = (self.active_s % plan.period_s) / plan.period_s
        if self.active_s >= end:
            self.sm.event(SessionEvent.MOTION_DONE)

    # ---------------------------------------------------------------------------- send
    def _drive_command(self, d: DriveIn) -> int:
        st = self.sm.state
        if st in _FAULTED_STATES:  # never a fault reset while faulted (REQ-SAFE-011)
            return int(DriveCommand.DISABLE_VOLTAGE)
        if self._fault_reset_cycles > 0:
            return int(DriveCommand.FAULT_RESET)
        if st is State.IDLE or (st is State.SETUP and self._setup_wait_t is not None):
            if d.state == DriveState.FAULT:
                # a drive left in FAULT (after an e-stop, say): reset it on a rising edge
                odd = (self.clock.now_ns // self._cycle_ns) % 2
                return int(DriveCommand.FAULT_RESET if odd else DriveCommand.DISABLE_VOLTAGE)
            return int(DriveCommand.DISABLE_VOLTAGE)
        if d.state == DriveState.SWITCH_ON_DISABLED:
            return int(DriveCommand.SHUTDOWN)
        return int(DriveCommand.ENABLE_OPERATION)

    def _node_fault_reset(self, node: str, fault_state: int) -> bool:  # node: its device
        """Whether this frame to the stepper or the setup actuators is a FaultReset: every
        other frame while the node reports its fault (a rising edge each time), in idle and
        setup only (the caller's check)."""
        if self.node_state[node] != fault_state:
            self._reset_phase[node] = False
            return False
        self._reset_phase[node] = not self._reset_phase[node]
        return self._reset_phase[node]

    def _reply_values(self) -> dict[str, float]:
        return self.reply

    def _send(self, now: float) -> None:
        ns = self.clock.now_ns
        self._send_setpoints()
        due = self._due
        half = self._cycle_ns // 2
        for key, values, cycle_ns in self._cyclic:
            force = self._reply_due and key == _REPLY
            if force or ns >= due.get(key, 0):
                due[key] = ns + cycle_ns - half
                view, clipped = self._sent[key]
                signals = view.signals(values())
                if clipped:
                    signals = self.codec.clip(view.message, signals)
                self._safe_send(view.message, signals)
        self._reply_due = False
        if self._fault_reset_cycles > 0:
            self._fault_reset_cycles -= 1

    def _safe_send(self, name: str, values: dict[str, float]) -> None:
        try:
            self.port.send(name, values)
        except Exception as exc:  # an out-of-range value is a controller bug: log, keep going
            log.error("controller: cannot send %s: %s", name, exc)
            self.errors.append(f"{name}: {exc}")

    def _send_setpoints(self) -> None:
        setpoints = self.setpoints.tolist()
        vel = self.setpoint_vel.tolist()
        clip = self.codec.clip
        wires = self.wiring.setpoint
        for i, axis in enumerate(SERVO_AXES):
            d = self.drives[axis]
            cmd = self._drive_command(d)
            p = setpoints[i]  # the setpoint, else the measured position, else 0
            if not math.isfinite(p):
                p = d.position if math.isfinite(d.position) else 0.0
            vff = vel[i]
            if cmd != _ENABLE_OPERATION:
                vff = 0.0
                p = d.position if math.isfinite(d.position) else p
                self.setpoints[i] = math.nan  # re-enable bumpless, from the measured position
                self.setpoint_vel[i] = 0.0  # and from rest: a disabled drive does not follow
            name, s_cmd, s_pos, s_vel, s_torque = wires[axis]
            values = {s_cmd: cmd, s_pos: p, s_vel: vff}
            if s_torque is not None:
                values[s_torque] = 100
            self._safe_send(name, clip(name, values))

    def _state_values(self) -> dict[str, float]:
        return {
            "state": int(self.sm.state),
            "mode": int(self.sm.mode),
            "phase": min(self.phase, 0.9997),
            "cycle_count": self.cycle_count,
            "fault": int(self.sm.fault),
        }

    def _telemetry(self) -> dict[str, float]:
        errs = []
        for i in range(2):
            e = 0.0
            for j, axis in enumerate(SERVO_AXES[3 * i : 3 * i + 2]):
                sp = self.setpoints[3 * i + j]
                if math.isfinite(sp):
                    e = max(e, abs(sp - self.drives[axis].position))
            errs.append(e)
        return {
            "tracking_error_left": errs[0],
            "tracking_error_right": errs[1],
            "peak_force": self.peak_force,
        }

    def _heartbeat(self) -> dict[str, float]:
        major, minor, _ = self.codec.protocol_version
        state = 5 if self.sm.state not in (State.BOOT,) else 0
        return {"state": state, "fault": int(self.sm.fault) & 0xF,
                "protocol_major": major, "protocol_minor": minor}  # fmt: skip

    def _version(self) -> dict[str, float]:
        major, minor, patch = self.codec.protocol_version
        return {"major": major, "minor": minor, "patch": patch}

    def _stepper(self) -> dict[str, float]:
        st = self.sm.state
        if self.bend is not None and st is State.RUNNING:
            ang, _ = self.bend.angle(np.array([self._now() - self.bend_t0]))
            target = float(ang[0]) * (1 if self.hmi.bend_rad >= 0 else -1)
        elif self._bend_return is not None:
            start, t0, dur = self._bend_return
            s, _, _ = quintic_step_at((self._now() - t0) / dur)
            target = start * (1.0 - float(s))
        else:
            target = self.stepper_pos if st in (State.FAULT, State.ESTOP_LATCHED) else 0.0
        if st in (State.FAULT, State.ESTOP_LATCHED, State.BOOT):
            cmd = StepperCommand.DISABLE
        elif self._fault_reset_cycles > 0 or (
            st in _RESETTING_STATES and self._node_fault_reset("tail.bend", int(StepperState.FAULT))
        ):
            cmd = StepperCommand.FAULT_RESET
        else:
            cmd = StepperCommand.ENABLE
        return {"command": int(cmd), "target": target, "max_velocity": 10.0}

    def _setup_cmd(self) -> dict[str, float]:
        p = self._setup_command_pose()
        moving = self.sm.state in (State.SETUP, State.READY, State.RUNNING, State.STOPPING)
        cmd = SetupCommand.MOVE if moving else SetupCommand.STOP
        st = self.sm.state
        if st not in _FAULTED_STATES and (
            self._fault_reset_cycles > 0
            or (st in _RESETTING_STATES and self._node_fault_reset("setup", int(SetupState.FAULT)))
        ):
            cmd = SetupCommand.FAULT_RESET
        return {"command": int(cmd), "bed_lift": p.bed_lift, "support_height": p.support_height,
                "support_fore_aft": p.support_fore_aft}  # fmt: skip

    # ---------------------------------------------------------------------------- cycle
    def step(self) -> None:
        """One control cycle at the clock's current time."""
        now = self._now()
        self._receive(now)
        before = self.sm.state  # a STOP command starts its own ramp; monitor stops start here
        self._monitor(now)
        self._force_plausibility(now)
        if self.sm.state is State.STOPPING and before is not State.STOPPING:
            self._stop_pending = True
        self._control(now)
        self._send(now)
        self.port.pump()

    def run_realtime(self, duration_s: float | None = None) -> None:
        """Standalone: one cycle per period on the wall clock until ``duration_s`` (or Ctrl-C)."""
        period = self.cfg.period_s
        start = time.monotonic()
        base = self.clock.now_s
        i = 0
        while duration_s is None or i * period < duration_s:
            self.clock.advance_to(base + (time.monotonic() - start))
            self.step()
            i += 1
            lag = start + i * period - time.monotonic()
            if lag > 0:
                time.sleep(lag)
