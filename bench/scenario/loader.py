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
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from types import MappingProxyType
from typing import Any

from bench import limits
from bench.canbus.bus import spec_problem as bus_spec_problem
from bench.device import assets_dir, load_device, patient_files
from bench.device.model import Device
from bench.errors import DeviceError, ScenarioError
from bench.firmware import FEATURES
from bench.firmware import spec_problem as firmware_spec_problem
from bench.protocol import Command, Mode
from bench.scenario import oracles, steps
from bench.scenario.errors import (
    ScenarioSchemaError,
    ScenarioSemanticError,
    ScenarioYamlError,
)
from bench.scenario.model import (
    DEFAULT_BUS,
    DEFAULT_TIMEOUT_S,
    Check,
    Scenario,
    Step,
)
from bench.scenario.params import Variant, check_references, expand, source_of
from bench.scenario.parsing import non_finite, si
from bench.yamlio import Document, KeyPath, dotted, load_schema, load_yaml, validate

log = logging.getLogger(__name__)

SCHEMA = "scenario.schema.json"
SUFFIXES = (".yaml", ".yml")
DEFAULT_PATIENT = "default"
NAME_RE = re.compile(r"^[A-Za-z0-9_.-]+$")
# which step (kind, and inject event) triggers the event a reaction check times
TRIGGERS: dict[str, tuple[str, str]] = {
    "estop": ("inject", "estop"),
    "heartbeat_loss": ("inject", "heartbeat_loss"),
    "force_cap": ("effort", ""),
    "drive_fault": ("inject", "drive_fault"),
    "bus_fault": ("inject", "bus_fault"),
}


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
    paths: Iterable[str | Path],
    overrides: Mapping[str, Any] | None = None,
    *,
    max_sim_s: float | None = None,
) -> Validation:
    """Load every scenario under ``paths``; ids must be unique across them.

    ``max_sim_s``: the longest ``timeout_s`` allowed (default :data:`bench.limits.MAX_SIM_S`).
    """
    files, errors = find_scenarios(paths)
    result = Validation(files=files, errors=errors)
    seen: dict[str, Scenario] = {}
    for f in files:
        try:
            variants = load_scenario(f, overrides, max_sim_s=max_sim_s)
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


def load_scenario(
    path: str | Path,
    overrides: Mapping[str, Any] | None = None,
    *,
    max_sim_s: float | None = None,
) -> list[Scenario]:
    """Every scenario of one file: one per combination of its ``parametrize`` lists.

    ``overrides`` replace ``params`` values or pin ``parametrize`` axes (command-line ``-p``);
    ``max_sim_s`` bounds ``timeout_s`` (default :data:`bench.limits.MAX_SIM_S`).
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
            out.append(_Builder(vdoc, variant, max_sim_s).build())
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
    """Semantic checks and the typed objects, for one expanded, schema-valid variant.

    It is the :class:`bench.scenario.steps.ParseContext` the step and check kinds parse with.
    """

    def __init__(self, doc: Document, variant: Variant, max_sim_s: float | None = None) -> None:
        self.max_sim_s = limits.MAX_SIM_S if max_sim_s is None else max_sim_s
        self.doc = doc
        self.variant = variant
        self.data: dict[str, Any] = doc.data
        self.base = Path(doc.path).parent
        self.binding: Any = None

    def err(self, msg: str, *kp: str | int) -> ScenarioSemanticError:
        e = self.doc.error(msg, kp, ScenarioSemanticError)
        assert isinstance(e, ScenarioSemanticError)
        return e

    def build(self) -> Scenario:
        d = self.data
        bad = non_finite(d)
        if bad is not None:
            raise self.err("not a finite number (NaN and infinity mean nothing here)", *bad)
        name = str(d["name"])
        if not NAME_RE.match(name):
            raise self.err(f"name '{name}' may use only letters, digits, '_', '-' and '.'", "name")
        if not name.strip("."):
            raise self.err(f"name '{name}' is only dots: give it a letter or a digit", "name")
        if len(name) > limits.MAX_NAME_CHARS:
            raise self.err(
                f"name of {len(name)} characters is over the limit of {limits.MAX_NAME_CHARS}",
                "name",
            )
        device_path, patient, device = self._device()
        self.device = device
        self.binding_path, self.binding = self._binding()
        bus = str(d.get("bus", DEFAULT_BUS))
        problem = bus_spec_problem(bus)
        if problem:
            raise self.err(problem, "bus")
        firmware = str(d.get("firmware", "reference"))
        problem = firmware_spec_problem(firmware)
        if problem:
            raise self.err(problem, "firmware")
        timeout_s = float(d.get("timeout_s", DEFAULT_TIMEOUT_S))
        if timeout_s > self.max_sim_s:
            raise self.err(
                f"{timeout_s:g} s is over the limit of {self.max_sim_s:g} s of simulated time "
                "per scenario (bench run --max-sim-s S raises it)",
                "timeout_s",
            )
        built = tuple(self._step(i, item) for i, item in enumerate(d["steps"]))
        skip = tuple(str(x) for x in d.get("skip_conformance") or ())
        checks = self._checks(d.get("checks") or [], built, skip)
        self._whole(built, checks, timeout_s)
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
            steps=built,
            checks=checks,
            requires=self._requires(built),
            conformance_off=skip,
            binding_path=self.binding_path,
            entered=self._entered(device),
            patient_model=d.get("patient_model"),
        )

    # -- device, patient, protocol ----------------------------------------------------------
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

    def _entered(self, device: Device) -> tuple[float, float, float, float] | None:
        """The arm chain the therapist enters: errors (``_mm``) or values (``_m``) per link."""
        body = self.data.get("entered")
        if not body:
            return None
        arm = device.arm
        out = {"abdomen_to_shoulder": arm.l1, "upper_arm": arm.l2, "forearm": arm.l3,
               "wrist_to_grip": arm.l4}  # fmt: skip
        for key, value in body.items():
            link, _, unit = key.rpartition("_")
            if unit == "mm":
                out[link] += float(value) * 1e-3
            else:
                out[link] = float(value)
        binding = self.binding
        for link, v in out.items():
            role = f"hmi.patient.{link}"
            if binding is not None and binding.has(role):
                msg, sig = binding.where(role)
                spec = binding.codec.spec(msg).signals[sig]
                if not spec.minimum <= v <= spec.maximum:
                    key = next(k for k in body if k.startswith(link))
                    raise self.err(f"the entered {link} {v:.4f} m is outside what {msg}.{sig} "
                                   f"can carry [{spec.minimum:g}, {spec.maximum:g}] m",
                                   "entered", key)  # fmt: skip
        return (out["abdomen_to_shoulder"], out["upper_arm"], out["forearm"],
                out["wrist_to_grip"])  # fmt: skip

    def _binding(self) -> tuple[Path | None, Any]:
        from bench.canbus.binding import load_binding

        if "binding" not in self.data:
            try:
                return None, load_binding()
            except Exception as exc:  # a broken shipped binding only skips the name checks
                log.debug("no binding for the scenario checks: %s", exc)
                return None, None
        path = self._relative(str(self.data["binding"]))
        if not path.is_file():
            raise self.err(f"binding file not found: {path}", "binding")
        try:
            return path, load_binding(path)
        except Exception as exc:
            raise self.err(f"cannot load the binding: {exc}", "binding") from None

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

    # -- steps and checks -------------------------------------------------------------------
    def _step(self, i: int, item: dict[str, Any]) -> Step:
        ((name, body),) = item.items()
        kp: KeyPath = ("steps", i, name)
        kinds = steps.load_all()
        if name not in kinds:  # the schema rejects it first
            raise self.err(f"unknown step kind '{name}'", *kp)
        return kinds[name].parse(self, i, self.doc.line(("steps", i)), dict(body or {}), kp)

    def _checks(
        self, items: list[dict[str, Any]], built: tuple[Step, ...], skip: tuple[str, ...]
    ) -> tuple[Check, ...]:
        kinds = oracles.load_all()
        out: list[Check] = []
        names: dict[str, int] = {}
        for i, item in enumerate(items):
            ((kind_name, body),) = item.items()
            kp: KeyPath = ("checks", i, kind_name)
            kind = kinds.get(kind_name)
            if kind is None:  # the schema rejects it first
                raise self.err(f"unknown check kind '{kind_name}'", *kp)
            body = dict(body or {})
            params = si(body)
            kind.parse(self, body, params, kp)
            base = kind.name_of(params)
            names[base] = names.get(base, 0) + 1
            name = base if names[base] == 1 else f"{base}#{names[base]}"
            out.append(
                Check(
                    kind_name,
                    name,
                    MappingProxyType(params),
                    i,
                    self.doc.line(("checks", i)),
                    kind.requirements(params),
                )
            )
        unknown = [n for n in skip if n not in kinds or not kinds[n].implicit]
        if unknown:
            implicit = sorted(k for k, v in kinds.items() if v.implicit)
            raise self.err(
                f"'{unknown[0]}' is no conformance check (they are: {', '.join(implicit)})",
                "skip_conformance",
            )
        given = {c.kind for c in out}
        probe = _Steps(built)
        for k in kinds.values():
            if not k.implicit or k.name in skip or not k.applies(probe):
                continue
            if k.implicit_params is None:
                sets: list[dict[str, Any]] = [] if k.name in given else [{}]
            else:
                have = [dict(c.params) for c in out if c.kind == k.name]
                sets = [
                    p
                    for p in k.implicit_params(probe)
                    if not any(all(h.get(a) == b for a, b in p.items()) for h in have)
                ]
            for params in sets:
                k.parse(self, {}, params, ("checks",))
                line = self.doc.line(("checks",)) or self.doc.line(("name",))
                out.append(
                    Check(
                        k.name,
                        k.name_of(params),
                        MappingProxyType(params),
                        len(out),
                        line,
                        k.requirements(params),
                        implicit=True,
                    )
                )
        return tuple(out)

    def _requires(self, built: tuple[Step, ...]) -> tuple[str, ...]:
        from bench.scenario.steps.hmi import HmiStep

        declared = [str(x) for x in self.data.get("requires") or ()]
        for j, f in enumerate(declared):
            if f not in FEATURES:
                hint = difflib.get_close_matches(f, FEATURES, n=1, cutoff=0.6)
                sugg = f"; did you mean '{hint[0]}'?" if hint else ""
                raise self.err(
                    f"unknown feature '{f}'{sugg} (features: {', '.join(FEATURES)})", "requires", j
                )
        used = []
        for st in built:
            start = isinstance(st, HmiStep) and st.command is Command.START
            if start and st.mode is not None and st.mode is not Mode.NONE:  # type: ignore[attr-defined]
                used.append(st.mode.name.lower())  # type: ignore[attr-defined]
            if isinstance(st, HmiStep) and st.rom is not None:
                used.append("rom")
        return tuple(dict.fromkeys([*declared, *used]))

    # -- the scenario as a whole ----------------------------------------------------------
    def _whole(self, built: tuple[Step, ...], checks: tuple[Check, ...], timeout_s: float) -> None:
        from bench.scenario.steps.inject import InjectStep

        kinds = steps.load_all()
        if not any(not c.implicit for c in checks) and not any(s.kind == "expect" for s in built):
            raise self.err("the scenario proves nothing: add checks or expect steps", "steps")
        for c in checks:
            if c.kind == "reaction":
                event = c.params["event"]
                kind, inject = TRIGGERS[event]
                if not any(
                    s.kind == kind
                    and (not inject or (isinstance(s, InjectStep) and s.event == inject))
                    for s in built
                ):
                    trigger = "an effort step" if event == "force_cap" else f"an inject {event}"
                    raise self.err(
                        f"a reaction to {event} needs {trigger} in the steps",
                        "checks",
                        c.index,
                        "reaction",
                        "event",
                    )
        for s in built:
            t = getattr(s, "timeout_s", None)
            if s.kind == "wait" and t is not None and t > timeout_s:
                raise self.err(
                    f"timeout_s {t:g} is longer than the scenario's timeout_s {timeout_s:g}",
                    "steps",
                    s.index,
                    "wait",
                    "timeout_s",
                )
        blocking = sum(kinds[s.kind].blocks_s(s) for s in built)
        if blocking > timeout_s:
            raise self.err(
                f"the waits add up to {blocking:g} s, more than timeout_s {timeout_s:g}",
                "timeout_s" if "timeout_s" in self.data else "steps",
            )


class _Steps:
    """What an implicit check's ``applies`` looks at: the scenario's steps."""

    def __init__(self, built: tuple[Step, ...]) -> None:
        self.steps = built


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
    "bus_spec_problem",
    "dbc_names",
    "find_scenarios",
    "load_scenario",
    "validate_paths",
]
