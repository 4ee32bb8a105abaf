"""The firmware's frames on the bus: conformance on every run, E2E, cycle times, load, replies.

- ``conformance`` (REQ-PROT-001, REQ-PROT-003): no frame of the controller fails its DLC,
  counter, CRC or range check, outside the windows of injected faults;
- ``e2e``: every injected end-to-end fault is caught (by the controller, or by the bench side);
- ``cycle_times`` (REQ-PROT-002, REQ-PROT-005): every cyclic message within its DBC cycle time;
- ``cycle_means`` (REQ-PROT-011): and its mean interval is that cycle time (no timer off by a
  control period);
- ``command_replies`` (REQ-PROT-004): every console command answered, naming it, in time;
- ``bus_load`` (REQ-PROT-007).
"""

from __future__ import annotations

import math

import numpy as np

from bench.protocol import FaultCode, NodeState, State
from bench.report.results import CheckResult
from bench.requirements import requirement
from bench.scenario.model import Check
from bench.scenario.oracles import CheckKind, register
from bench.scenario.oracles.common import (
    POSITIVE,
    command_name,
    in_windows,
    limit,
    not_judged,
    obj,
    result,
    state_name,
)
from bench.scenario.record import (
    BUS_FAULT_END,
    BUS_FAULT_START,
    HEARTBEAT_LOSS_END,
    HEARTBEAT_LOSS_START,
    HMI_COMMAND,
    Event,
    FloatArray,
    IntArray,
    RunRecord,
)

#: cycle_times: intervals starting in the first CYCLE_IGNORE_START_S of the record are ignored
CYCLE_IGNORE_START_S = 0.5
#: cycle_times / e2e: a fault window is widened by this much after its end (and two cycles)
FAULT_WINDOW_MARGIN_S = 0.1
#: rejection kinds that are end-to-end protection failures
E2E_KINDS = ("crc", "counter_repeated", "counter_skipped")
#: rejection kinds of a non-conforming frame
CONFORMANCE_KINDS = (
    "dlc",
    "crc",
    "counter_repeated",
    "counter_skipped",
    "range",
    "codec",
    "unknown_id",
)
E2E_FAULTS = ("corrupt", "bad_crc", "freeze_counter")
CONTROLLER = "Controller"


def fault_windows(record: RunRecord, message: str | None = None) -> list[tuple[float, float]]:
    """Deliberate fault windows (bus faults, heartbeat losses) that concern ``message``:
    [start, end + FAULT_WINDOW_MARGIN_S]; an end missing means to the end of the record."""
    t_end = float(record.t_s[-1]) if len(record.t_s) else math.inf
    out: list[tuple[float, float]] = []
    pairs = ((BUS_FAULT_START, BUS_FAULT_END), (HEARTBEAT_LOSS_START, HEARTBEAT_LOSS_END))
    for start_kind, end_kind in pairs:
        ends = record.events_of(end_kind)
        for ev in record.events_of(start_kind):
            if message is not None and not _concerns(record, ev, message):
                continue
            later = [e.t_s for e in ends if e.t_s >= ev.t_s and _same_fault(e, ev)]
            end = min(later) if later else max(t_end, ev.t_s)
            out.append((ev.t_s, end + FAULT_WINDOW_MARGIN_S))
    return out


def _same_fault(a: Event, b: Event) -> bool:
    return all(a.info.get(k) == b.info.get(k) for k in ("fault", "message", "node"))


def _concerns(record: RunRecord, ev: Event, message: str) -> bool:
    msg, node = ev.info.get("message"), ev.info.get("node")
    if ev.kind == HEARTBEAT_LOSS_START:
        return bool(msg == message) if msg else record.senders.get(message) == node
    if msg:
        return bool(msg == message)
    if node:
        sender = record.senders.get(message)
        return sender is None or sender == node
    return True


def _from_controller(record: RunRecord, message: str) -> bool:
    return record.senders.get(message) == CONTROLLER or message == "?"


def conformance(record: RunRecord, check: Check) -> CheckResult:
    """Every frame the bench received that failed a DLC, counter, CRC or range check, or had an
    id the DBC does not know, outside an injected fault's window: none allowed."""
    bad = [
        r
        for r in record.rejections
        if r.kind in CONFORMANCE_KINDS
        and _from_controller(record, r.message)
        and not in_windows(np.array([r.t_s]), fault_windows(record, r.message))[0]
    ]
    wrong_version = [
        x for x in record.protocol_seen
        if (int(x[1]), int(x[2])) != tuple(record.protocol_dbc[:2])
        or (x[3] >= 0 and int(x[3]) != record.protocol_dbc[2])
    ]  # fmt: skip
    if wrong_version:
        t, major, minor, patch = wrong_version[0]
        said = f"{int(major)}.{int(minor)}" + (f".{int(patch)}" if patch >= 0 else "")
        want = ".".join(str(int(v)) for v in record.protocol_dbc)
        return result(check, len(wrong_version), 0, "frames", False,
                      f"conformance: the controller announced protocol version {said} at "
                      f"t={t:.3f} s, the DBC's is {want}", t_s=t)  # fmt: skip
    if not bad:
        n = sum(len(v) for k, v in record.frames.items() if _from_controller(record, k))
        if not n:
            return not_judged(
                check, "conformance: no frame of the controller was received", "frames"
            )
        return result(
            check,
            0,
            0,
            "frames",
            True,
            f"conformance: {n} controller frames, none failed DLC, counter, CRC or range",
        )
    by: dict[tuple[str, str], int] = {}
    for r in bad:
        by[(r.message, r.kind)] = by.get((r.message, r.kind), 0) + 1
    top = ", ".join(f"{m} {k} x{n}" for (m, k), n in sorted(by.items(), key=lambda x: -x[1]))
    first = bad[0]
    return result(
        check,
        len(bad),
        0,
        "frames",
        False,
        f"conformance: {len(bad)} frame(s) of the controller failed their checks, first "
        f"{first.message} ({first.kind}) at t={first.t_s:.3f} s: {top}",
        t_s=first.t_s,
    )


def e2e(record: RunRecord, check: Check) -> CheckResult:
    """End-to-end protection: zero CRC/counter rejections at the bench side outside the
    injected-fault windows, and every injected E2E fault (corrupt, bad_crc, freeze_counter)
    caught: by the controller (fault e2e after the injection) or by the bench side (a rejection
    inside the fault window). Value: the unexpected rejections."""
    rej = [r for r in record.rejections if r.kind in E2E_KINDS]
    unexpected = [
        r for r in rej if not in_windows(np.array([r.t_s]), fault_windows(record, r.message))[0]
    ]
    problems: list[str] = []
    if unexpected:
        by: dict[tuple[str, str], int] = {}
        for r in unexpected:
            by[(r.message, r.kind)] = by.get((r.message, r.kind), 0) + 1
        top = ", ".join(f"{m} {k} x{n}" for (m, k), n in sorted(by.items(), key=lambda x: -x[1]))
        problems.append(
            f"{len(unexpected)} frame(s) failed the E2E check outside any injected fault, "
            f"first {unexpected[0].message} ({unexpected[0].kind}) at t={unexpected[0].t_s:.3f} s"
            f": {top}"
        )
    counted = sum(record.rx_rejected.get(k, 0) for k in E2E_KINDS)
    if record.rx_rejected and counted < len(rej):
        problems.append(f"RxStats counted {counted} E2E rejections, the frames {len(rej)}")
    caught = injected = 0
    tl = record.timeline
    for ev in record.events_of(BUS_FAULT_START):
        if ev.info.get("fault") not in E2E_FAULTS:
            continue
        injected += 1
        what = f"{ev.info.get('fault')} {ev.info.get('message') or ev.info.get('node') or 'all'}"
        wins = [w for w in fault_windows(record, ev.info.get("message")) if w[0] == ev.t_s]
        at_bench = any(in_windows(np.array([r.t_s]), wins)[0] for r in rej)
        at_controller = bool(((tl.t_s >= ev.t_s) & (tl.fault == int(FaultCode.E2E))).any())
        if at_bench or at_controller:
            caught += 1
            continue
        last = _fault(int(tl.fault[-1])) if len(tl) else "unknown"
        problems.append(
            f"injected {what} ({ev.info.get('direction', 'tx')}) at t={ev.t_s:.3f} s not "
            f"caught: the controller never reported fault e2e (last fault {last}) and the "
            f"bench rejected none of its frames"
        )
    seen = sum(len(v) for k, v in record.frames.items() if _from_controller(record, k))
    if not injected and not rej and not seen:
        return not_judged(check, "e2e: no controller frame received, no fault injected", "frames")
    passed = not problems
    msg = (
        f"e2e: no unexpected CRC/counter rejection ({len(rej)} inside fault windows); "
        f"{caught} injected E2E fault(s) caught"
        if passed
        else "e2e: " + "; ".join(problems)
    )
    return result(check, len(unexpected), 0, "frames", passed, msg)


def _fault(code: int) -> str:
    return FaultCode(code).name.lower() if code in FaultCode._value2member_map_ else f"code {code}"


#: one cyclic message's judged intervals: name, cycle (s), start times, lengths, and their
#: indices among all its intervals (consecutive indices share a frame)
Intervals = tuple[str, float, FloatArray, FloatArray, IntArray]


def _cyclic_intervals(record: RunRecord) -> tuple[list[Intervals], list[str]]:
    """The intervals cycle_times and cycle_means judge, per cyclic message, less those ignored
    (starting in the first CYCLE_IGNORE_START_S; overlapping a fault window of the message
    widened by two cycles); and the controller's cyclic messages never received twice."""
    t0 = float(record.t_s[0]) if len(record.t_s) else 0.0
    out: list[Intervals] = []
    missing: list[str] = []
    for name, cycle in sorted(record.cycle_s.items()):
        times = record.frames.get(name)
        if times is None or len(times) < 2:
            if record.senders.get(name) == CONTROLLER:
                missing.append(name)
            continue
        a, b = times[:-1], times[1:]
        keep = a >= t0 + CYCLE_IGNORE_START_S
        for ws, we in fault_windows(record, name):
            keep &= ~((b >= ws) & (a <= we + 2 * cycle))
        if keep.any():
            out.append((name, cycle, a[keep], (b - a)[keep], np.flatnonzero(keep)))
    return out, missing


def _late_first_frames(record: RunRecord, tol_pct: float, jitter_s: float) -> list[str]:
    """The controller's cyclic messages whose first frame came later than one cycle (and what
    one interval allows) after the controller's first frame of any message: a cyclic message
    is sent from the start, not from the first time the firmware has something to say."""
    ours = [n for n, who in record.senders.items() if who == CONTROLLER and n in record.cycle_s]
    firsts = {n: float(record.frames[n][0]) for n in ours if len(record.frames.get(n, ()))}
    if not firsts:
        return []
    t0 = min(firsts.values())
    out = []
    for name, t in sorted(firsts.items()):
        cycle = record.cycle_s[name]
        if t - t0 > cycle * (1.0 + _interval_allow_pct(tol_pct, jitter_s, cycle) / 100.0):
            out.append(f"{name} at t={t:.3f} s, {(t - t0) * 1e3:.0f} ms after (its cycle "
                       f"{cycle * 1e3:g} ms)")  # fmt: skip
    return out


def _interval_allow_pct(tol_pct: float, jitter_s: float, cycle_s: float) -> float:
    """How far (% of the cycle) one interval may be off: REQ-PROT-002's tolerance and, on the
    wall clock, the bench's own timing, which blurs what it measures."""
    return tol_pct + jitter_s / cycle_s * 100.0


def cycle_times(record: RunRecord, check: Check) -> CheckResult:
    """Every interval between consecutive frames of a message with a GenMsgCycleTime is within
    +/- the limit of it (CyclicAndOnChange messages: not longer only). Ignored: intervals
    starting in the first CYCLE_IGNORE_START_S, and intervals overlapping a fault window of the
    message (bus fault, heartbeat loss; widened by FAULT_WINDOW_MARGIN_S and two cycles).
    Messages the controller sends must be seen, each from the controller's first frame on (its
    first frame within a cycle of it). Value: the worst deviation in % of the cycle."""
    tol = limit(check, "tol_pct", "REQ-PROT-002")
    if not record.cycle_s:
        return not_judged(check, "cycle_times: the record has no DBC cycle times", "%")
    jitter_s, how = bench_jitter(record)
    worst: tuple[float, str, float, float, float] | None = None  # pct, msg, t, dt, cycle
    n_bad = n_total = 0
    bad_msgs: dict[str, int] = {}
    means: dict[str, float] = {}
    judged, missing = _cyclic_intervals(record)
    late = _late_first_frames(record, tol, jitter_s)
    for name, cycle, a, dt, _ in judged:
        means[name] = float(dt.mean())
        dev = (dt - cycle) / cycle * 100.0
        if record.send_type.get(name) == "CyclicAndOnChange":
            dev = np.maximum(dev, 0.0)
        bad = np.abs(dev) > _interval_allow_pct(tol, jitter_s, cycle)
        n_total += int(dt.size)
        if bad.any():
            n_bad += int(bad.sum())
            bad_msgs[name] = int(bad.sum())
        i = int(np.argmax(np.abs(dev)))
        if worst is None or abs(dev[i]) > abs(worst[0]):
            worst = (float(dev[i]), name, float(a[i]), float(dt[i]), cycle)
    if worst is None and not missing:
        return not_judged(check, "cycle_times: no cyclic message received twice", "%")
    passed = n_bad == 0 and not missing and not late
    parts: list[str] = []
    value: float | None = None
    t_at = None
    # a message never received or first sent late is the failure then, said first, not the
    # others' worst deviation
    if missing:
        parts.append(f"never received (sent by the controller): {', '.join(missing)}")
    if late:
        parts.append(
            f"first sent more than a cycle after the controller's first frame: {', '.join(late)}"
        )
    if worst is not None:
        pct, name, tw, dtw, cyc = worst
        # a deviation is read to a millionth of a per cent (no "1.99e-11 %" of float noise)
        value, t_at = (None if missing or late else round(abs(pct), 6)), tw
        parts.append(
            f"worst {name}: interval {dtw * 1e3:.2f} ms at t={tw:.3f} s vs its "
            f"{cyc * 1e3:g} ms cycle ({pct:+.1f}%, limit +/-{tol:g}%, mean "
            f"{means[name] * 1e3:.2f} ms)"
        )
    if bad_msgs:
        top = ", ".join(f"{k} ({v})" for k, v in sorted(bad_msgs.items(), key=lambda kv: -kv[1]))
        parts.append(f"{n_bad} of {n_total} intervals out of tolerance in: {top}")
    if jitter_s > 0:
        parts.append(how)
    return result(check, value, tol, "%", passed, "cycle_times: " + "; ".join(parts), t_s=t_at)


def cycle_means(record: RunRecord, check: Check) -> CheckResult:
    """The mean of each cyclic message's regular intervals (those within cycle_times' allowance
    either way) is its GenMsgCycleTime within the limit; CyclicAndOnChange messages: not longer
    (the frames sent on a change split intervals, too short to be regular). A timer one
    control period long (105 ms for 100 ms) passes every interval and fails here. The mean of
    a run of consecutive intervals is its span over their number, so only its two end frames
    count: on the virtual clock they are on the firmware's schedule; on the wall clock each
    may be off it by what one regular interval allows (REQ-PROT-002's share of the cycle and
    the bench's jitter: a process on a busy host sends late, and a late frame beyond that ends
    a run), allowed once per run. Value: the worst mean deviation in % of the cycle."""
    lim = limit(check, "tol_pct", "REQ-PROT-011")
    tol = requirement("REQ-PROT-002").limit_si
    if not record.cycle_s:
        return not_judged(check, "cycle_means: the record has no DBC cycle times", "%")
    jitter_s, how = bench_jitter(record)
    judged, _ = _cyclic_intervals(record)
    worst: tuple[float, float, str, float, int, float] | None = None  # excess, dev, ...
    bad: list[str] = []
    for name, cycle, _, dt, idx in judged:
        regular = np.abs(dt - cycle) / cycle * 100.0 <= _interval_allow_pct(tol, jitter_s, cycle)
        if not regular.any():
            continue
        dt_r, idx_r = dt[regular], idx[regular]
        runs = 1 + int(np.count_nonzero(np.diff(idx_r) != 1))
        mean = float(dt_r.mean())
        dev = (mean - cycle) / cycle * 100.0
        on_change = record.send_type.get(name) == "CyclicAndOnChange"
        ends = 2 * (tol / 100.0 * cycle + jitter_s) if jitter_s > 0 else 0.0
        allow = lim + 100.0 * runs * ends / float(dt_r.sum())
        off = max(dev, 0.0) if on_change else abs(dev)
        if off > allow:
            bad.append(f"{name} {mean * 1e3:.3f} ms ({dev:+.2f}%)")
        if worst is None or off - allow > worst[0]:
            worst = (off - allow, dev, name, mean, int(dt_r.size), cycle)
    if worst is None:
        return not_judged(check, "cycle_means: no cyclic message received twice", "%")
    _, dev, name, mean, n, cycle = worst
    text = (
        f"worst {name}: mean of {n} regular intervals {mean * 1e3:.3f} ms vs its "
        f"{cycle * 1e3:g} ms cycle ({dev:+.3f}%, limit +/-{lim:g}%)"
    )
    if bad:
        text += f"; off their cycle: {', '.join(bad)}"
    if jitter_s > 0:
        text += (
            f"; {how}; a run of consecutive intervals may end {tol:g}% of a cycle and that "
            "off the firmware's schedule at each end"
        )
    return result(check, round(abs(dev), 6), lim, "%", not bad, "cycle_means: " + text)


#: on the wall clock: the quantile of the bench's own send jitter it allows for, and the
#: polling step (the bench sees a frame up to one step after it arrived)
JITTER_QUANTILE = 0.999
POLL_STEP_S = 0.001


def bench_jitter(record: RunRecord) -> tuple[float, str]:
    """How much the bench's own timing blurs a measured interval (0 on the virtual clock).

    On the wall clock the bench stamps a frame with its own time when it polls the bus, once
    per step, and its steps run late when the host is busy. Both are measured in the same run:
    the JITTER_QUANTILE of the bench's lateness on the wall clock (``record.lag_s``), twice (two
    stamps per interval), plus the polling step. A firmware's interval is out of tolerance only
    beyond REQ-PROT-002's share of its cycle plus that allowance.
    """
    if record.clock != "realtime":
        return 0.0, ""
    if not len(record.lag_s):
        return 2 * POLL_STEP_S, f"wall clock: allowing {2 * POLL_STEP_S * 1e3:.1f} ms of polling"
    q = float(np.quantile(np.maximum(record.lag_s, 0.0), JITTER_QUANTILE))
    allow = 2 * q + POLL_STEP_S
    return allow, (
        f"wall clock: allowing {allow * 1e3:.2f} ms for the bench's own timing "
        f"(its {JITTER_QUANTILE:.1%} lateness {q * 1e3:.2f} ms, twice, "
        f"+ the {POLL_STEP_S * 1e3:g} ms poll)"
    )


def command_replies(record: RunRecord, check: Check) -> CheckResult:
    """Every command the console sent is answered by a reply naming it within the limit."""
    lim = limit(check, "max_s", "REQ-PROT-004")
    every = [e for e in record.events_of(HMI_COMMAND) if int(e.info.get("command", 0)) != 0]
    # the bench's own RESET/STOP bringing an external firmware to idle needs no reply (the
    # first may be lost to a counter jump), but a reply to it answers a command
    cmds = [e for e in every if not e.info.get("recovery")]
    if not cmds:
        return not_judged(check, "command_replies: the console sent no command", "ms")
    worst: tuple[float, str, float] | None = None
    problems = []
    for ev in cmds:
        c = int(ev.info["command"])
        got = [r for r in record.replies if ev.t_s <= r.t_s <= ev.t_s + 0.5 and r.command == c]
        name = command_name(c)
        if not got:
            problems.append(f"{name} at t={ev.t_s:.3f} s got no reply naming it")
            continue
        d = got[0].t_s - ev.t_s
        if worst is None or d > worst[0]:
            worst = (d, name, ev.t_s)
        if d > lim:
            problems.append(f"{name} at t={ev.t_s:.3f} s answered after {d * 1e3:.0f} ms")
    problems.extend(_extra_replies(record, every))
    value = None if worst is None else worst[0] * 1e3
    if problems:
        return result(
            check,
            value,
            lim * 1e3,
            "ms",
            False,
            f"command_replies: {len(problems)} problem(s) with {len(cmds)} command(s): "
            + "; ".join(problems[:4]),
            t_s=cmds[0].t_s,
        )
    assert worst is not None
    return result(
        check,
        value,
        lim * 1e3,
        "ms",
        True,
        f"command_replies: {len(cmds)} command(s) answered, slowest {worst[1]} at "
        f"t={worst[2]:.3f} s in {worst[0] * 1e3:.0f} ms <= {lim * 1e3:g} ms",
    )


def _extra_replies(record: RunRecord, cmds: list[Event]) -> list[str]:
    """Replies that answer no command: a second answer to one command (a command is one
    however many frames carry it: the controller acts on its change), or a reply naming a
    command the console did not send in the half second before it."""
    out: list[str] = []
    answered: dict[int, int] = {}
    for r in record.replies:
        if r.command == 0:
            continue
        before = [i for i, e in enumerate(cmds)
                  if int(e.info["command"]) == r.command and e.t_s <= r.t_s + 1e-9]  # fmt: skip
        name = command_name(r.command)
        if not before or r.t_s - cmds[before[-1]].t_s > 0.5:
            out.append(f"a reply naming {name} at t={r.t_s:.3f} s answers no command")
            continue
        k = before[-1]
        answered[k] = answered.get(k, 0) + 1
        if answered[k] == 2:
            out.append(f"{name} at t={cmds[k].t_s:.3f} s answered more than once (again at "
                       f"t={r.t_s:.3f} s)")  # fmt: skip
    return out


def bus_load(record: RunRecord, check: Check) -> CheckResult:
    """Peak of the sliding-window bus load samples (else the whole-run mean) <= the limit."""
    lim = limit(check, "max_pct", "REQ-PROT-007")
    if record.bus_load_pct.size:
        i = int(np.nanargmax(record.bus_load_pct))
        value = float(record.bus_load_pct[i])
        what = f"peak {value:.1f}% at t={float(record.bus_load_t_s[i]):.3f} s"
        if math.isfinite(record.bus_load_mean_pct):
            what += f" (mean {record.bus_load_mean_pct:.1f}%)"
    elif math.isfinite(record.bus_load_mean_pct):
        value = record.bus_load_mean_pct
        what = f"mean {value:.1f}%"
    else:
        return not_judged(check, "bus_load: the record has no bus load", "%")
    passed = value <= lim
    return result(
        check, value, lim, "%", passed, f"bus_load: {what} {'<=' if passed else '>'} limit {lim:g}%"
    )


#: a heartbeat and the Controller_State it is compared with are sent apart: the state it
#: reports may be that of any Controller_State within one state cycle (20 ms) and a margin
HEARTBEAT_GRACE_S = 0.025


def heartbeat(record: RunRecord, check: Check) -> CheckResult:
    """Each Controller_Heartbeat says what Controller_State says (REQ-PROT-005): NodeState
    Boot while the controller boots and Operational after, FaultCode its fault. A heartbeat
    agrees when some Controller_State within HEARTBEAT_GRACE_S of it (or the last before) does.
    Value: the heartbeats that disagree."""
    hb = record.controller_heartbeat
    tl = record.timeline
    if not len(hb) or not len(tl):
        return not_judged(
            check, "heartbeat: no Controller_Heartbeat and Controller_State", "frames"
        )
    lo = np.searchsorted(tl.t_s, hb[:, 0] - HEARTBEAT_GRACE_S, side="right") - 1
    hi = np.searchsorted(tl.t_s, hb[:, 0] + HEARTBEAT_GRACE_S, side="right")
    bad: list[tuple[float, str]] = []
    for (t, node_state, fault), a, b in zip(hb, lo, hi, strict=True):
        if b <= 0:
            continue  # before the first Controller_State: nothing to compare with
        states, faults = tl.state[max(a, 0) : b], tl.fault[max(a, 0) : b]
        boot = states == int(State.BOOT)
        want_ns = np.where(boot, int(NodeState.BOOT), int(NodeState.OPERATIONAL))
        ok_ns = bool((want_ns == node_state).any()) or (
            bool(boot.any()) and node_state == NodeState.PRE_OPERATIONAL
        )
        if not ok_ns:
            bad.append((float(t), f"NodeState {_node_state(node_state)} while the controller "
                        f"is {state_name(int(states[-1]))}"))  # fmt: skip
        elif not bool((faults == fault).any()):
            bad.append((float(t), f"FaultCode {_fault(int(fault))} while Controller_State says "
                        f"fault {_fault(int(faults[-1]))}"))  # fmt: skip
    if not bad:
        return result(
            check, 0, 0, "frames", True,
            f"heartbeat: {len(hb)} Controller_Heartbeat frames agree with Controller_State "
            f"(NodeState, FaultCode)",
        )  # fmt: skip
    t0, what = bad[0]
    return result(
        check, len(bad), 0, "frames", False,
        f"heartbeat: {len(bad)} of {len(hb)} Controller_Heartbeat frames disagree with "
        f"Controller_State, first at t={t0:.3f} s: {what}",
        t_s=t0,
    )  # fmt: skip


def _node_state(v: float) -> str:
    i = int(v)
    return NodeState(i).name.lower() if i in NodeState._value2member_map_ else f"value {i}"


_POS = POSITIVE

register(
    CheckKind(
        "conformance",
        obj("REQ-PROT-001/003: every controller frame passes DLC, counter, CRC and range checks"),
        conformance,
        lambda p: ("REQ-PROT-001", "REQ-PROT-003"),
        implicit=True,
    ),
    CheckKind(
        "e2e",
        obj("every injected end-to-end fault is caught"),
        e2e,
        lambda p: ("REQ-SAFE-009", "REQ-PROT-001"),
    ),
    CheckKind.limited(
        "cycle_times",
        obj("REQ-PROT-002/005: cyclic messages within their DBC cycle time", tol_pct=_POS),
        cycle_times,
        "REQ-PROT-002",
        "tol_pct",
        also=("REQ-PROT-005",),
        implicit=True,
    ),
    CheckKind.limited(
        "cycle_means",
        obj("REQ-PROT-011: each cyclic message's mean interval is its cycle", tol_pct=_POS),
        cycle_means,
        "REQ-PROT-011",
        "tol_pct",
        implicit=True,
    ),
    CheckKind.limited(
        "command_replies",
        obj("REQ-PROT-004: every command answered in time", max_ms=_POS),
        command_replies,
        "REQ-PROT-004",
        "max_s",
        implicit=True,
    ),
    CheckKind(
        "heartbeat",
        obj("REQ-PROT-005: the controller's heartbeat says what its state says"),
        heartbeat,
        lambda p: ("REQ-PROT-005",),
        implicit=True,
    ),
    CheckKind.limited(
        "bus_load",
        obj("REQ-PROT-007: the bus load", max_pct=_POS),
        bus_load,
        "REQ-PROT-007",
        "max_pct",
        implicit=True,
    ),
)
