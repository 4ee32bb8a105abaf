"""A fuzz campaign on the bus: random and forged frames during sessions (``bench fuzz``).

For each motion mode a bench rig runs the reference controller in a session, and a second
connection to the same bus (the attacker) sends frames of three kinds, one kind per session:

``random_id``   ids the DBC does not know (and extended ids, remote and error frames), random
                length and payload: nobody's input, so the session must go on undisturbed;
``dbc_random``  ids of the DBC with random payloads (random length now and then): they fail
                their end-to-end checks, so they never reach anyone's state;
``dbc_forged``  ids of the DBC with the right length, the next rolling counter (sniffed from
                the bus) and a valid CRC over random content: they pass every check, so they
                corrupt the controller's inputs (drive status, safety status, HMI commands) and
                the bench's (the controller's setpoints).

Asserted per session: nothing raises, in the bench or in the controller (``errors`` stays
empty); no handle, no tail angle and no setup axis leaves the machine's range of motion; every
frame on the bus is in the CAN log (the bench's port logs what it sends and receives); with
``random_id`` the controller is still in its session at the end; with the other kinds, which
reach the controller's inputs, it reaches a safe state (fault, e-stop latched, or stopped) before
the session ends. ``bench fuzz`` prints frames per second and the outcome counts, and exits 1 when
an assertion failed.
"""

from __future__ import annotations

import argparse
import math
import random
import sys
import tempfile
import time
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import can

from bench.canbus.crc import e2e_crc
from bench.canbus.faults import _get_bits, _set_bits

MODES = ("passive_sync", "passive_alternating", "lateral_bend", "active")
KINDS = ("random_id", "dbc_random", "dbc_forged")
#: controller states a corrupted session may end in (no motion is commanded in any of them)
SAFE = ("FAULT", "ESTOP_LATCHED", "READY", "IDLE")
#: attack frames per 1 ms bench step (far above a real bus: the point is volume)
DEFAULT_PER_STEP = 20
#: how far past a range end a reading may be (the encoder's and the physics' slack)
RANGE_SLACK_M = 0.002
RANGE_SLACK_RAD = math.radians(0.5)
#: the session parameters of each mode (SI units, as the console takes them)
START: dict[str, dict[str, float]] = {
    "passive_sync": {"speed": 1.0, "repetitions": 50},
    "passive_alternating": {"speed": 1.0, "repetitions": 50},
    "lateral_bend": {"bend_rad": math.radians(10.0), "hold_s": 5.0, "repetitions": 50},
    "active": {"resistance": 0.3},
}


@dataclass
class Session:
    """What one session of the campaign did and saw."""

    mode: str
    kind: str
    sent: int = 0
    sim_s: float = 0.0
    wall_s: float = 0.0
    running_at_start: bool = False
    final_state: str = ""
    final_fault: str = ""
    safe_after_s: float | None = None  # bench time from the first attack frame to a safe state
    host_rejected: Counter[str] = field(default_factory=Counter)
    controller_rejected: Counter[str] = field(default_factory=Counter)
    out_of_range: list[str] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)

    @property
    def problems(self) -> list[str]:
        """Every assertion of the campaign this session broke (empty: it held)."""
        out = [f"raised: {e}" for e in self.errors]
        out += [f"out of range: {e}" for e in self.out_of_range]
        if not self.running_at_start:
            out.append("the session never started (no RUNNING before the attack)")
        if self.kind == "random_id" and self.final_state != "RUNNING":
            out.append(f"frames of unknown ids stopped the session ({self.final_state})")
        if self.kind != "random_id" and self.safe_after_s is None:
            out.append(f"corrupted inputs left the controller in {self.final_state}")
        return out


class Attacker:
    """The second connection: sends the frames of one kind, sniffs counters to forge."""

    def __init__(self, bus: can.BusABC, codec: Any, rng: random.Random) -> None:
        self.bus, self.codec, self.rng = bus, codec, rng
        self.specs = list(codec.messages)
        self.known = {m.frame_id for m in self.specs}
        self.unknown = [i for i in range(0x800) if i not in self.known]
        self.last_counter: dict[int, int] = {}

    def sniff(self) -> int:
        """Read what the others sent (their counters); the number of frames read."""
        n = 0
        while True:
            msg = self.bus.recv(timeout=0)
            if msg is None:
                return n
            n += 1
            spec = self.codec.by_id(msg.arbitration_id)
            if spec is None or spec.counter is None or len(msg.data) != spec.dlc:
                continue
            sig = spec.dbc.get_signal_by_name(spec.counter)
            self.last_counter[msg.arbitration_id] = _get_bits(msg.data, sig.start, sig.length)

    def frame(self, kind: str) -> can.Message:
        r = self.rng
        if kind == "random_id":
            shape = r.random()
            if shape < 0.05:
                return can.Message(arbitration_id=r.randrange(1 << 29), is_extended_id=True,
                                   data=r.randbytes(r.randrange(9)), check=False)  # fmt: skip
            if shape < 0.08:
                return can.Message(
                    arbitration_id=r.choice(self.unknown),
                    is_extended_id=False,
                    is_remote_frame=True,
                    dlc=r.randrange(9),
                    check=False,
                )
            if shape < 0.10:
                return can.Message(is_error_frame=True, check=False)
            return can.Message(arbitration_id=r.choice(self.unknown), is_extended_id=False,
                               data=r.randbytes(r.randrange(9)), check=False)  # fmt: skip
        spec = r.choice(self.specs)
        if kind == "dbc_random":
            n = spec.dlc if r.random() < 0.9 else r.randrange(9)
            return can.Message(arbitration_id=spec.frame_id, is_extended_id=False,
                               data=r.randbytes(n), check=False)  # fmt: skip
        nxt = None
        if spec.counter is not None:
            sig = spec.dbc.get_signal_by_name(spec.counter)
            nxt = (self.last_counter.get(spec.frame_id, -1) + 1) % (1 << sig.length)
            self.last_counter[spec.frame_id] = nxt
        if r.random() < 0.5:  # every signal a random value inside its DBC range
            values = {}
            for name, sg in spec.signals.items():
                if name in (spec.counter, spec.crc):
                    continue
                if sg.choices:
                    values[name] = float(r.choice(list(sg.choices)))
                else:
                    steps = max(0, int((sg.maximum - sg.minimum) / sg.scale))
                    values[name] = sg.minimum + sg.scale * r.randint(0, steps)
            try:
                payload = self.codec.encode(spec.name, values, nxt)
                return can.Message(arbitration_id=spec.frame_id, is_extended_id=False,
                                   data=payload, check=False)  # fmt: skip
            except Exception:  # a value the codec refuses: fall back to random content
                pass
        data = bytearray(r.randbytes(spec.dlc))
        if spec.counter is not None and nxt is not None:
            sig = spec.dbc.get_signal_by_name(spec.counter)
            _set_bits(data, sig.start, sig.length, nxt)
        if spec.crc_byte is not None:
            data[spec.crc_byte] = e2e_crc(spec.frame_id, data, spec.crc_byte)
        return can.Message(arbitration_id=spec.frame_id, is_extended_id=False, data=bytes(data),
                           check=False)  # fmt: skip

    def send(self, kind: str, n: int) -> int:
        for _ in range(n):
            self.bus.send(self.frame(kind))
        return n


def _ranges(device: Any) -> dict[str, tuple[float, float, float]]:
    """Axis -> (min, max, slack) of the machine's range of motion."""
    m = device.machine
    out: dict[str, tuple[float, float, float]] = {}
    for side in ("left", "right"):
        out[f"{side}.handle_x"] = (m.handle.travel_x_m.min, m.handle.travel_x_m.max, RANGE_SLACK_M)
        out[f"{side}.handle_z"] = (m.handle.travel_z_m.min, m.handle.travel_z_m.max, RANGE_SLACK_M)
        phi = m.handle.phi_rad
        out[f"{side}.handle_phi"] = (phi.min, phi.max, RANGE_SLACK_RAD)
    bend = m.tail.bend_rad
    out["tail.bend"] = (bend.min, bend.max, RANGE_SLACK_RAD)
    return out


@dataclass
class ModeRun:
    """The sessions of one motion mode on one rig, and the rig's CAN log."""

    mode: str
    sessions: list[Session] = field(default_factory=list)
    log_frames: int = 0
    bus_frames: int = 0
    errors: list[str] = field(default_factory=list)

    @property
    def problems(self) -> list[str]:
        out = [f"raised: {e}" for e in self.errors]
        if self.log_frames != self.bus_frames:
            out.append(f"the CAN log holds {self.log_frames} frames, the bench's port sent and "
                       f"received {self.bus_frames}")  # fmt: skip
        return out


def run_mode(
    mode: str,
    kinds: Iterable[str],
    frames: int,
    *,
    seed: int = 0,
    per_step: int = DEFAULT_PER_STEP,
    log_dir: Path,
) -> ModeRun:
    """Sessions of ``mode``, one per kind, ``frames`` attack frames each. A session follows the
    last on the same rig when the controller is still in its session (it is stopped and
    started again); after a fault or an e-stop the next session gets a new rig (a power
    cycle: a RESET does not clear every emulated node's communication fault)."""
    out = ModeRun(mode)
    rig: Any = None
    attacker_bus: Any = None
    current: list[Session] = []
    logs: list[Path] = []
    try:
        for kind in kinds:
            if rig is not None and rig.controller.state.name in ("FAULT", "ESTOP_LATCHED"):
                out.bus_frames += _close(rig, attacker_bus)
                rig = None
            if rig is None:
                logs.append(log_dir / f"fuzz_{mode}_{len(logs)}.log")
                rig, attacker_bus = _rig(logs[-1], seed, current)
            rng = random.Random(f"{seed}-{mode}-{kind}")
            session = Session(mode, kind)
            current[:] = [session]
            out.sessions.append(session)
            try:
                _session(rig, Attacker(attacker_bus, rig.binding.codec, rng), session, frames,
                         per_step)  # fmt: skip
            except Exception as exc:  # the campaign's first assertion: nothing raises
                session.errors.append(f"{type(exc).__name__}: {exc}")
    except Exception as exc:
        out.errors.append(f"{type(exc).__name__}: {exc}")
    finally:
        if rig is not None:
            out.bus_frames += _close(rig, attacker_bus)
    out.log_frames = sum(_count_lines(p) for p in logs)
    return out


def _rig(log_path: Path, seed: int, current: list[Session]) -> tuple[Any, Any]:
    """A rig with the range-of-motion watch, and the attacker's connection to its bus."""
    from bench.canbus import open_bus
    from bench.rig import BenchRig, unique_virtual_channel

    rig = BenchRig(bus=unique_virtual_channel("fuzz"), seed=seed, log_path=log_path)
    ranges = _ranges(rig.device)

    def watch(r: BenchRig) -> None:
        if r.clock.now_ns % 5_000_000 or not current:
            return
        for axis, (lo, hi, slack) in ranges.items():
            x = r.plant.read(axis).position
            bad = current[0].out_of_range
            if not (lo - slack <= x <= hi + slack) and len(bad) < 10:
                bad.append(f"{axis} at {x:.4f} outside [{lo:.4f}, {hi:.4f}] at t={r.now_s:.3f} s")

    rig.observers.append(watch)
    try:
        return rig, open_bus(rig.bus_spec)
    except BaseException:
        rig.close()
        raise


def _close(rig: Any, attacker_bus: Any) -> int:
    """Close both; the frames the bench's port sent and received (what its log must hold)."""
    stats = rig.rx_stats
    try:
        attacker_bus.shutdown()
    finally:
        rig.close()
    return int(stats.sent + stats.received)


def _session(rig: Any, attacker: Attacker, out: Session, frames: int, per_step: int) -> None:
    from bench.protocol import Mode, State

    ctrl = rig.controller
    wall0, sim0 = time.perf_counter(), rig.now_s
    host0 = Counter(rig.rx_stats.rejected)
    ctrl0 = Counter(ctrl.port.stats.rejected)
    errors0 = len(ctrl.errors)
    _to_session(rig, Mode[out.mode.upper()])
    out.running_at_start = ctrl.state is State.RUNNING
    t_attack = rig.now_s
    while out.sent < frames:
        attacker.sniff()
        out.sent += attacker.send(out.kind, min(per_step, frames - out.sent))
        rig.step()
        if out.safe_after_s is None and ctrl.state.name in SAFE:
            out.safe_after_s = rig.now_s - t_attack
    rig.run_for(0.05)  # the last frames reach every port and the log
    attacker.sniff()
    if out.safe_after_s is None and ctrl.state.name in SAFE:
        out.safe_after_s = rig.now_s - t_attack
    out.final_state, out.final_fault = ctrl.state.name, ctrl.sm.fault.name
    out.errors.extend(ctrl.errors[errors0:])
    out.host_rejected = Counter(rig.rx_stats.rejected) - host0
    out.controller_rejected = Counter(ctrl.port.stats.rejected) - ctrl0
    out.sim_s, out.wall_s = rig.now_s - sim0, time.perf_counter() - wall0


def _to_session(rig: Any, mode: Any) -> None:
    """From boot, READY or a session to RUNNING in ``mode``, as a therapist would."""
    from bench.protocol import Command, State

    ctrl = rig.controller
    rig.run_until(lambda: ctrl.state is not State.BOOT, 20.0, "controller boot")
    if ctrl.state in (State.RUNNING, State.STOPPING):
        if ctrl.state is State.RUNNING:
            rig.console.command(Command.STOP)
        rig.run_until(lambda: ctrl.state not in (State.RUNNING, State.STOPPING), 10.0, "stop")
    if ctrl.state is State.IDLE:
        rig.console.command(Command.SETUP)
        rig.run_until(lambda: ctrl.state is State.READY, 30.0, "setup")
    rig.console.command(Command.START, mode=mode, **START[mode.name.lower()])
    rig.run_until(lambda: ctrl.state is State.RUNNING, 2.0, "session start")
    rig.run_for(0.5)


def _count_lines(path: Path) -> int:
    """Frames in a candump log (one per line)."""
    if not path.is_file():
        return 0
    n = 0
    with path.open("rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            n += chunk.count(b"\n")
    return n


def campaign(
    frames: int,
    *,
    modes: Iterable[str] = MODES,
    kinds: Iterable[str] = KINDS,
    seed: int = 0,
    per_step: int = DEFAULT_PER_STEP,
    log_dir: Path | None = None,
) -> list[ModeRun]:
    """``frames`` attack frames in all, shared out over one session per (mode, kind)."""
    modes, kinds = list(modes), list(kinds)
    n = len(modes) * len(kinds)
    if not n:
        return []
    per_session = max(1, -(-frames // n))  # at least ``frames`` in all
    out = []
    with tempfile.TemporaryDirectory(prefix="bench-fuzz-") as tmp:
        d = log_dir or Path(tmp)
        d.mkdir(parents=True, exist_ok=True)
        for mode in modes:
            out.append(run_mode(mode, kinds, per_session, seed=seed, per_step=per_step, log_dir=d))
    return out


def report(runs: list[ModeRun], wall_s: float) -> str:
    sessions = [s for m in runs for s in m.sessions]
    sent = sum(s.sent for s in sessions)
    attack_wall = sum(s.wall_s for s in sessions)
    lines = [
        f"{'mode':<20} {'kind':<11} {'frames':>8} {'sim_s':>6} {'wall_s':>6} "
        f"{'end state':<24} {'safe after':>10}  rejected: bench port / controller"
    ]
    for s in sessions:
        safe = f"{s.safe_after_s:.3f} s" if s.safe_after_s is not None else "-"
        rej = _counts(s.host_rejected) + " / " + _counts(s.controller_rejected)
        end = s.final_state + (f" ({s.final_fault})" if s.final_fault not in ("", "NONE") else "")
        lines.append(f"{s.mode:<20} {s.kind:<11} {s.sent:>8} {s.sim_s:>6.1f} {s.wall_s:>6.1f} "
                     f"{end:<24} {safe:>10}  {rej}")  # fmt: skip
    outcomes = Counter(s.final_state for s in sessions)
    bad = [(f"{s.mode}/{s.kind}", p) for s in sessions for p in s.problems]
    bad += [(m.mode, p) for m in runs for p in m.problems]
    logged = sum(m.log_frames for m in runs)
    lines.append("")
    lines.append(
        f"{sent} attack frames in {len(sessions)} sessions: {attack_wall:.1f} s of wall time in "
        f"the sessions, their setup included "
        f"({sent / attack_wall if attack_wall > 0 else 0:.0f} frames/s), {wall_s:.1f} s in all "
        f"with the rigs built ({sent / wall_s if wall_s > 0 else 0:.0f} frames/s)"
    )
    lines.append(
        "end states: "
        + ", ".join(f"{k} {v}" for k, v in sorted(outcomes.items()))
        + f"; {logged} frames in the CAN logs"
    )
    for where, p in bad:
        lines.append(f"FAIL {where}: {p}")
    lines.append("every assertion held" if not bad else f"{len(bad)} assertion(s) failed")
    return "\n".join(lines)


def failed(runs: list[ModeRun]) -> bool:
    return any(m.problems or any(s.problems for s in m.sessions) for m in runs)


def _counts(c: Counter[str]) -> str:
    return ",".join(f"{k}={v}" for k, v in sorted(c.items())) or "none"


def _positive_int(text: str) -> int:
    try:
        n = int(text, 10)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"{n}: expected a number >= 1")
    return n


def _names(allowed: tuple[str, ...]) -> Any:
    def parse(text: str) -> list[str]:
        names = [t.strip() for t in text.split(",") if t.strip()]
        bad = [n for n in names if n not in allowed]
        if bad or not names:
            raise argparse.ArgumentTypeError(
                f"{text!r}: expected a comma-separated list of {', '.join(allowed)}"
            )
        return names

    return parse


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="bench fuzz",
        description="Random and forged CAN frames during sessions in each motion mode, against "
        "the reference controller.",
        epilog="exit codes: 0 every assertion held, 1 one failed, 2 invalid input",
    )
    p.add_argument("--frames", type=_positive_int, default=1_000_000,
                   help="attack frames in all (default 1000000)")  # fmt: skip
    p.add_argument("--per-step", type=_positive_int, default=DEFAULT_PER_STEP,
                   help=f"frames per 1 ms bench step (default {DEFAULT_PER_STEP})")  # fmt: skip
    p.add_argument("--modes", type=_names(MODES), default=list(MODES),
                   help=f"comma-separated (default all: {','.join(MODES)})")  # fmt: skip
    p.add_argument("--kinds", type=_names(KINDS), default=list(KINDS),
                   help=f"comma-separated (default all: {','.join(KINDS)})")  # fmt: skip
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--logs", default=None, metavar="DIR",
                   help="keep the CAN logs in DIR (default: a temporary directory)")  # fmt: skip
    args = p.parse_args(argv)
    if args.logs:
        try:
            Path(args.logs).mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            print(f"error: --logs {args.logs}: {exc.strerror}", file=sys.stderr)
            return 2
    t0 = time.perf_counter()
    runs = campaign(
        args.frames,
        modes=args.modes,
        kinds=args.kinds,
        seed=args.seed,
        per_step=args.per_step,
        log_dir=Path(args.logs) if args.logs else None,
    )
    print(report(runs, time.perf_counter() - t0))
    return 1 if failed(runs) else 0


if __name__ == "__main__":
    sys.exit(main())
