"""The node host (the rig): owns the emulated nodes, steps them with the plant on bench time.

One :meth:`NodeHost.step` of ``dt_s``:

1. poll the bus without blocking and hand every checked frame to the nodes that consume it
   (rejected frames go to ``on_reject``, so drives can count bad setpoints in a row);
2. let every node act (state machines, commands into the plant);
3. step the plant by ``dt_s`` and advance the bench clock;
4. send every message whose DBC cycle time has come, then release delayed (fault-injected) frames.

Nothing raises out of a step because of what arrived on the bus: bad frames are counted in
``host.port.stats`` and a node that throws is counted in ``host.node_errors`` and logged.
"""

from __future__ import annotations

import logging
import math
import time
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from types import TracebackType

import can

from bench.canbus.binding import Binding, load_binding
from bench.canbus.clock import BenchClock, to_ns
from bench.canbus.faults import FaultInjector
from bench.canbus.load import BusLoadMeter
from bench.canbus.port import CanPort, RxFrame
from bench.canbus.recorder import Recorder
from bench.errors import BenchError
from bench.nodes.base import Node, NodeConfig
from bench.nodes.drive import DriveNode
from bench.nodes.force import ForceSensorNode
from bench.nodes.safety import SafetyNode
from bench.nodes.setup import SetupNode
from bench.nodes.stepper import StepperNode
from bench.plant.api import SERVO_AXES, SIDES, Plant

log = logging.getLogger(__name__)


def default_nodes(plant: Plant, binding: Binding, config: NodeConfig | None = None) -> list[Node]:
    """The whole machine: six servo drives, the tail stepper, setup, two force sensors, safety."""
    nodes: list[Node] = [DriveNode(axis, plant, binding, config) for axis in SERVO_AXES]
    nodes.append(StepperNode(plant, binding, config))
    nodes.append(SetupNode(plant, binding))
    nodes.extend(ForceSensorNode(side, plant, binding, config) for side in SIDES)
    nodes.append(SafetyNode(plant, binding, config))
    return nodes


@dataclass
class _Periodic:
    node: Node
    prefix: str
    message: str
    period_ns: int
    due_ns: int
    #: role -> signal for the roles bound to ``message`` (Binding.to_signals for one message)
    signal_of: dict[str, str] = field(default_factory=dict)
    #: role -> (signal, minimum, maximum, default): the mapping and Codec.clip in one table
    clip_of: dict[str, tuple[str, float, float, float]] = field(default_factory=dict)


class NodeHost:
    """Emulated nodes + plant + bus port, stepped together on one bench clock."""

    def __init__(
        self,
        bus: can.BusABC | CanPort,
        plant: Plant,
        clock: BenchClock | None = None,
        binding: Binding | None = None,
        *,
        nodes: Iterable[Node] | None = None,
        config: NodeConfig | None = None,
        injector: FaultInjector | None = None,
        recorder: Recorder | None = None,
        meter: BusLoadMeter | None = None,
        step_plant: bool = True,
    ) -> None:
        self.binding = binding or load_binding()
        self.codec = self.binding.codec
        if isinstance(bus, CanPort):
            self.port = bus
            self.clock = bus.clock
        else:
            self.clock = clock or BenchClock()
            self.port = CanPort(
                bus,
                self.codec,
                self.clock,
                injector=injector,
                recorder=recorder,
                meter=meter,
                name="nodes",
            )
        self.plant = plant
        self.step_plant = step_plant
        self.nodes = (
            list(nodes) if nodes is not None else default_nodes(plant, self.binding, config)
        )
        self.node_errors: Counter[str] = Counter()
        self.protocol_mismatch = False
        self.steps = 0
        self._closed = False
        self._subs: dict[str, list[Node]] = {}
        self._periodic: list[_Periodic] = []
        self._next_due_ns = 0  # the earliest due_ns of _periodic: no step looks before it
        self._protocol_msgs = set(self.binding.messages("controller.protocol"))
        self._build()

    def _build(self) -> None:
        b = self.binding
        for node in self.nodes:
            for prefix in node.rx_prefixes():
                for msg in b.messages(prefix):
                    subs = self._subs.setdefault(msg, [])
                    if node not in subs:
                        subs.append(node)
            for prefix in node.tx_prefixes():
                for msg in b.messages(prefix):
                    cycle = self.codec.spec(msg).cycle_s
                    if not cycle:
                        log.warning("%s has no GenMsgCycleTime: %s never sends it", msg, node)
                        continue
                    signal_of = {r: s for r, (m, s) in b.roles.items() if m == msg}
                    clip = self.codec.spec(msg).clip_table
                    clip_of = {r: (s, *clip[s]) for r, s in signal_of.items() if s in clip}
                    self._periodic.append(
                        _Periodic(node, prefix, msg, to_ns(cycle), 0, signal_of, clip_of)
                    )
        sent = {p.message for p in self._periodic}
        self.port.loopback |= {self.codec.spec(m).frame_id for m in sent if m in self._subs}

    def node(self, role: str) -> Node:
        """The node whose role prefix is ``role`` (``left.handle_x``, ``safety`` ...)."""
        for n in self.nodes:
            if n.role == role:
                return n
        roles = ", ".join(n.role for n in self.nodes)
        raise BenchError(f"no emulated node '{role}' (nodes: {roles})")

    # -- stepping -------------------------------------------------------------------------
    def step(self, dt_s: float) -> None:
        t = self.clock.now_s
        for f in self.port.poll():
            self._dispatch(f, t)
        for node in self.nodes:
            try:
                node.update(t, dt_s)
            except Exception:
                self._node_error(node, "update")
        if self.step_plant:
            self.plant.step(max(1, round(dt_s / self.plant.dt_s)))
        self.clock.step(dt_s)
        self._send_due()
        self.port.pump()
        if self.port.recorder is not None:
            self.port.recorder.flush()
        self.steps += 1

    def run(self, duration_s: float, dt_s: float = 0.001) -> None:
        """``duration_s`` of bench time in steps of ``dt_s``, as fast as the host can."""
        for _ in range(round(duration_s / dt_s)):
            self.step(dt_s)

    def run_realtime(self, duration_s: float, dt_s: float = 0.001) -> None:
        """Like :meth:`run` but paced to the wall clock: for a real bus or another process."""
        start = time.monotonic()
        for i in range(round(duration_s / dt_s)):
            self.step(dt_s)
            lag = start + (i + 1) * dt_s - time.monotonic()
            if lag > 0:
                time.sleep(lag)

    def _dispatch(self, f: RxFrame, t_s: float) -> None:
        name = f.name
        if name is None:
            return
        nodes = self._subs.get(name, ())
        if f.decoded is None:
            for node in nodes:
                try:
                    node.on_reject(name, f.kind, t_s)
                except Exception:
                    self._node_error(node, "on_reject")
            return
        roles = self.binding.to_roles(name, f.decoded.values)
        if name in self._protocol_msgs:
            self._check_protocol(roles)
        for node in nodes:
            try:
                node.on_rx(name, roles, t_s)
            except Exception:
                self._node_error(node, "on_rx")

    def _check_protocol(self, roles: dict[str, float]) -> None:
        major = roles.get("controller.protocol.major")
        if major is None:
            return
        mismatch = int(major) != self.codec.protocol_version[0]
        if mismatch != self.protocol_mismatch:
            level = logging.ERROR if mismatch else logging.INFO
            log.log(
                level,
                "controller speaks protocol major %d, nodes %d",
                int(major),
                self.codec.protocol_version[0],
            )
            self.protocol_mismatch = mismatch
            for node in self.nodes:
                node.set_protocol_ok(not mismatch)

    def _send_due(self) -> None:
        now = self.clock.now_ns
        if now < self._next_due_ns:
            return
        t = self.clock.now_s
        cache: dict[tuple[int, str], dict[str, float]] = {}
        next_due = -1
        for p in self._periodic:
            if now >= p.due_ns:
                p.due_ns += p.period_ns
                if p.due_ns <= now:  # fell behind (dt longer than the cycle): no burst
                    p.due_ns = now + p.period_ns
                key = (id(p.node), p.prefix)
                try:
                    values = cache.get(key)
                    if values is None:
                        values = cache[key] = p.node.tx(p.prefix, t)
                    self.port.send(p.message, self._clipped(p, values))
                except Exception:
                    self._node_error(p.node, f"tx {p.message}")
            if next_due < 0 or p.due_ns < next_due:
                next_due = p.due_ns
        self._next_due_ns = next_due

    def send_now(self, node: Node, prefix: str) -> None:
        """Send ``node``'s messages under ``prefix`` at once (an event, such as a new command);
        their next cyclic frame follows one cycle later."""
        now, t = self.clock.now_ns, self.clock.now_s
        values: dict[str, float] | None = None
        for p in self._periodic:
            if p.node is not node or p.prefix != prefix:
                continue
            try:
                if values is None:
                    values = node.tx(prefix, t)
                self.port.send(p.message, self._clipped(p, values))
            except Exception:
                self._node_error(node, f"tx {p.message}")
            p.due_ns = now + p.period_ns
            self._next_due_ns = min(self._next_due_ns, p.due_ns)

    def _clipped(self, p: _Periodic, values: dict[str, float]) -> dict[str, float]:
        """``codec.clip(p.message, self._signals(p, values))`` in one pass: the same values,
        saturated into the DBC ranges, and the same errors for an unbound or unknown role."""
        clip_of = p.clip_of
        roles = self.binding.roles
        out: dict[str, float] = {}
        for role, v in values.items():
            entry = clip_of.get(role)
            if entry is None:
                if role in roles:
                    continue  # a role of another message under the same prefix
                return self.codec.clip(p.message, self._signals(p, values))  # raises for it
            sig, lo, hi, default = entry
            fv = float(v)
            out[sig] = min(max(fv, lo), hi) if math.isfinite(fv) else default
        return out

    def _signals(self, p: _Periodic, values: dict[str, float]) -> dict[str, float]:
        """``binding.to_signals(values)[p.message]``: an unbound role raises as it does there."""
        signal_of = p.signal_of
        roles = self.binding.roles
        out: dict[str, float] = {}
        for role, v in values.items():
            sig = signal_of.get(role)
            if sig is not None:
                out[sig] = v
            elif role not in roles:
                self.binding.where(role)  # raises BusError naming the role
        return out

    def _node_error(self, node: Node, where: str) -> None:
        key = f"{node.role}.{where}"
        self.node_errors[key] += 1
        if self.node_errors[key] <= 3:
            log.exception("%s: error in %s (kept running)", node, where)

    # -- lifetime -------------------------------------------------------------------------
    def close(self) -> None:
        """Shut the port's bus down and flush the recorder (idempotent; the plant is not closed)."""
        if self._closed:
            return
        self._closed = True
        self.port.close()

    def __enter__(self) -> NodeHost:
        return self

    def __exit__(
        self, et: type[BaseException] | None, ev: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
