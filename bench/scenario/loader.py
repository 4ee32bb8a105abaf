"""Load scenario files into typed :class:`~bench.scenario.model.Scenario` objects.

Phases, each with its own error class (see :mod:`bench.scenario.errors`):

1. ``yaml``: parse, keeping the line of every key (duplicate keys are rejected);
2. ``schema``: ``params``/``parametrize`` against the schema, then every ``${name}`` defined
   (``params`` phase), then each expanded combination against the whole schema;
3. ``semantic``: the device and patient exist and load, ranges lie inside the device's, one event
   per ``inject``, a reaction check has its trigger, ...

Every error names ``file:line``, the key and, for a misspelt key or name, the nearest valid one.
Degrees, millimetres and milliseconds become radians, metres and seconds here, in :func:`si`.
"""

from __future__ import annotations

import difflib
import logging
import math
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from types import MappingProxyType
from typing import Any

from bench.controller.states import Command, FaultCode, Mode, Reject, State
from bench.device import assets_dir, load_device, patient_files
from bench.device.model import Device, Range
from bench.errors import DeviceError, ScenarioError
from bench.firmware import spec_problem as firmware_spec_problem
from bench.plant.api import ALL_AXES
from bench.scenario.errors import (
    ScenarioSchemaError,
    ScenarioSemanticError,
    ScenarioYamlError,
)
from bench.scenario.model import (
    DEFAULT_BUS,
    DEFAULT_TIMEOUT_S,
    AxisTarget,
    BusFault,
    BusFaultStep,
    Check,
    DriveFaultStep,
    EffortStep,
    EstopStep,
    ExpectStep,
    HeartbeatLossStep,
    HmiStep,
    RangeOfMotion,
    Scenario,
    SetupStep,
    Step,
    Until,
    WaitStep,
)
from bench.scenario.params import Variant, check_references, expand, source_of
from bench.yamlio import Document, KeyPath, dotted, load_schema, load_yaml, validate

log = logging.getLogger(__name__)

SCHEMA = "scenario.schema.json"
SUFFIXES = (".yaml", ".yml")
DEFAULT_PATIENT = "default"
NAME_RE = re.compile(r"^[A-Za-z0-9_.-]+$")
CYCLES_RE = re.compile(r"^cycles\s*>=\s*(\d+)$")
EVENTS = ("estop", "heartbeat_loss", "bus_fault", "drive_fault")
# which step triggers the event a reaction check times
TRIGGERS: dict[str, tuple[type[Step], ...]] = {
    "estop": (EstopStep,),
    "heartbeat_loss": (HeartbeatLossStep,),
    "force_cap": (EffortStep,),
    "drive_fault": (DriveFaultStep,),
    "bus_fault": (BusFaultStep,),
}
_UNIT = {"_deg": ("_rad", math.pi / 180.0), "_mm": ("_m", 1e-3), "_ms": ("_s", 1e-3)}


def si(data: Mapping[str, Any]) -> dict[str, Any]:
    """Edge units to SI: key ``x_deg`` -> ``x_rad``, ``x_mm`` -> ``x_m``, ``x_ms`` -> ``x_s``.

    Numbers, lists and ``{joint: [min, max]}`` tables under such a key are scaled whole.
    """
    out: dict[str, Any] = {}
    for key, value in data.items():
        for suffix, (new, scale) in _UNIT.items():
            if key.endswith(suffix):
                out[key[: -len(suffix)] + new] = _scaled(value, scale)
                break
        else:
            out[key] = value
    return out


def _scaled(value: Any, scale: float) -> Any:
    if isinstance(value, bool):
        return value
    if isinstance(value, int | float):
        return float(value) * scale
    if isinstance(value, list):
        return [_scaled(v, scale) for v in value]
    if isinstance(value, dict):
        return {k: _scaled(v, scale) for k, v in value.items()}
    return value


# -- finding files ------------------------------------------------------------------------------


def find_scenarios(paths: Iterable[str | Path]) -> tuple[list[Path], list[ScenarioError]]:
    """Scenario files named by ``paths`` (files, or directories searched recursively)."""
    files: list[Path] = []
    errors: list[ScenarioError] = []
    for raw in paths:
        p = Path(raw)
        if p.is_dir():
            found = sorted(
                f
                for f in p.rglob("*")
                if f.suffix in SUFFIXES
                and f.is_file()
                and not any(part.startswith(".") for part in f.relative_to(p).parts)
            )
            if not found:
                errors.append(ScenarioError("no scenario files (*.yaml) in this directory", str(p)))
            files.extend(found)
        elif p.is_file():
            files.append(p)
        else:
            errors.append(ScenarioError("no such file or directory", str(p)))
    return files, errors


@dataclass
class Validation:
    """What :func:`validate_paths` found: the valid scenarios and one error per bad file."""

    files: list[Path] = field(default_factory=list)
    scenarios: list[Scenario] = field(default_factory=list)
    errors: list[ScenarioError] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.errors


def validate_paths(
    paths: Iterable[str | Path], overrides: Mapping[str, Any] | None = None
) -> Validation:
    """Load every scenario under ``paths``; ids must be unique across them."""
    files, errors = find_scenarios(paths)
    result = Validation(files=files, errors=errors)
    seen: dict[str, Scenario] = {}
    for f in files:
        try:
            variants = load_scenario(f, overrides)
        except ScenarioError as exc:
            result.errors.append(exc)
            continue
        clash = next((s for s in variants if s.full_id in seen), None)
        if clash is not None:
            first = seen[clash.full_id]
            result.errors.append(
                ScenarioSemanticError(
                    f"scenario id '{clash.full_id}' is already used by {first.path}:{first.line}",
                    str(f),
                    clash.line,
                    "name",
                )
            )
            continue
        for s in variants:
            seen[s.full_id] = s
        result.scenarios.extend(variants)
    return result


# -- loading one file ---------------------------------------------------------------------------


def load_scenario(path: str | Path, overrides: Mapping[str, Any] | None = None) -> list[Scenario]:
    """Every scenario of one file: one per combination of its ``parametrize`` lists.

    ``overrides`` replace ``params`` values or pin ``parametrize`` axes (command-line ``-p``).
    """
    try:
        doc = load_yaml(path, ScenarioYamlError)
    except ScenarioYamlError as exc:
        raise _yaml_hint(exc) from None
    if doc.data is None:
        raise ScenarioSchemaError("empty scenario file", doc.path, 1)
    validate(doc, {"$ref": "urn:crawl-bench:scenario#/$defs/parameters"}, ScenarioSchemaError)
    check_references(doc)
    schema = load_schema(SCHEMA)
    out: list[Scenario] = []
    for variant in expand(doc, overrides):
        vdoc = Document(doc.path, variant.data, doc.lines)
        try:
            validate(vdoc, schema, ScenarioSchemaError)
            out.append(_Builder(vdoc, variant).build())
        except ScenarioError as exc:
            raise _from_source(doc, variant, exc) from None
    log.debug("loaded %s: %d scenario(s)", doc.path, len(out))
    return out


def _yaml_hint(exc: ScenarioYamlError) -> ScenarioYamlError:
    """An unquoted ``${name}`` inside ``{ }`` or ``[ ]`` breaks the YAML: say so."""
    if exc.path is None or exc.line is None:
        return exc
    try:
        text = Path(exc.path).read_text(encoding="utf-8").splitlines()[exc.line - 1]
    except (OSError, IndexError, UnicodeDecodeError):
        return exc
    unquoted = re.search(r"(?<![\"'])\$\{", text)
    if unquoted and re.search(r"[{\[]", text[: unquoted.start()]):
        hint = ' (inside { } or [ ], quote a parameter: "${name}")'
        return ScenarioYamlError(exc.detail + hint, exc.path, exc.line, exc.key)
    return exc


def _from_source(doc: Document, variant: Variant, exc: ScenarioError) -> ScenarioError:
    """Point an error in a substituted value at the line that defined the value."""
    origin = source_of(variant, exc.key)
    if origin is None:
        return exc
    used = f"used at {exc.key}, line {exc.line}" if exc.line else f"used at {exc.key}"
    return type(exc)(
        f"{exc.detail} ({used})", path=doc.path, line=doc.line(origin), key=dotted(origin)
    )


class _Builder:
    """Semantic checks and the typed objects, for one expanded, schema-valid variant."""

    def __init__(self, doc: Document, variant: Variant) -> None:
        self.doc = doc
        self.variant = variant
        self.data: dict[str, Any] = doc.data
        self.base = Path(doc.path).parent

    def err(self, msg: str, *kp: str | int) -> ScenarioSemanticError:
        e = self.doc.error(msg, kp, ScenarioSemanticError)
        assert isinstance(e, ScenarioSemanticError)
        return e

    def build(self) -> Scenario:
        d = self.data
        name = str(d["name"])
        if not NAME_RE.match(name):
            raise self.err(f"name '{name}' may use only letters, digits, '_', '-' and '.'", "name")
        device_path, patient, device = self._device()
        bus = str(d.get("bus", DEFAULT_BUS))
        problem = bus_spec_problem(bus)
        if problem:
            raise self.err(problem, "bus")
        firmware = str(d.get("firmware", "reference"))
        problem = firmware_spec_problem(firmware)
        if problem:
            raise self.err(problem, "firmware")
        timeout_s = float(d.get("timeout_s", DEFAULT_TIMEOUT_S))
        steps = tuple(self._step(i, item, device) for i, item in enumerate(d["steps"]))
        checks = self._checks(d.get("checks") or [], device)
        self._whole(steps, checks, timeout_s)
        return Scenario(
            name=name,
            description=str(d["description"]).strip(),
            path=Path(self.doc.path),
            line=self.doc.line(("name",)),
            id=self.variant.id,
            values=MappingProxyType(dict(self.variant.values)),
            device_path=device_path,
            patient=patient,
            device=device,
            firmware=firmware,
            clock=str(d.get("clock", "virtual")),
            bus=bus,
            seed=int(d.get("seed", 0)),
            timeout_s=timeout_s,
            steps=steps,
            checks=checks,
        )

    # -- device and patient ---------------------------------------------------------------
    def _device(self) -> tuple[Path | None, str | None, Device]:
        device_path: Path | None = None
        if "device" in self.data:
            device_path = self._relative(str(self.data["device"]))
            if not device_path.is_file():
                raise self.err(f"device file not found: {device_path}", "device")
        patient: str | None = None
        raw = self.data.get("patient")
        if raw is not None and str(raw) != DEFAULT_PATIENT:
            patient = self._patient(str(raw))
        try:
            device = load_device(device_path, patient)
        except DeviceError as exc:
            key = "patient" if patient and exc.path == patient else "device"
            raise self.err(f"cannot load the {key}: {exc}", key) from None
        return device_path, patient, device

    def _patient(self, raw: str) -> str:
        shipped = patient_files()
        if raw in shipped:
            return raw
        if "/" in raw or raw.endswith(SUFFIXES):
            p = self._relative(raw)
            if not p.is_file():
                raise self.err(f"patient file not found: {p}", "patient")
            return str(p)
        names = [*shipped, DEFAULT_PATIENT]
        hint = difflib.get_close_matches(raw, names, n=1, cutoff=0.6)
        sugg = f"; did you mean '{hint[0]}'?" if hint else ""
        raise self.err(
            f"unknown patient '{raw}'{sugg} (shipped patients: {', '.join(names)}; "
            "or a patient file path)",
            "patient",
        )

    def _relative(self, raw: str) -> Path:
        p = Path(raw)
        return p if p.is_absolute() else self.base / p

    # -- steps ----------------------------------------------------------------------------
    def _step(self, i: int, item: dict[str, Any], device: Device) -> Step:
        ((kind, body),) = item.items()
        kp: KeyPath = ("steps", i, kind)
        line = self.doc.line(("steps", i))
        body = dict(body)
        if kind == "setup":
            return self._setup(i, line, body, kp, device)
        if kind == "hmi":
            return self._hmi(i, line, body, kp, device)
        if kind == "wait":
            return self._wait(i, line, body, kp)
        if kind == "effort":
            fx, fz = body["force_N"]
            return EffortStep(
                i,
                line,
                side=body["side"],
                force_N=(float(fx), float(fz)),
                for_s=float(body["for_s"]),
                ramp_s=float(body.get("ramp_s", 0.0)),
            )
        if kind == "inject":
            return self._inject(i, line, body, kp)
        if kind == "expect":
            b = si(body)
            return ExpectStep(
                i,
                line,
                state=_enum(State, b.get("state")),
                fault=_enum(FaultCode, b.get("fault")),
                mode=_enum(Mode, b.get("mode")),
                reject=_enum(Reject, b.get("reject")),
                position=self._axis_target(body, kp, device),
                within_s=float(b.get("within_s", 0.0)),
            )
        raise self.err(f"unknown step kind '{kind}'", *kp)  # the schema rejects it first

    def _setup(
        self, i: int, line: int | None, body: dict[str, Any], kp: KeyPath, device: Device
    ) -> SetupStep:
        m = device.machine
        ranges = {
            "support_height_m": m.abdominal_support.height_m,
            "support_fore_aft_m": m.abdominal_support.fore_aft_m,
            "bed_lift_m": m.bed.lift_m,
        }
        for key, value in body.items():
            r = ranges[key]
            if not r.contains(float(value)):
                msg = f"{value} outside the device's range [{r.min:g}, {r.max:g}] m"
                raise self.err(msg, *kp, key)
        return SetupStep(i, line, **{k: float(v) for k, v in body.items()})

    def _hmi(
        self, i: int, line: int | None, body: dict[str, Any], kp: KeyPath, device: Device
    ) -> HmiStep:
        command = Command[str(body["command"]).upper()]
        mode = _enum(Mode, body.get("mode"))
        session = ("mode", "speed", "repetitions", "rom_deg", "bend_deg", "hold_s", "resistance")
        if command is not Command.START:
            for key in session:
                if key in body:
                    raise self.err(f"'{key}' only goes with command 'start'", *kp, key)
        only = {
            "bend_deg": Mode.LATERAL_BEND,
            "hold_s": Mode.LATERAL_BEND,
            "resistance": Mode.ACTIVE,
        }
        for key, needed in only.items():
            if key in body and mode is not needed:
                have = mode.name.lower() if mode is not None else "none"
                raise self.err(
                    f"'{key}' only goes with mode '{needed.name.lower()}' (mode is {have})",
                    *kp,
                    key,
                )
        rom = None
        if "rom_deg" in body:
            rom = self._rom(body["rom_deg"], (*kp, "rom_deg"), device)
        b = si(body)
        bend = b.get("bend_rad")
        if bend is not None:
            r = device.machine.tail.bend_rad
            if not r.contains(bend):
                raise self.err(
                    f"{body['bend_deg']} deg outside the tail's bend range "
                    f"[{math.degrees(r.min):g}, {math.degrees(r.max):g}] deg",
                    *kp,
                    "bend_deg",
                )
        return HmiStep(
            i,
            line,
            command=command,
            mode=mode,
            speed=_opt_float(b.get("speed")),
            repetitions=b.get("repetitions"),
            rom=rom,
            bend_rad=bend,
            hold_s=_opt_float(b.get("hold_s")),
            resistance=_opt_float(b.get("resistance")),
        )

    def _rom(self, table: dict[str, list[float]], kp: KeyPath, device: Device) -> RangeOfMotion:
        machine = device.kinematics.joint_ranges_rad
        out: dict[str, Range] = {}
        for joint, (lo, hi) in table.items():
            if lo >= hi:
                raise self.err(f"range min {lo} >= max {hi}", *kp, joint)
            limit: Range = getattr(machine, joint)
            r = Range(math.radians(lo), math.radians(hi))
            if not (limit.contains(r.min, 1e-9) and limit.contains(r.max, 1e-9)):
                raise self.err(
                    f"[{lo:g}, {hi:g}] deg outside the machine's {joint} range "
                    f"[{math.degrees(limit.min):g}, {math.degrees(limit.max):g}] deg",
                    *kp,
                    joint,
                )
            out[joint] = r
        return RangeOfMotion(**out)

    def _axis_target(self, body: dict[str, Any], kp: KeyPath, device: Device) -> AxisTarget | None:
        keys = ("axis", "position_mm", "tol_mm", "position_deg", "tol_deg")
        given = [k for k in keys if k in body]
        if not given:
            return None
        if "axis" not in body:
            raise self.err(f"'{given[0]}' needs the axis it is about", *kp, given[0])
        axis = str(body["axis"])
        if axis not in ALL_AXES:
            raise self.err(f"unknown axis '{axis}'", *kp, "axis")
        rotary = axis in ROTARY_AXES
        unit, other = ("deg", "mm") if rotary else ("mm", "deg")
        for k in (f"position_{other}", f"tol_{other}"):
            if k in body:
                kind = "rotary" if rotary else "linear"
                raise self.err(f"{axis} is a {kind} axis: give position_{unit}, tol_{unit}", *kp, k)
        for k in (f"position_{unit}", f"tol_{unit}"):
            if k not in body:
                raise self.err(f"an axis expectation needs position_{unit} and tol_{unit}", *kp)
        scale = math.pi / 180.0 if rotary else 1e-3
        position = float(body[f"position_{unit}"]) * scale
        r = axis_range(device, axis)
        if not r.contains(position, 1e-12):
            lo, hi = r.min / scale, r.max / scale
            raise self.err(
                f"{body[f'position_{unit}']} {unit} outside the {axis} range [{lo:g}, {hi:g}] "
                f"{unit}",
                *kp,
                f"position_{unit}",
            )
        return AxisTarget(axis, position, float(body[f"tol_{unit}"]) * scale)

    def _wait(self, i: int, line: int | None, body: dict[str, Any], kp: KeyPath) -> WaitStep:
        if ("for_s" in body) == ("until" in body):
            raise self.err("give either for_s or until (with an optional timeout_s)", *kp)
        if "timeout_s" in body and "until" not in body:
            raise self.err("timeout_s only goes with until", *kp, "timeout_s")
        if "for_s" in body:
            return WaitStep(i, line, for_s=float(body["for_s"]))
        until = self._until(str(body["until"]), (*kp, "until"))
        timeout = body.get("timeout_s")
        return WaitStep(i, line, until=until, timeout_s=_opt_float(timeout))

    def _until(self, text: str, kp: KeyPath) -> Until:
        t = text.strip()
        m = CYCLES_RE.match(t)
        if m:
            n = int(m.group(1))
            if n < 1:
                raise self.err("cycles >= N needs N >= 1", *kp)
            return Until(cycles=n)
        states = [s.name.lower() for s in State]
        if t in states:
            return Until(state=State[t.upper()])
        hint = difflib.get_close_matches(t, [*states, "cycles >= 1"], n=1, cutoff=0.6)
        sugg = f"; did you mean '{hint[0]}'?" if hint else ""
        raise self.err(
            f"unknown condition '{t}'{sugg} (a state: {', '.join(states)}; or 'cycles >= N')", *kp
        )

    def _inject(self, i: int, line: int | None, body: dict[str, Any], kp: KeyPath) -> Step:
        events = [k for k in body if k in EVENTS]
        if len(events) != 1:
            got = ", ".join(events) if events else "none"
            raise self.err(
                f"an inject step injects exactly one event ({', '.join(EVENTS)}); got {got}", *kp
            )
        event = events[0]
        if "for_s" in body and event != "heartbeat_loss":
            raise self.err(
                "for_s here only goes with heartbeat_loss (a bus_fault has its own for_s)",
                *kp,
                "for_s",
            )
        if event == "estop":
            return EstopStep(i, line, action=str(body["estop"]))
        if event == "heartbeat_loss":
            node = self._node(str(body["heartbeat_loss"]), (*kp, "heartbeat_loss"))
            return HeartbeatLossStep(i, line, node=node, for_s=_opt_float(body.get("for_s")))
        if event == "drive_fault":
            axis = str(body["drive_fault"])
            if axis not in ALL_AXES:  # the schema's enum says the same; this is the truth
                raise self.err(f"unknown axis '{axis}'", *kp, "drive_fault")
            return DriveFaultStep(i, line, axis=axis)
        return BusFaultStep(i, line, fault=self._bus_fault(body["bus_fault"], (*kp, "bus_fault")))

    def _node(self, raw: str, kp: KeyPath) -> str:
        names = dbc_names()
        if names is None:
            return "HMI" if raw.lower() == "hmi" else raw
        nodes = {n.lower(): n for n in names[0]}
        if raw.lower() in nodes:
            return nodes[raw.lower()]
        hint = difflib.get_close_matches(raw, list(nodes.values()), n=1, cutoff=0.6)
        sugg = f"; did you mean '{hint[0]}'?" if hint else ""
        raise self.err(f"unknown node '{raw}'{sugg} (DBC nodes: {', '.join(nodes.values())})", *kp)

    def _bus_fault(self, body: dict[str, Any], kp: KeyPath) -> BusFault:
        kind = str(body["kind"])
        only = {
            "delay_ms": ("delay",),
            "copies": ("duplicate",),
            "byte": ("corrupt",),
            "xor": ("corrupt", "bad_crc"),
        }
        for key, kinds in only.items():
            if key in body and kind not in kinds:
                raise self.err(f"'{key}' only goes with kind {' or '.join(kinds)}", *kp, key)
        if kind == "delay" and "delay_ms" not in body:
            raise self.err("a delay fault needs delay_ms", *kp)
        if kind == "silence" and "node" not in body and "message" not in body:
            raise self.err("a silence fault needs the node (or message) to silence", *kp)
        names = dbc_names()
        if names is not None:
            nodes, messages = names
            if "node" in body and body["node"] not in nodes:
                raise self.err(_unknown("node", body["node"], nodes), *kp, "node")
            if "message" in body and body["message"] not in messages:
                raise self.err(_unknown("message", body["message"], messages), *kp, "message")
        b = si(body)
        return BusFault(
            kind=kind,
            message=b.get("message"),
            node=b.get("node"),
            for_s=_opt_float(b.get("for_s")),
            delay_s=float(b.get("delay_s", 0.0)),
            direction=str(b.get("direction", "tx")),
            copies=int(b.get("copies", 1)),
            every=int(b.get("every", 1)),
            byte=b.get("byte"),
            xor=b.get("xor"),
        )

    # -- checks ---------------------------------------------------------------------------
    def _checks(self, items: list[dict[str, Any]], device: Device) -> tuple[Check, ...]:
        out: list[Check] = []
        names: dict[str, int] = {}
        for i, item in enumerate(items):
            ((kind, body),) = item.items()
            kp: KeyPath = ("checks", i, kind)
            body = dict(body or {})
            params = si(body)
            if kind in ("ik_consistency", "tracking", "fk"):
                params.setdefault("side", "both")
            if kind == "range_of_motion":
                params.setdefault("tol_rad", 0.0)
            if kind == "velocity_limit":
                params.setdefault("tol_pct", 0.0)
            if kind == "final_state":
                if "state" in params:
                    params["state"] = State[str(params["state"]).upper()]
                if "fault" in params:
                    params["fault"] = FaultCode[str(params["fault"]).upper()]
            if kind == "bend_angle":
                r = device.machine.tail.bend_rad
                if not r.contains(params["target_rad"]):
                    raise self.err(
                        f"{body['target_deg']} deg outside the tail's bend range "
                        f"[{math.degrees(r.min):g}, {math.degrees(r.max):g}] deg",
                        *kp,
                        "target_deg",
                    )
            if kind == "jtraj_case":
                self._jtraj_case(body, params, kp)
            base = kind
            if params.get("side", "both") != "both":
                base = f"{kind}.{params['side']}"
            if kind == "reaction":
                base = f"reaction.{params['event']}"
            names[base] = names.get(base, 0) + 1
            name = base if names[base] == 1 else f"{base}#{names[base]}"
            out.append(Check(kind, name, MappingProxyType(params), i, self.doc.line(("checks", i))))
        return tuple(out)

    def _jtraj_case(self, body: dict[str, Any], params: dict[str, Any], kp: KeyPath) -> None:
        n = len(body["qa_deg"])
        if len(body["qb_deg"]) != n:
            raise self.err(
                f"qb_deg has {len(body['qb_deg'])} joints, qa_deg has {n}", *kp, "qb_deg"
            )
        steps = body["duration_s"] / body["step_s"]
        if abs(steps - round(steps)) > 1e-9 or round(steps) < 1:
            raise self.err(
                f"duration_s {body['duration_s']} is not a whole number of step_s {body['step_s']}",
                *kp,
                "step_s",
            )
        params["samples"] = round(steps) + 1
        default = {3: [0, 1, 2], 6: [3, 4, 5]}
        arm = body.get("arm_joints", default.get(n))
        if arm is None:
            raise self.err(
                f"arm_joints is needed for {n} joints (which are shoulder, elbow, wrist)", *kp
            )
        if len(set(arm)) != 3 or max(arm) >= n:
            raise self.err(f"arm_joints {arm}: three distinct indices below {n}", *kp, "arm_joints")
        params["arm_joints"] = tuple(arm)
        params["qa_rad"] = tuple(params["qa_rad"])
        params["qb_rad"] = tuple(params["qb_rad"])

    # -- the scenario as a whole ----------------------------------------------------------
    def _whole(self, steps: tuple[Step, ...], checks: tuple[Check, ...], timeout_s: float) -> None:
        if not checks and not any(isinstance(s, ExpectStep) for s in steps):
            raise self.err("the scenario proves nothing: add checks or expect steps", "steps")
        for c in checks:
            if c.kind == "reaction":
                event = c.params["event"]
                if not any(isinstance(s, TRIGGERS[event]) for s in steps):
                    trigger = "an effort step" if event == "force_cap" else f"an inject {event}"
                    raise self.err(
                        f"a reaction to {event} needs {trigger} in the steps",
                        "checks",
                        c.index,
                        "reaction",
                        "event",
                    )
        for s in steps:
            if isinstance(s, WaitStep) and s.timeout_s is not None and s.timeout_s > timeout_s:
                raise self.err(
                    f"timeout_s {s.timeout_s:g} is longer than the scenario's timeout_s "
                    f"{timeout_s:g}",
                    "steps",
                    s.index,
                    "wait",
                    "timeout_s",
                )
        blocking = 0.0
        for s in steps:
            if isinstance(s, WaitStep) and s.for_s is not None:
                blocking += s.for_s
            elif isinstance(s, ExpectStep):
                blocking += s.within_s
        if blocking > timeout_s:
            raise self.err(
                f"the waits add up to {blocking:g} s, more than timeout_s {timeout_s:g}",
                "timeout_s" if "timeout_s" in self.data else "steps",
            )


ROTARY_AXES = ("left.handle_phi", "right.handle_phi", "tail.bend")


def axis_range(device: Device, axis: str) -> Range:
    """The travel of a plant axis from the device description (SI)."""
    m = device.machine
    _, _, name = axis.partition(".")
    ranges: dict[str, Range] = {
        "handle_x": m.handle.travel_x_m,
        "handle_z": m.handle.travel_z_m,
        "handle_phi": m.handle.phi_rad,
        "bend": m.tail.bend_rad,
        "bed_lift": m.bed.lift_m,
        "support_height": m.abdominal_support.height_m,
        "support_fore_aft": m.abdominal_support.fore_aft_m,
    }
    return ranges[name]


def _enum(cls: Any, value: Any) -> Any:
    return None if value is None else cls[str(value).upper()]


def _opt_float(value: Any) -> float | None:
    return None if value is None else float(value)


def _unknown(what: str, value: str, names: frozenset[str]) -> str:
    hint = difflib.get_close_matches(value, sorted(names), n=1, cutoff=0.6)
    sugg = f"; did you mean '{hint[0]}'?" if hint else ""
    return f"unknown {what} '{value}' in the DBC{sugg}"


def bus_spec_problem(spec: str) -> str | None:
    """What is wrong with a bus spec string, or None; the forms of ``bench.canbus.bus``."""
    text = spec.strip()
    iface, sep, rest = text.partition(":")
    if not re.fullmatch(r"[a-z][a-z0-9_]*", iface):
        return f"bus spec '{spec}': '{iface}' is not an interface (try virtual, socketcan:vcan0)"
    if iface == "virtual":
        if sep and not re.fullmatch(r"[^\s:@]+", rest):
            return f"bus spec '{spec}': expected virtual or virtual:NAME"
        return None
    if iface == "remote":
        if not re.fullmatch(r"wss?://[^\s/:]+:\d+(/\S*)?", rest):
            return f"bus spec '{spec}': expected remote:ws://HOST:PORT"
        return None
    if not sep or not rest:
        return f"bus spec '{spec}': '{iface}' needs a channel, e.g. {iface}:CHANNEL[@BITRATE]"
    channel, at, rate = rest.rpartition("@") if "@" in rest else (rest, "", "")
    if not channel or re.search(r"\s", channel):
        return f"bus spec '{spec}': bad channel '{channel}'"
    if at and not (rate.isdigit() and int(rate) > 0):
        return f"bus spec '{spec}': bitrate '{rate}' is not a positive integer"
    return None


@cache
def dbc_names() -> tuple[frozenset[str], frozenset[str]] | None:
    """(node names, message names) of the shipped DBC, or None where it cannot be read."""
    path = assets_dir() / "trainer.dbc"
    try:
        import cantools

        db = cantools.database.load_file(str(path))
        if not isinstance(db, cantools.database.can.Database):
            raise TypeError(f"not a CAN database: {type(db).__name__}")
    except Exception as exc:  # a missing or broken DBC only skips the name checks
        log.debug("no DBC names for scenario checks (%s): %s", path, exc)
        return None
    return (
        frozenset(n.name for n in db.nodes),
        frozenset(m.name for m in db.messages),
    )


__all__ = [
    "Validation",
    "axis_range",
    "bus_spec_problem",
    "dbc_names",
    "find_scenarios",
    "load_scenario",
    "si",
    "validate_paths",
]
