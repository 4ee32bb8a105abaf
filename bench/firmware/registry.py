"""Firmware specs: one string picks what runs as the controller, as a bus spec picks the bus.

=====================================  ========================================================
``reference``                          the bench's reference controller (the default)
``faulty:KIND``                        the reference with one deliberate bug (proves the checks)
``python:package.module:factory``      a Python firmware model of your own: ``factory(ctx)``
``sil:PATH``                           a C firmware built as a shared library (``bench_fw.h``)
``external``                           any process on the bus, on the wall clock
=====================================  ========================================================

The CLI, the scenario schema and the pytest plugin all read this registry. A kind's module is
imported only when a firmware of that kind is made, so a missing optional piece (cffi for
``sil:``) only matters to the spec that needs it.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

from bench.firmware.api import Firmware, FirmwareContext, FirmwareError


@dataclass(frozen=True)
class Kind:
    """One kind of firmware spec."""

    name: str
    form: str  # how the spec is written
    help: str
    factory: str  # "module:function" taking (argument, ctx)
    needs_argument: bool
    lockstep: bool


KINDS: dict[str, Kind] = {
    k.name: k
    for k in (
        Kind("reference", "reference", "the bench's reference controller",
             "bench.firmware.python_fw:make_reference", False, True),
        Kind("faulty", "faulty:KIND", "the reference controller with one deliberate bug",
             "bench.firmware.python_fw:make_faulty", True, True),
        Kind("python", "python:package.module:factory",
             "a Python firmware model: factory(ctx) returns a bench.firmware.Firmware",
             "bench.firmware.python_fw:make_python", True, True),
        Kind("sil", "sil:PATH", "a C firmware built as a shared library with bench_fw.h",
             "bench.firmware.sil:make_sil", True, True),
        Kind("external", "external", "any firmware process on the bus, on the wall clock",
             "bench.firmware.external:make_external", False, False),
    )
}  # fmt: skip
DEFAULT = "reference"


def parse_spec(spec: str) -> tuple[Kind, str]:
    """``"sil:build/libfw.so"`` -> (the sil kind, "build/libfw.so"); FirmwareError if bad."""
    problem = spec_problem(spec)
    if problem:
        raise FirmwareError(problem)
    name, _, arg = str(spec).strip().partition(":")
    return KINDS[name], arg


def spec_problem(spec: object) -> str | None:
    """What is wrong with a firmware spec, or None (no import, no file access)."""
    if not isinstance(spec, str) or not spec.strip():
        return f"firmware spec {spec!r} is empty (forms: {forms()})"
    name, sep, arg = spec.strip().partition(":")
    kind = KINDS.get(name)
    if kind is None:
        import difflib

        hint = difflib.get_close_matches(name, list(KINDS), n=1, cutoff=0.6)
        sugg = f"; did you mean '{hint[0]}'?" if hint else ""
        return f"unknown firmware '{spec}'{sugg} (forms: {forms()})"
    if kind.needs_argument and not arg.strip():
        return f"firmware '{spec}': write it as {kind.form}"
    if not kind.needs_argument and sep:
        return f"firmware '{spec}': '{name}' takes no argument"
    if name == "faulty":
        from bench.controller.faulty import FAULTS

        if arg not in FAULTS:
            return f"unknown faulty firmware '{arg}' (kinds: {', '.join(sorted(FAULTS))})"
    if name == "python" and arg.count(":") != 1:
        return f"firmware '{spec}': write it as {kind.form}"
    return None


def forms() -> str:
    return ", ".join(k.form for k in KINDS.values())


def firmware_names() -> list[str]:
    """Every spec that needs no argument, the faulty kinds, and the forms of the others."""
    from bench.controller.faulty import FAULTS

    out = ["reference", "external", *(f"faulty:{n}" for n in sorted(FAULTS))]
    return out + [k.form for k in KINDS.values() if k.name in ("python", "sil")]


def is_lockstep(spec: str) -> bool:
    """Whether the rig steps a firmware of this spec on the bench clock."""
    return parse_spec(spec)[0].lockstep


def make_firmware(spec: str, ctx: FirmwareContext) -> Firmware:
    """The firmware ``spec`` names, on the run's bus (see the module docstring)."""
    kind, arg = parse_spec(spec)
    module, _, attr = kind.factory.partition(":")
    factory = getattr(importlib.import_module(module), attr)
    fw: Firmware = factory(arg, ctx)
    return fw
