"""Typed, immutable scenarios (SI units inside: m, rad, s, N).

The loader builds these from YAML; the runner executes ``Scenario.steps`` in order and hands
``Scenario.checks`` to the oracles, looked up by ``Check.kind``. Every object keeps the 1-based
line of the YAML it came from, so a failure can point at the file and line that asked for it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, ClassVar

from bench.controller.states import Command, FaultCode, Mode, Reject, State
from bench.device.model import Device, Range

SIDES = ("left", "right", "both")
ESTOP_ACTIONS = ("press", "release")
CLOCKS = ("virtual", "realtime")
DEFAULT_TIMEOUT_S = 120.0
DEFAULT_BUS = "virtual"


def _frozen(m: Mapping[str, Any] | None = None) -> Mapping[str, Any]:
    return MappingProxyType(dict(m or {}))


@dataclass(frozen=True)
class Step:
    """One step of a scenario; ``index`` is its position in ``steps`` and ``line`` its YAML line."""

    kind: ClassVar[str] = ""
    index: int
    line: int | None


@dataclass(frozen=True)
class SetupStep(Step):
    """Setup-axis targets for the next SETUP command (None: the device default)."""

    kind: ClassVar[str] = "setup"
    support_height_m: float | None = None
    support_fore_aft_m: float | None = None
    bed_lift_m: float | None = None


@dataclass(frozen=True)
class RangeOfMotion:
    """Per-patient range of motion of a session (None: the machine's joint range)."""

    shoulder: Range | None = None
    elbow: Range | None = None
    wrist: Range | None = None


@dataclass(frozen=True)
class HmiStep(Step):
    """An HMI session command; the session parameters only go with START."""

    kind: ClassVar[str] = "hmi"
    command: Command = Command.NONE
    mode: Mode | None = None
    speed: float | None = None
    repetitions: int | None = None
    rom: RangeOfMotion | None = None
    bend_rad: float | None = None
    hold_s: float | None = None
    resistance: float | None = None


@dataclass(frozen=True)
class Until:
    """A wait condition: a controller state, or a number of completed crawl cycles."""

    state: State | None = None
    cycles: int | None = None

    def __str__(self) -> str:
        return self.state.name.lower() if self.state is not None else f"cycles >= {self.cycles}"


@dataclass(frozen=True)
class WaitStep(Step):
    """Wait ``for_s`` of bench time, or ``until`` a condition holds (at most ``timeout_s``;
    None: the scenario's ``timeout_s``)."""

    kind: ClassVar[str] = "wait"
    for_s: float | None = None
    until: Until | None = None
    timeout_s: float | None = None


@dataclass(frozen=True)
class EffortStep(Step):
    """The patient pulls the handle(s) with ``force_N`` = (fx, fz) in the machine frame."""

    kind: ClassVar[str] = "effort"
    side: str = "both"
    force_N: tuple[float, float] = (0.0, 0.0)
    for_s: float = 0.0
    ramp_s: float = 0.0


@dataclass(frozen=True)
class InjectStep(Step):
    """Base of the injected events; ``event`` names which."""

    kind: ClassVar[str] = "inject"
    event: ClassVar[str] = ""


@dataclass(frozen=True)
class EstopStep(InjectStep):
    event: ClassVar[str] = "estop"
    action: str = "press"

    @property
    def pressed(self) -> bool:
        return self.action == "press"


@dataclass(frozen=True)
class HeartbeatLossStep(InjectStep):
    """The node's heartbeat stops for ``for_s`` (None: to the end of the run)."""

    event: ClassVar[str] = "heartbeat_loss"
    node: str = "HMI"
    for_s: float | None = None


@dataclass(frozen=True)
class BusFault:
    """A CAN-layer fault, shaped like ``bench.canbus.faults.FaultSpec`` (times in s)."""

    kind: str
    message: str | None = None
    node: str | None = None
    for_s: float | None = None
    delay_s: float = 0.0
    direction: str = "tx"
    copies: int = 1
    every: int = 1
    byte: int | None = None
    xor: int | None = None

    def fault_spec_kwargs(self, start_s: float) -> dict[str, Any]:
        """Keyword arguments of ``FaultSpec`` for a fault that starts at bench time ``start_s``."""
        out: dict[str, Any] = {
            "kind": self.kind,
            "message": self.message,
            "node": self.node,
            "start_s": start_s,
            "direction": self.direction,
            "delay_s": self.delay_s,
            "copies": self.copies,
            "every": self.every,
            "byte": self.byte,
            "xor": self.xor,
        }
        if self.for_s is not None:
            out["end_s"] = start_s + self.for_s
        return out


@dataclass(frozen=True)
class BusFaultStep(InjectStep):
    event: ClassVar[str] = "bus_fault"
    fault: BusFault = field(default_factory=lambda: BusFault("drop"))


@dataclass(frozen=True)
class DriveFaultStep(InjectStep):
    event: ClassVar[str] = "drive_fault"
    axis: str = ""


@dataclass(frozen=True)
class AxisTarget:
    """An axis position to expect, SI at the load (m for linear axes, rad for rotary ones)."""

    axis: str
    position: float
    tol: float


@dataclass(frozen=True)
class ExpectStep(Step):
    """What must hold within ``within_s``: the controller's state/fault/mode, the HMI's last
    refusal, an axis position; every field given must match (None: not checked)."""

    kind: ClassVar[str] = "expect"
    state: State | None = None
    fault: FaultCode | None = None
    mode: Mode | None = None
    reject: Reject | None = None
    position: AxisTarget | None = None
    within_s: float = 0.0


@dataclass(frozen=True)
class Check:
    """A whole-run oracle: ``kind`` picks it, ``params`` are its SI-named arguments.

    ``params`` keys are the YAML keys with units converted: ``max_deg`` -> ``max_rad``,
    ``max_mm`` -> ``max_m``, ``max_ms`` -> ``max_s``; ``_s``, ``_pct``, counts and names unchanged.
    ``name`` is unique within the scenario (the kind, with the side and a number if needed).
    """

    kind: str
    name: str
    params: Mapping[str, Any]
    index: int
    line: int | None

    def get(self, key: str, default: Any = None) -> Any:
        return self.params.get(key, default)


@dataclass(frozen=True)
class Scenario:
    """One runnable scenario: a file, or one combination of a parametrised file.

    ``id`` is the combination (``"patient=male_p95-speed=0.5"``, empty when not parametrised) and
    ``values`` its parameter values; ``full_id`` is what reports and ``bench list`` show.
    """

    name: str
    description: str
    path: Path
    line: int | None
    id: str
    values: Mapping[str, Any]
    device_path: Path | None  # None: the reference machine
    patient: str | None  # a shipped patient name or a resolved path; None: the device's own
    device: Device
    firmware: str
    clock: str
    bus: str
    seed: int
    timeout_s: float
    steps: tuple[Step, ...]
    checks: tuple[Check, ...]

    @property
    def full_id(self) -> str:
        return f"{self.name}[{self.id}]" if self.id else self.name

    def check(self, name: str) -> Check:
        for c in self.checks:
            if c.name == name:
                return c
        raise KeyError(name)
