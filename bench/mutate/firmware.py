"""A mutant of the reference controller as a firmware: ``python:bench.mutate.firmware:make_mutant``.

The worker of ``bench mutate`` activates one :class:`~bench.mutate.package.MutantPackage` per
process (:func:`activate`); the factory wraps that package's ``ReferenceController`` in a
firmware whose ``step`` turns anything the controller raises into
:class:`~bench.firmware.FirmwareDied`, so the scenario fails on a ``firmware`` check that names
the exception and the mutant's line.

Outside ``bench mutate`` a mutant can be run by hand::

    export BENCH_MUTANT=monitor.py:monitor:cmp:d2f2e0
    bench run scenarios/estop_during_motion.yaml \\
        --firmware python:bench.mutate.firmware:make_mutant

(``BENCH_MUTANT=0`` runs the unmutated reference loaded the same way.)
"""

from __future__ import annotations

import os
import traceback

from bench.firmware.api import FEATURES, FirmwareContext, FirmwareDied, FirmwareError
from bench.firmware.python_fw import ControllerFirmware
from bench.mutate.package import MutantPackage

SPEC = "python:bench.mutate.firmware:make_mutant"
ENV = "BENCH_MUTANT"
CONTROLLER_CLASS = "ReferenceController"

_active: MutantPackage | None = None


def activate(pkg: MutantPackage | None) -> None:
    """Make ``pkg`` the mutant that :func:`make_mutant` runs in this process."""
    global _active
    _active = pkg


def active() -> MutantPackage:
    """The active mutant package, else the one ``$BENCH_MUTANT`` names."""
    if _active is not None:
        return _active
    wanted = os.environ.get(ENV, "").strip()
    if not wanted:
        raise FirmwareError(
            f"firmware '{SPEC}': no active mutant in this process "
            f"(bench mutate sets one; by hand, set {ENV}=ID or {ENV}=0)"
        )
    if wanted == "0":
        pkg = MutantPackage(0)
    else:
        from bench.mutate.discover import find_python_mutant

        mutant = find_python_mutant(wanted)
        if mutant is None:
            raise FirmwareError(f"firmware '{SPEC}': {ENV}={wanted}: no such mutant")
        pkg = MutantPackage(mutant.index, mutant)
    activate(pkg)
    return pkg


class MutantFirmware(ControllerFirmware):
    """A controller firmware whose exceptions end the run as a firmware death."""

    def __init__(self, pkg: MutantPackage, controller: object, port: object) -> None:
        super().__init__(f"mutant:{pkg.index}", controller, frozenset(FEATURES), port)
        self.pkg = pkg

    def step(self) -> None:
        try:
            self.controller.step()
        except FirmwareDied:
            raise
        except Exception as exc:
            raise FirmwareDied(f"the controller raised {_describe(exc, self.pkg)}") from exc


def _describe(exc: BaseException, pkg: MutantPackage) -> str:
    """``ZeroDivisionError: float division by zero at reference.py:512``."""
    where = ""
    marker = f"<{pkg.name}>/"
    for frame in reversed(traceback.extract_tb(exc.__traceback__)):
        if frame.filename.startswith(marker):
            where = f" at {frame.filename[len(marker) :]}:{frame.lineno}"
            break
    text = str(exc).splitlines()[0] if str(exc) else ""
    return f"{type(exc).__name__}: {text}{where}" if text else f"{type(exc).__name__}{where}"


def make_mutant(ctx: FirmwareContext) -> MutantFirmware:
    """The firmware factory of the ``python:`` kind (see the module docstring)."""
    pkg = active()
    try:
        cls = pkg.find(CONTROLLER_CLASS)
    except Exception as exc:
        raise FirmwareDied(f"the mutant does not load: {_describe(exc, pkg)}") from exc
    port = ctx.open_port()
    try:
        ctrl = cls(port, ctx.device)
    except Exception as exc:
        port.close()
        raise FirmwareDied(f"the controller raised {_describe(exc, pkg)}") from exc
    return MutantFirmware(pkg, ctrl, port)
