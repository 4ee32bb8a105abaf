"""Test doubles for tests of the bench's parts and of a team's own nodes and bindings.

:class:`FakePlant` is a small deterministic stand-in for the :class:`~bench.plant.api.Plant`
protocol, without PyBullet: first-order axes, no physics. Each enabled axis moves its position
towards the commanded one with time constant ``tau_s``; effort is proportional to the error.
Faults: a non-finite command (INVALID_COMMAND), the e-stop (ESTOP on every axis while pressed)
and :meth:`FakePlant.inject_fault`. The emulated CAN nodes run on it unchanged::

    from bench.nodes import NodeHost, default_nodes
    from bench.testing import FakePlant
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from bench.plant.api import (
    ALL_AXES,
    SIDES,
    AxisReading,
    DriveFault,
    DriveStatus,
    ForceReading,
)

__all__ = ["HOME", "TRAVEL", "FakePlant"]

#: where each axis starts (m, rad)
HOME = {
    "left.handle_x": 1.2,
    "left.handle_z": 0.5,
    "left.handle_phi": 3.0,
    "right.handle_x": 1.2,
    "right.handle_z": 0.5,
    "right.handle_phi": 3.0,
    "tail.bend": 0.0,
    "setup.bed_lift": 0.55,
    "setup.support_height": 0.20,
    "setup.support_fore_aft": 0.90,
}
#: each axis's travel: commands are clamped to it, the limit switches trip at its ends
TRAVEL = {
    "left.handle_x": (0.8, 1.6),
    "left.handle_z": (0.05, 1.0),
    "left.handle_phi": (1.05, 5.06),
    "right.handle_x": (0.8, 1.6),
    "right.handle_z": (0.05, 1.0),
    "right.handle_phi": (1.05, 5.06),
    "tail.bend": (-0.26, 0.26),
    "setup.bed_lift": (0.40, 0.70),
    "setup.support_height": (0.15, 0.25),
    "setup.support_fore_aft": (0.75, 1.05),
}


@dataclass
class _Axis:
    position: float
    target: float
    velocity: float = 0.0
    enabled: bool = False
    fault: DriveFault = DriveFault.NONE
    effort: float = 0.0


class FakePlant:
    """Every axis of the machine as a first-order lag; forces are set in ``forces``."""

    def __init__(self, dt_s: float = 0.001, tau_s: float = 0.01) -> None:
        self.dt_s = dt_s
        self.tau_s = tau_s
        self._steps = 0
        self._estop = False
        self.forces = {s: ForceReading(0.0, 0.0, 0.0) for s in SIDES}
        self.axes: dict[str, _Axis] = {}
        self.commands = 0
        self.reset()

    @property
    def time_s(self) -> float:
        return self._steps * self.dt_s

    def step(self, n: int = 1) -> None:
        a = self.dt_s / self.tau_s
        for _ in range(n):
            for ax in self.axes.values():
                if ax.enabled and ax.fault == DriveFault.NONE:
                    err = ax.target - ax.position
                    dx = err * a
                    ax.position += dx
                    ax.velocity = dx / self.dt_s
                    ax.effort = max(-2.0, min(2.0, 50.0 * err))
                else:
                    ax.velocity = 0.0
                    ax.effort = 0.0
            self._steps += 1

    def _ax(self, axis: str) -> _Axis:
        try:
            return self.axes[axis]
        except KeyError:
            raise KeyError(f"no axis '{axis}'") from None

    def command(self, axis: str, position: float, velocity: float = 0.0) -> None:
        ax = self._ax(axis)
        self.commands += 1
        if not (math.isfinite(position) and math.isfinite(velocity)):
            ax.fault = DriveFault.INVALID_COMMAND
            return
        lo, hi = TRAVEL[axis]
        ax.target = min(max(position, lo), hi)

    def enable(self, axis: str, on: bool = True) -> None:
        self._ax(axis).enabled = on

    def reset_fault(self, axis: str) -> None:
        ax = self._ax(axis)
        if not (self._estop and ax.fault == DriveFault.ESTOP):
            ax.fault = DriveFault.NONE

    def inject_fault(self, axis: str, fault: DriveFault) -> None:
        self._ax(axis).fault = fault

    def read(self, axis: str) -> AxisReading:
        ax = self._ax(axis)
        status = DriveStatus.OK
        if not ax.enabled:
            status |= DriveStatus.DISABLED
        if ax.fault != DriveFault.NONE:
            status |= DriveStatus.FAULT
        return AxisReading(
            ax.position, ax.velocity, ax.effort, round(ax.position * 1e5), status, ax.fault
        )

    def fault(self, axis: str) -> DriveFault:
        return self._ax(axis).fault

    def force(self, side: str) -> ForceReading:
        return self.forces[side]

    def limit_switches(self) -> dict[str, bool]:
        out = {}
        for axis in ALL_AXES:
            lo, hi = TRAVEL[axis]
            p = self.axes[axis].position
            out[f"{axis}.min"] = p <= lo + 1e-6
            out[f"{axis}.max"] = p >= hi - 1e-6
        return out

    def set_estop(self, pressed: bool) -> None:
        self._estop = pressed
        if pressed:
            for ax in self.axes.values():
                ax.fault = DriveFault.ESTOP

    @property
    def estop_pressed(self) -> bool:
        return self._estop

    def reset(self) -> None:
        self._steps = 0
        self._estop = False
        self.axes = {a: _Axis(HOME[a], HOME[a]) for a in ALL_AXES}

    def close(self) -> None:
        pass
