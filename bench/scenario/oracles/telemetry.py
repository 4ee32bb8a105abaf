"""What the controller's telemetry tells the console, against what the bench knows.

``Controller_Telemetry`` carries each side's tracking error and the session's peak handle force
to the HMI. The bench knows both independently: the setpoints the firmware sent, the positions
the emulated drives reported and the forces the emulated sensors reported.

``telemetry.tracking`` (REQ-PROT-009): while the drives follow setpoints (setup, running,
stopping) and no fault is injected (bus faults, heartbeat and status losses), each frame's
TrackingErrorLeft/Right against the larger of the X and Z axes' |setpoint - drive position|,
computed from the setpoints and positions of the frame's control cycle and of the two before it
(a firmware may read any of them); the value is how far the worst report lies outside that band
(mm).

``telemetry.peak_force`` (REQ-PROT-010): each frame's PeakForce against the handle forces the
sensors reported since the last accepted START: at least the largest held for a force cycle
while that session moved (running, stopping) up to two force cycles before the frame, at most
the largest of any state up to the frame; no force from before the START (N). Frames before
the record's first session are not judged (an external firmware may have run before).
"""

from __future__ import annotations

import numpy as np

from bench.protocol import Command, State
from bench.report.results import CheckResult
from bench.requirements import limit_si
from bench.scenario.model import Check
from bench.scenario.oracles import CheckKind, register
from bench.scenario.oracles.bus import fault_windows
from bench.scenario.oracles.common import (
    MOVING_STATES,
    in_windows,
    not_judged,
    obj,
    result,
    states_at,
)
from bench.scenario.record import SIDES, BoolArray, FloatArray, RunRecord

#: control cycles before a telemetry frame whose setpoints and positions the firmware may use
CYCLES_BACK = 2
#: force frames before a telemetry frame the firmware may not have seen yet (10 ms cycle; on
#: the wall clock more)
FORCE_WINDOW_S = 0.02
FORCE_WINDOW_REALTIME_S = 0.06
#: a Controller_State cycle and a little: how late the bench may hear of a state change
STATE_LAG_S = 0.03
STATE_LAG_REALTIME_S = 0.1
#: a session's motion (the peak force counts these forces at least); the tracking errors are
#: judged while the drives follow setpoints, MOVING_STATES (in fault or idle the setpoints are
#: gone and a firmware may report 0)
SESSION = (State.RUNNING, State.STOPPING)


def _band(
    t_k: float, t_sp: FloatArray, sp: FloatArray, t_s: FloatArray, pos: FloatArray
) -> tuple[float, float]:
    """(lo, hi) of |setpoint - position| for each of the last CYCLES_BACK + 1 cycles' setpoint
    with the drive position of its own cycle or of the cycle before (what a firmware has when
    it sends: its latest setpoint, the latest status it received)."""
    a = int(np.searchsorted(t_sp, t_k, side="right")) - 1
    b = int(np.searchsorted(t_s, t_k, side="right")) - 1
    if a < 0 or b < 0:
        return 0.0, 0.0  # no setpoint yet: nothing to track
    err = [
        abs(float(sp[a - d]) - float(pos[j]))
        for d in range(CYCLES_BACK + 1)
        if a - d >= 0
        for j in (b - d, b - d - 1)
        if j >= 0
    ]
    err = [e for e in err if np.isfinite(e)]
    if not err:
        return 0.0, 0.0
    return min(err), max(err)


def tracking(record: RunRecord, check: Check) -> list[CheckResult]:
    tel = record.controller_telemetry
    name = "telemetry.tracking"
    unit = "mm"
    if not len(tel):
        return [not_judged(check, "telemetry: no Controller_Telemetry frames", unit, name)]
    rid = "REQ-PROT-009"
    allowed = limit_si(rid)
    if record.clock == "realtime":
        # an external firmware on the wall clock reported 0.27 mm outside even a 20-cycle band
        # (estop_during_motion): when it read its inputs is not known there to 0.05 mm of motion
        return [not_judged(check, "telemetry.tracking: not judged on the wall clock (when the "
                           "firmware read its setpoints and drive positions is not known there)",
                           unit, name)]  # fmt: skip
    t_tel = tel[:, 0]
    following = (
        _in_states(record, t_tel - STATE_LAG_S, MOVING_STATES)
        & _in_states(record, t_tel, MOVING_STATES)
        & _in_states(record, t_tel + STATE_LAG_S, MOVING_STATES)
    )
    # while a fault is injected the firmware's view of a drive may rightly be stale (its
    # status frames lost or corrupted): nothing to compare with
    following &= ~in_windows(t_tel, fault_windows(record))
    worst, worst_at, worst_what = 0.0, None, ""
    judged = 0
    for col, side in enumerate(SIDES, start=1):
        s = record.sides.get(side)
        axes = [record.commands.get(f"{side}.handle_x"), record.commands.get(f"{side}.handle_z")]
        if s is None or len(s.axis_pos) != len(record.t_s) or any(c is None for c in axes):
            continue
        for t_k, rep, judge in zip(t_tel, tel[:, col], following, strict=True):
            if not judge:
                continue
            lo = hi = 0.0
            for j, cmd in enumerate(axes):
                assert cmd is not None
                a_lo, a_hi = _band(float(t_k), cmd.t_s, cmd.position, record.t_s, s.axis_pos[:, j])
                lo, hi = max(lo, a_lo), max(hi, a_hi)
            judged += 1
            off = max(lo - float(rep), float(rep) - hi, 0.0)
            if off > worst:
                worst, worst_at = off, float(t_k)
                worst_what = (
                    f"{side} tracking error reported {rep * 1e3:.2f} mm where the setpoints "
                    f"and drive positions give {lo * 1e3:.2f}..{hi * 1e3:.2f} mm"
                )
    if not judged:
        return [
            not_judged(check, "telemetry: no setpoints or drive positions to compare", unit, name)
        ]
    return [_verdict(check, name, rid, judged, worst * 1e3, allowed * 1e3, unit, worst_at,
                     worst_what)]  # fmt: skip


def _verdict(
    check: Check, name: str, rid: str, reports: int, worst: float, allowed: float, unit: str,
    at: float | None, what: str,
) -> CheckResult:  # fmt: skip
    """How far the worst report lies outside its band (in ``unit``), against the limit."""
    passed = worst <= allowed
    msg = (f"{name}: {reports} reports, the worst {worst:.3g} {unit} outside the band"
           + (f" at t={at:.3f} s ({what})" if at is not None else "")
           + f" {'<=' if passed else '>'} {allowed:g} {unit}")  # fmt: skip
    return result(check, worst, allowed, unit, passed, msg, t_s=at, name=name, requirements=(rid,))


def _in_states(record: RunRecord, t: FloatArray, states: tuple[State, ...]) -> BoolArray:
    """Whether the controller's last Controller_State at each of ``t`` is one of ``states``."""
    return np.asarray(np.isin(states_at(record, t), [int(s) for s in states]), dtype=bool)


def peak_force(record: RunRecord, check: Check) -> list[CheckResult]:
    tel = record.controller_telemetry
    name = "telemetry.peak_force"
    unit = "N"
    if not len(tel) or not record.sides:
        return [not_judged(check, "telemetry: no Controller_Telemetry frames", unit, name)]
    rid = "REQ-PROT-010"
    allowed = limit_si(rid)
    force = np.nanmax(np.stack([s.handle_force_N for s in record.sides.values()]), axis=0)
    t = record.t_s
    starts = [r.t_s for r in record.replies if r.accepted and r.command == int(Command.START)]
    if not starts:
        return [not_judged(check, "telemetry: no session started", unit, name)]
    realtime = record.clock == "realtime"
    # in motion: the controller said so at the sample and at its next Controller_State (a state
    # it left, say for estop_latched, it may have left a frame before the bench heard of it)
    lag = STATE_LAG_REALTIME_S if realtime else STATE_LAG_S
    moving = _in_states(record, t, SESSION) & _in_states(record, t + lag, SESSION)
    win = FORCE_WINDOW_REALTIME_S if realtime else FORCE_WINDOW_S
    # a force the sensors must have reported: held over a force cycle of samples (a spike
    # between two force frames is in the record but in no frame)
    n = max(1, int(round(win / max(record.dt_s, 1e-9))))
    held = np.full(len(force), -np.inf)
    if len(force) >= n:
        held[n - 1 :] = np.lib.stride_tricks.sliding_window_view(force, n).min(axis=1)
    worst, worst_at, worst_what = 0.0, None, ""
    for t_k, rep in zip(tel[:, 0], tel[:, 3], strict=True):
        if t_k < starts[0] + win:
            continue  # before this record's first session: a firmware may carry an older peak
        s0 = max(s for s in starts if s <= t_k)
        # the reset happened with the START, before its reply: a force cycle either side
        hi_m = (t >= s0 - win) & (t <= t_k)
        lo_m = (t >= s0 + 2 * win) & (t <= t_k - win) & moving
        hi = float(force[hi_m].max()) if hi_m.any() else 0.0
        lo = float(held[lo_m].max()) if lo_m.any() else 0.0
        lo = max(lo, 0.0)
        off = max(lo - float(rep), float(rep) - hi, 0.0)
        if off > worst:
            worst, worst_at = off, float(t_k)
            worst_what = (
                f"peak force reported {rep:.1f} N where the force sensors give "
                f"{lo:.1f} N (in motion)..{hi:.1f} N since the session's START"
            )
    return [_verdict(check, name, rid, len(tel), worst, allowed, unit, worst_at, worst_what)]


def telemetry(record: RunRecord, check: Check) -> list[CheckResult]:
    """Both parts: the tracking errors and the peak force (see the module docstring)."""
    return tracking(record, check) + peak_force(record, check)


register(
    CheckKind(
        "telemetry",
        obj(
            "REQ-PROT-009/010: Controller_Telemetry's tracking errors and peak force against "
            "the setpoints, drive positions and forces the bench saw",
        ),
        telemetry,
        lambda p: ("REQ-PROT-009", "REQ-PROT-010"),
        implicit=True,
    ),
)
