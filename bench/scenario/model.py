"""Typed, immutable scenarios (SI units inside: m, rad, s, N).

The loader builds these from YAML; the runner executes ``Scenario.steps`` in order (each step
kind is a module of :mod:`bench.scenario.steps`) and hands ``Scenario.checks`` to the oracles
(:mod:`bench.scenario.oracles`), looked up by ``Check.kind``. Every object keeps the 1-based
line of the YAML it came from, so a failure can point at the file and line that asked for it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any, ClassVar

from bench.device.model import Device, Range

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
    #: requirement ids the step's own check verifies (an expect or wait step's ``verifies``)
    verifies: tuple[str, ...] = ()


@dataclass(frozen=True)
class RangeOfMotion:
    """Per-patient range of motion of a session (None: the machine's joint range)."""

    shoulder: Range | None = None
    elbow: Range | None = None
    wrist: Range | None = None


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
    #: the requirement ids it verifies (from the check kind and its parameters)
    requirements: tuple[str, ...] = ()
    #: added by the bench (conformance on every run), not written in the file
    implicit: bool = False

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
    #: firmware features the scenario needs (declared, and the modes its steps start)
    requires: tuple[str, ...] = ()
    #: conformance checks the scenario opts out of, by name
    conformance_off: tuple[str, ...] = ()
    #: the protocol binding (None: the shipped one for assets/trainer.dbc)
    binding_path: Path | None = None
    #: the arm chain the therapist enters (l1..l4, m) when it differs from the true patient's
    entered: tuple[float, float, float, float] | None = None
    #: the plant's patient model ("rigid" or "realistic"; None: the patient file's)
    patient_model: str | None = None

    @property
    def entered_arm(self) -> Any:
        """The arm the firmware is told (``entered``, else the true patient's)."""
        if self.entered is None:
            return self.device.arm
        from bench.device.model import ArmModel

        return ArmModel(*self.entered, self.device.arm.ranges)

    @property
    def full_id(self) -> str:
        return f"{self.name}[{self.id}]" if self.id else self.name

    def check(self, name: str) -> Check:
        for c in self.checks:
            if c.name == name:
                return c
        raise KeyError(name)
