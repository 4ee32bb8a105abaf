"""The bench rig: plant, emulated nodes (with the console), bus and firmware, on one clock.

``BenchRig`` composes what a run needs and steps it: every ``node_step_s`` the node host polls
the bus, lets the nodes act, steps the physics and sends the frames that are due; every control
period the in-process reference controller (``firmware="reference"``) runs one cycle on its own
connection to the same bus. With ``firmware="external"`` nothing of the bench plays the
controller: the firmware under test sits on the bus (vcan, the remote bus, a real adapter) and
the clock must be ``realtime``.

The firmware is picked by a spec string from :mod:`bench.firmware` (``reference``,
``faulty:KIND``, ``python:module:factory``, ``sil:PATH``, ``external``); the rig steps a lockstep
firmware every control period and leaves an external one alone.
"""

from __future__ import annotations

import itertools
import logging
import math
import os
import time
from collections.abc import Callable
from pathlib import Path
from types import TracebackType
from typing import Any

from bench.canbus import BenchClock, BusLoadMeter, FaultInjector, FaultSpec, Recorder, open_bus
from bench.canbus.binding import Binding, load_binding
from bench.canbus.clock import to_ns
from bench.console import Console
from bench.device import load_device
from bench.device.model import Device
from bench.errors import BenchError, BenchTimeout
from bench.firmware import Firmware, FirmwareContext, make_firmware
from bench.nodes.base import NodeConfig
from bench.nodes.hmi import HmiNode
from bench.nodes.host import NodeHost, default_nodes
from bench.plant import make_plant
from bench.plant.api import SimulatedPlant
from bench.protocol import NodeFault
from bench.protocol.views import Views

log = logging.getLogger(__name__)

CLOCKS = ("virtual", "realtime")
#: on the realtime clock, how much faster than real time the bench may run to catch up a lag
CATCH_UP = 2.0
#: on the realtime clock the bench's lateness is kept as the worst of each 10 ms of bench time
LAG_WINDOW_NS = 10_000_000
#: the patient's efforts are updated every 5 ms of bench time
EFFORT_NS = 5_000_000
_channels = itertools.count()


def unique_virtual_channel(prefix: str = "bench") -> str:
    """A virtual bus spec no other run in this process (or xdist worker) shares."""
    worker = os.environ.get("PYTEST_XDIST_WORKER", "main")
    return f"virtual:{prefix}-{worker}-{os.getpid()}-{next(_channels)}"


class BenchRig:
    """Plant + node host + console + (optionally) the in-process firmware, stepped together."""

    def __init__(
        self,
        device: Device | None = None,
        *,
        bus: str | None = None,
        firmware: str = "reference",
        clock: str = "virtual",
        seed: int | None = 0,
        log_path: str | Path | None = None,
        node_step_s: float = 0.001,
        binding: Binding | None = None,
        plant: SimulatedPlant | None = None,
        node_config: NodeConfig | None = None,
        gui: bool = False,
        patient_model: str | None = None,
        sensor_noise: bool = False,
    ) -> None:
        """``seed`` seeds the plant's random parts; ``sensor_noise`` turns on the handle force
        sensors' Gaussian noise (``handle_force_noise_N`` of the device), drawn from it."""
        if clock not in CLOCKS:
            raise BenchError(f"unknown clock '{clock}' (clocks: {', '.join(CLOCKS)})")
        from bench.firmware import is_lockstep

        if not is_lockstep(firmware) and clock != "realtime":
            raise BenchError(f"firmware '{firmware}' runs on the wall clock: use --clock realtime")
        self.device = device or load_device()
        self.bus_spec = bus or unique_virtual_channel()
        self.firmware_name = firmware
        self.clock_kind = clock
        self.node_step_s = node_step_s
        self.clock = BenchClock()
        self.binding = binding or load_binding()
        self._closed = False
        self._opened: list[Any] = []
        try:
            self.plant = plant or make_plant(
                "pybullet", self.device, seed=seed, gui=gui, patient_model=patient_model,
                noise=sensor_noise,
            )  # fmt: skip
            self._opened.append(self.plant)
            self.injector = FaultInjector(self.binding.codec)
            self.recorder = Recorder(log_path) if log_path is not None else None
            self.meter = BusLoadMeter()
            nodes = default_nodes(self.plant, self.binding, node_config)
            self.hmi = HmiNode(self.plant, self.binding, self.device)
            nodes.append(self.hmi)
            self.host = NodeHost(
                open_bus(self.bus_spec),
                self.plant,
                self.clock,
                self.binding,
                nodes=nodes,
                injector=self.injector,
                recorder=self.recorder,
                meter=self.meter,
            )
            self._opened.append(self.host)
            stem = Path(log_path).with_suffix("") if log_path is not None else None
            ctx = FirmwareContext(
                self.bus_spec, self.clock, self.binding, self.device, open_bus, log_stem=stem
            )
            self.firmware: Firmware = make_firmware(firmware, ctx)
            self._opened.append(self.firmware)
            self._lockstep = self.firmware.lockstep
            self._control_ns = max(1, to_ns(self.firmware.period_s))
        except BaseException:
            self.close()
            raise
        self.console = Console(self.hmi, self.host)
        self.views = Views(self.binding)
        self._efforts: dict[str, tuple[float, float, float, float, float]] = {}
        self._injected_until = 0.0  # bench time when the last injected fault with an end ends
        self._node_ns = to_ns(node_step_s)
        self._wall0: float | None = None
        self._sim0 = 0.0
        self._last_wall = 0.0  # when the last realtime step ended (wall clock)
        #: on the realtime clock: how late the bench was on the wall clock, the worst of each
        #: LAG_WINDOW_NS of bench time, as [t_s, lag_s] rows (see :meth:`step`)
        self.lag: list[tuple[float, float]] = []
        self._lag_worst = 0.0
        self.observers: list[Callable[[BenchRig], None]] = []

    @property
    def controller(self) -> Any:
        """The in-process reference controller object (None for any other firmware)."""
        return getattr(getattr(self, "firmware", None), "controller", None)

    # ---------------------------------------------------------------------------- stepping
    @property
    def now_s(self) -> float:
        return self.clock.now_s

    def step(self) -> None:
        """One node step; the firmware's cycle when its period comes round."""
        if self._wall0 is None:
            self._wall0, self._sim0 = time.monotonic(), self.clock.now_s
            self._last_wall = self._wall0
        self.host.step(self.node_step_s)
        if self._lockstep and self.clock.now_ns % self._control_ns == 0:
            self.firmware.step()
        if self._efforts and self.clock.now_ns % EFFORT_NS == 0:
            self._apply_efforts(self.clock.now_s)
        for obs in self.observers:
            obs(self)
        if self.clock_kind == "realtime":
            # due on the wall clock; after a stall, catch up no faster than CATCH_UP x real time
            # (a burst would squeeze the wall-clock spacing of an external firmware's frames
            # into bench time: 5 ms between setpoints would look like 50 ms at 10x)
            due = self._wall0 + (self.clock.now_s - self._sim0)
            earliest = self._last_wall + self.node_step_s / CATCH_UP
            now = time.monotonic()
            self._lag_worst = max(self._lag_worst, now - due)
            if self.clock.now_ns % LAG_WINDOW_NS == 0:
                self.lag.append((self.clock.now_s, self._lag_worst))
                self._lag_worst = 0.0
            wait = max(due, earliest) - now
            if wait > 0:
                time.sleep(wait)
            self._last_wall = time.monotonic()

    def run_for(self, seconds: float) -> None:
        end = self.clock.now_ns + to_ns(seconds)
        while self.clock.now_ns < end:
            self.step()

    def run_until(self, predicate: Callable[[], bool], timeout_s: float, what: str) -> float:
        """Step until ``predicate()``; the time it took. BenchTimeout naming ``what`` otherwise."""
        start = self.clock.now_s
        end = self.clock.now_ns + to_ns(timeout_s)
        while not predicate():
            if self.clock.now_ns >= end:
                raise BenchTimeout(f"{what}: not reached within {timeout_s:g} s")
            self.step()
        return self.clock.now_s - start

    def send_hmi(self, command: int, **params: float) -> None:
        """A console command in the protocol's units, sent at once (see :attr:`console` for SI)."""
        self.hmi.command(command, **params)
        self.host.send_now(self.hmi, "hmi.session")

    # ---------------------------------------------------------------------------- scenario hands
    def tap_rx(self, fn: Callable[[Any], None]) -> None:
        """Call ``fn`` with every frame the bench side receives (accepted or rejected)."""
        self.host.port.rx_taps.append(fn)

    def tap_tx(self, fn: Callable[[Any, float], None]) -> None:
        """Call ``fn(message, t_s)`` with every frame the bench side puts on the bus."""
        self.host.port.tx_taps.append(fn)

    @property
    def rx_stats(self) -> Any:
        """The bench side's receive counts: frames accepted, rejected (by reason), sent."""
        return self.host.port.stats

    def truth(self) -> Any:
        """The simulator's ground truth now (:meth:`SimulatedPlant.ground_truth`): checks only."""
        return self.plant.ground_truth()

    def read(self, axis: str) -> Any:
        """An axis reading of the plant (what its drive or actuator measures)."""
        return self.plant.read(axis)

    def set_estop(self, pressed: bool) -> None:
        """Press or release the e-stop button."""
        self.plant.set_estop(pressed)

    def inject_bus_fault(self, spec: FaultSpec) -> None:
        """A CAN-layer fault on the bench side's frames (see :mod:`bench.canbus.faults`)."""
        self.injector.add(spec)
        if math.isfinite(spec.end_s):
            self._injected_until = max(self._injected_until, spec.end_s)
        else:
            self._injected_until = math.inf

    def silence_heartbeat(self, node: str, for_s: float | None = None) -> str:
        """Stop the heartbeat of DBC node ``node`` for ``for_s`` (None: for good); the message."""
        message = self.views.message(self.views.device_of_node(node), "heartbeat")
        now = self.now_s
        end = math.inf if for_s is None else now + for_s
        self.inject_bus_fault(FaultSpec("drop", message, now, end))
        return message

    def fault_drive(
        self, axis: str, code: NodeFault = NodeFault.INTERNAL, for_s: float | None = None
    ) -> None:
        """Put the emulated node of ``axis`` (a drive, the stepper, a setup axis) in FAULT;
        ``for_s``: no FaultReset clears it for that long (None: the next one does)."""
        node = self.host.node("setup" if axis.startswith("setup.") else axis)
        node.inject_fault(code, self.now_s, for_s)
        if for_s is not None:
            self._injected_until = max(self._injected_until, self.now_s + for_s)

    def pull(
        self, side: str, force_N: tuple[float, float], t0_s: float, t1_s: float, ramp_s: float
    ) -> None:
        """The patient pulls ``side``'s grip with (fx, fz) from ``t0_s`` to ``t1_s``, ramped."""
        self._efforts[side] = (t0_s, t1_s, ramp_s, force_N[0], force_N[1])

    def injections_over(self) -> bool:
        """Whether every injected fault with an end has ended."""
        return self.now_s >= self._injected_until

    def _apply_efforts(self, t: float) -> None:
        plant = self.plant
        for side, (t0, t1, ramp, fx, fz) in list(self._efforts.items()):
            if t >= t1:
                plant.set_patient_effort(side, 0.0, 0.0)
                del self._efforts[side]
                continue
            k = 1.0
            if ramp > 0:
                k = min(1.0, (t - t0) / ramp, (t1 - t) / ramp)
            plant.set_patient_effort(side, k * fx, k * fz)

    # ---------------------------------------------------------------------------- lifetime
    def close(self) -> None:
        """Close bus connections, the log and the plant (idempotent; nothing recorded is lost)."""
        if self._closed:
            return
        self._closed = True
        for obj in reversed(self._opened):
            try:
                obj.close()
            except Exception:  # closing must go on: the log and plant still need closing
                log.exception("closing %r", obj)
        if getattr(self, "recorder", None) is not None:
            try:
                self.recorder.close()  # type: ignore[union-attr]
            except Exception:
                log.exception("closing the CAN log")

    def __enter__(self) -> BenchRig:
        return self

    def __exit__(
        self, et: type[BaseException] | None, ev: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
