"""What the bench needs of a firmware under test, whatever it is made of.

A firmware is judged only by the frames it sends (see :mod:`bench.scenario.oracles`); this
interface is how the bench *runs* it. A lockstep firmware (the reference controller, a Python
model, a C library loaded with ``sil:``) is stepped by the rig on the bench clock, one
:meth:`Firmware.step` per control period, and reads and writes its frames on its own connection
to the run's bus. An external firmware (a process on vcan, the remote bus or a real adapter)
runs on its own wall clock: the rig never steps it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from bench.errors import BenchError

if TYPE_CHECKING:
    import can

    from bench.canbus.binding import Binding
    from bench.canbus.clock import BenchClock
    from bench.canbus.port import CanPort
    from bench.device.model import Device

#: Features a firmware may implement and a scenario may require (``requires:``). The motion
#: modes are the DBC's ``Hmi_SessionCommand.Mode`` values; ``patient_setup`` is the arm chain of
#: ``Hmi_PatientSetup`` and ``rom`` the range of motion of ``Hmi_Rom*``; ``force_plausibility``
#: the stop of a passive crawl whose handle force does not fit the entered chain (REQ-SAFE-013).
FEATURES: tuple[str, ...] = (
    "passive_sync",
    "passive_alternating",
    "lateral_bend",
    "active",
    "rom",
    "patient_setup",
    "force_plausibility",
)


class FirmwareError(BenchError):
    """A firmware spec is unknown or malformed, or the firmware cannot be made."""


class FirmwareDied(BenchError):
    """The firmware under test crashed, hung or exited during a run.

    ``reason`` is what a user reads: the signal, a sanitizer's first line, or "step did not
    return within N s of wall time".
    """

    def __init__(self, reason: str) -> None:
        self.reason = reason
        super().__init__(reason)


@runtime_checkable
class Firmware(Protocol):
    """A controller firmware the bench runs (see the module docstring)."""

    #: the spec it was made from (``reference``, ``sil:build/libfw.so``, ...)
    spec: str
    #: its control period; a lockstep firmware is stepped when bench time is a multiple of it
    period_s: float
    #: what it implements, from :data:`FEATURES`
    features: frozenset[str]
    #: True: stepped by the rig on the bench clock; False: runs on its own (external)
    lockstep: bool

    def step(self) -> None:
        """One control step at the bench clock's current time; raises FirmwareDied."""

    def died(self) -> str | None:
        """Why the firmware can no longer run (crash, hang, exit), or None while it runs."""

    def close(self) -> None:
        """Release its process, library and bus connection (idempotent)."""


@dataclass
class FirmwareContext:
    """What a firmware factory is given: the run's bus, clock, protocol and machine."""

    bus_spec: str
    clock: BenchClock
    binding: Binding
    device: Device
    #: opens a bus connection for the spec (the rig's own ``open_bus``); set by the rig
    bus_opener: Callable[[str], can.BusABC] | None = None
    #: where the firmware may keep its own output, as a path without suffix next to the run's
    #: CAN log (e.g. ``reports/passive_sync``: write ``reports/passive_sync.firmware.txt``);
    #: None when the run writes no files
    log_stem: Path | None = None

    def open_bus(self) -> can.BusABC:
        """A new connection to the run's bus (closed by the firmware's ``close``)."""
        if self.bus_opener is not None:
            return self.bus_opener(self.bus_spec)
        from bench.canbus.bus import open_bus

        return open_bus(self.bus_spec)

    def open_port(self, name: str = "firmware") -> CanPort:
        """A :class:`CanPort` (codec with counters and CRCs) on a new connection to the bus."""
        from bench.canbus.port import CanPort

        return CanPort(self.open_bus(), self.binding.codec, self.clock, name=name)


FirmwareFactory = Callable[[FirmwareContext], Firmware]


def run_on_wall_clock(
    fw: Firmware,
    clock: BenchClock,
    duration_s: float | None = None,
    on_late: Callable[[float, float], None] | None = None,
) -> int:
    """Step a lockstep firmware once per period on the wall clock (``bench firmware``).

    Bench time follows the schedule (period multiples, as a lockstep step expects); a step
    late by less than a period runs at once and the schedule does not drift. After a longer
    stall (the host or the bus blocked) the missed cycles are skipped, as a real controller's
    timer would: replaying them back to back would flood the bus with setpoints at several
    times their cycle. ``on_late(t_s, late_s)`` is called for a step that starts more than
    half a period after its time (the host did not run this process in time: its frames go out
    that late). Returns the number of steps; raises FirmwareDied when the firmware dies,
    KeyboardInterrupt on Ctrl-C.
    """
    import time

    from bench.canbus.clock import to_ns

    period_ns = max(1, to_ns(fw.period_s))
    base_ns = -(-clock.now_ns // period_ns) * period_ns  # the next multiple of the period
    start = time.monotonic()
    i = steps = 0
    while duration_s is None or i * fw.period_s < duration_s:
        clock.advance_to((base_ns + i * period_ns) / 1e9)
        fw.step()
        steps += 1
        i += 1
        lag = start + i * fw.period_s - time.monotonic()
        if lag > 0:
            time.sleep(lag)
            lag = start + i * fw.period_s - time.monotonic()  # a sleep may end late too
        if on_late is not None and -lag > fw.period_s / 2:
            on_late((base_ns + i * period_ns) / 1e9, -lag)
        if -lag >= fw.period_s:  # a stall: go on from the cycle that is due now
            i += int(-lag / fw.period_s)
    return steps
