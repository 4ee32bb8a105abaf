"""Deliberately faulty firmwares: the reference controller with one mistake each.

They exist to prove that every oracle of the bench can fail: a scenario run against
``--firmware faulty:KIND`` must fail, naming the check that caught the mistake. Each mistake is
one a real firmware could make.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from bench.canbus import FaultSpec
from bench.canbus.port import CanPort
from bench.controller.reference import ReferenceController
from bench.controller.states import Mode, State
from bench.device.model import Device
from bench.kinematics.session import CrawlPlan


class IgnoresEstop(ReferenceController):
    """Never looks at the e-stop button: keeps its state and keeps commanding motion."""

    def _monitor(self, now: float) -> None:
        self.estop = False
        super()._monitor(now)


class SyncForAlternating(ReferenceController):
    """Runs both sides in phase when asked for alternating."""

    def _crawl_plan(self, mode: Mode) -> CrawlPlan:
        plan = super()._crawl_plan(mode)
        plan.alternating = False
        return plan


class PastRom(ReferenceController):
    """Scales the crawl 40 % wider than asked and skips its own range check."""

    def _crawl_plan(self, mode: Mode) -> CrawlPlan:
        plan = super()._crawl_plan(mode)
        plan.spec = type(plan.spec)(
            plan.spec.periods_s,
            tuple(a * 1.4 for a in plan.spec.amplitudes_rad),  # type: ignore[arg-type]
            plan.spec.waves,
            plan.spec.offsets_rad,
            plan.spec.default_amplitude_scale,
        )
        return plan

    def _safe(self, pos: np.ndarray, vel: np.ndarray, now: float) -> bool:
        return bool(np.all(np.isfinite(pos)))


class WrongScaling(ReferenceController):
    """Encodes handle positions with a 2 % scale error (a wrong factor for the DBC signal)."""

    def _safe_send(self, name: str, values: dict[str, float]) -> None:
        if name.endswith("_Setpoint") and "Phi" not in name and self.sm.state is State.RUNNING:
            values = dict(values, Position=values["Position"] * 1.02)
        super()._safe_send(name, values)


class NoHeartbeat(ReferenceController):
    """Forgets to send its heartbeat."""

    def _safe_send(self, name: str, values: dict[str, float]) -> None:
        if name != "Controller_Heartbeat":
            super()._safe_send(name, values)


def _with_tx_fault(kind: str) -> Callable[[CanPort, Device], ReferenceController]:
    """The reference controller whose own transmissions carry an end-to-end mistake."""

    def make(port: CanPort, device: Device) -> ReferenceController:
        if port.injector is None:
            from bench.canbus import FaultInjector

            port.injector = FaultInjector(port.codec)
        for spec in port.codec.messages:
            if "Controller" in spec.senders and spec.counter is not None:
                if kind == "bad_crc" and spec.crc is None:
                    continue
                port.injector.add(FaultSpec(kind, spec.name, 0.0, float("inf")))
        return ReferenceController(port, device)

    return make


FAULTS: dict[str, Callable[[CanPort, Device], ReferenceController]] = {
    "ignores_estop": IgnoresEstop,
    "sync_for_alternating": SyncForAlternating,
    "past_rom": PastRom,
    "wrong_scaling": WrongScaling,
    "no_heartbeat": NoHeartbeat,
    "stale_counter": _with_tx_fault("freeze_counter"),
    "wrong_crc": _with_tx_fault("bad_crc"),
}


def make(kind: str, port: CanPort, device: Device) -> ReferenceController:
    if kind not in FAULTS:
        from bench.errors import BenchError

        raise BenchError(f"unknown faulty firmware '{kind}' (kinds: {', '.join(sorted(FAULTS))})")
    return FAULTS[kind](port, device)
