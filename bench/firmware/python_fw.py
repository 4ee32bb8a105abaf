"""Firmwares written in Python: the reference controller, its faulty variants, your own model.

Each runs in the bench's process on its own connection to the run's bus and is stepped on the
bench clock. The reference controller (:mod:`bench.controller`) implements every feature.
"""

from __future__ import annotations

import importlib
import math
from typing import Any

from bench.firmware.api import FEATURES, Firmware, FirmwareContext, FirmwareError


class ControllerFirmware:
    """A controller object with ``step()`` and ``cfg.period_s``, as a :class:`Firmware`.

    ``controller`` is the object itself (tests and the standalone command read its state).
    """

    lockstep = True

    def __init__(self, spec: str, controller: Any, features: frozenset[str], port: Any) -> None:
        self.spec = spec
        self.controller = controller
        self.features = features
        self.period_s = float(controller.cfg.period_s)
        self._port = port
        self._closed = False

    def step(self) -> None:
        self.controller.step()

    def died(self) -> str | None:
        return None

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        if self._port is not None:
            self._port.close()


def make_reference(arg: str, ctx: FirmwareContext) -> Firmware:
    from bench.controller.reference import ReferenceController

    port = ctx.open_port()
    try:
        ctrl = ReferenceController(port, ctx.device, binding=ctx.binding)
    except BaseException:
        port.close()
        raise
    return ControllerFirmware("reference", ctrl, frozenset(FEATURES), port)


def make_faulty(arg: str, ctx: FirmwareContext) -> Firmware:
    from bench.controller import faulty

    port = ctx.open_port()
    try:
        ctrl = faulty.make(arg, port, ctx.device)
    except BaseException:
        port.close()
        raise
    return ControllerFirmware(f"faulty:{arg}", ctrl, frozenset(FEATURES), port)


class _Adapted:
    """A user's object with at least ``step()`` and ``period_s``, completed to a Firmware."""

    lockstep = True

    def __init__(self, spec: str, obj: Any) -> None:
        self.spec = spec
        self.obj = obj
        period = getattr(obj, "period_s", None)
        if not isinstance(period, int | float) or not math.isfinite(period) or period <= 0:
            raise FirmwareError(f"firmware '{spec}': period_s must be a positive number of seconds")
        self.period_s = float(period)
        feats = getattr(obj, "features", FEATURES)
        unknown = sorted(set(feats) - set(FEATURES))
        if unknown:
            raise FirmwareError(
                f"firmware '{spec}': unknown features {', '.join(unknown)} "
                f"(known: {', '.join(FEATURES)})"
            )
        self.features = frozenset(feats)

    def step(self) -> None:
        self.obj.step()

    def died(self) -> str | None:
        f = getattr(self.obj, "died", None)
        return f() if callable(f) else None

    def close(self) -> None:
        f = getattr(self.obj, "close", None)
        if callable(f):
            f()


def make_python(arg: str, ctx: FirmwareContext) -> Firmware:
    """``python:package.module:factory``: ``factory(ctx)`` returns the firmware object."""
    module_name, _, attr = arg.partition(":")
    spec = f"python:{arg}"
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise FirmwareError(f"firmware '{spec}': cannot import {module_name}: {exc}") from None
    factory = getattr(module, attr, None)
    if not callable(factory):
        raise FirmwareError(f"firmware '{spec}': {module_name} has no callable '{attr}'")
    obj = factory(ctx)
    if not callable(getattr(obj, "step", None)):
        raise FirmwareError(f"firmware '{spec}': {attr}(ctx) returned {obj!r}, which has no step()")
    return _Adapted(spec, obj)
