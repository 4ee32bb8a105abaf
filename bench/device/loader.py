"""Load the device description and patient files into typed, immutable objects.

Structure is checked by the shipped JSON Schemas (missing and unknown keys, types, positive
lengths); the loader adds what a schema cannot say (a range's min <= max, defaults inside their
ranges). Every error names the file, the line and the key.
"""

from __future__ import annotations

import dataclasses
import math
import os
import types
import typing
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any, TypeVar, Union

from bench.device.model import Device, Patient, Range
from bench.errors import DeviceError
from bench.yamlio import Document, KeyPath, load_schema, load_yaml, validate

T = TypeVar("T")

DEFAULT_DEVICE = "device.yaml"


def assets_dir() -> Path:
    """The assets folder: the checkout's ``assets/`` or the copy installed as ``bench._assets``."""
    here = Path(__file__).resolve().parents[2] / "assets"
    if (here / DEFAULT_DEVICE).is_file():
        return here
    # bench._assets has no __init__.py: files() gives a MultiplexedPath, whose str() is not a
    # path; a file joined to it is a plain one
    return Path(str(resources.files("bench._assets").joinpath(DEFAULT_DEVICE))).parent


def patient_files() -> dict[str, Path]:
    """Shipped patient files by name (file stem)."""
    return {p.stem: p for p in sorted((assets_dir() / "patients").glob("*.yaml"))}


def load_device(path: str | Path | None = None, patient: str | Path | None = None) -> Device:
    """Load a device description, optionally with a patient file replacing its patient section.

    ``patient`` is a path or the name of a shipped patient file (see :func:`patient_files`).
    With no arguments: the reference machine and the paper's patient.
    """
    device_path = str(Path(path) if path is not None else assets_dir() / DEFAULT_DEVICE)
    patient_path = None if patient is None else str(_resolve_patient(patient))
    return _load_device(device_path, patient_path, _stamp(device_path), _stamp(patient_path))


def _stamp(path: str | None) -> tuple[str, int, int] | None:
    """What the cache keys a file by: its absolute path, change time and size (a file edited
    or another file of the same relative name is loaded again)."""
    if path is None:
        return None
    try:
        st = os.stat(path)
    except OSError:
        return (os.path.abspath(path), 0, -1)  # load_yaml reports the missing file
    return (os.path.abspath(path), st.st_mtime_ns, st.st_size)


@cache
def _load_device(
    path: str, patient_path: str | None, _stamp: Any = None, _patient_stamp: Any = None
) -> Device:
    doc = load_yaml(path, DeviceError)
    validate(doc, load_schema("device.schema.json"), DeviceError)
    pdoc: Document = doc
    pkp: KeyPath = ("patient",)
    if patient_path is not None:
        pdoc, pkp = load_patient_doc(patient_path), ()
    pdata = pdoc.data if patient_path is not None else doc.data["patient"]
    patient = _build(Patient, pdata, pdoc, pkp)
    fixed = {"patient": patient, "path": path, "patient_path": patient_path or path}
    dev = _build(Device, doc.data, doc, (), fixed)
    _check_consistency(dev, doc, pdoc, pkp)
    return dev


def load_patient(path: str | Path) -> Patient:
    """Load one patient file on its own."""
    p = str(_resolve_patient(path))
    doc = load_patient_doc(p)
    return _build(Patient, doc.data, doc, ())


def load_patient_doc(path: str) -> Document:
    doc = load_yaml(path, DeviceError)
    validate(doc, load_schema("patient.schema.json"), DeviceError)
    return doc


def _resolve_patient(patient: str | Path) -> Path:
    p = Path(patient)
    if p.suffix in (".yaml", ".yml") or p.exists():
        return p
    shipped = patient_files()
    if str(patient) in shipped:
        return shipped[str(patient)]
    names = ", ".join(shipped)
    import difflib

    hint = difflib.get_close_matches(str(patient), list(shipped), n=1, cutoff=0.6)
    sugg = f"; did you mean '{hint[0]}'?" if hint else ""
    raise DeviceError(f"no patient file '{patient}'{sugg} (shipped patients: {names})", path=str(p))


def _build(
    cls: type[T],
    data: dict[str, Any],
    doc: Document,
    kp: KeyPath,
    fixed: dict[str, Any] | None = None,
) -> T:
    """Build dataclass ``cls`` from ``data``; a field ``x_rad`` reads key ``x_deg``.

    Fields named in ``fixed`` take the given value instead of a key of ``data``.
    """
    hints = typing.get_type_hints(cls)
    kwargs: dict[str, Any] = dict(fixed or {})
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        if f.name in kwargs:
            continue
        key, scale = f.name, 1.0
        if key.endswith("_rad") and key not in data:
            key, scale = key[: -len("_rad")] + "_deg", math.pi / 180.0
        if key not in data and f.default is not dataclasses.MISSING:
            continue  # an optional key (the schema says which keys may be left out)
        kwargs[f.name] = _value(hints[f.name], data[key], doc, (*kp, key), scale)
    return cls(**kwargs)


def _value(tp: Any, value: Any, doc: Document, kp: KeyPath, scale: float) -> Any:
    origin = typing.get_origin(tp)
    if origin in (Union, types.UnionType):
        tp = next(a for a in typing.get_args(tp) if a is not type(None))
        origin = typing.get_origin(tp)
    if tp is Range:
        lo, hi = float(value[0]), float(value[1])
        _finite(lo, value[0], doc, kp)
        _finite(hi, value[1], doc, kp)
        if lo > hi:
            raise doc.error(f"range min {value[0]} > max {value[1]}", kp, DeviceError)
        return Range(lo * scale, hi * scale)
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        # a table under a "_deg" key ("joint_ranges_deg: {shoulder: [51, 135]}") scales whole
        if scale != 1.0:
            return _build_scaled(tp, value, doc, kp, scale)
        return _build(tp, value, doc, kp)
    if origin is tuple:
        for v in value:
            if isinstance(v, float):
                _finite(v, v, doc, kp)
        return tuple(float(v) * scale if isinstance(v, int | float) else v for v in value)
    if tp is float:
        _finite(float(value), value, doc, kp)
        return float(value) * scale
    if tp is int:
        return int(value)
    return value


def _finite(x: float, shown: Any, doc: Document, kp: KeyPath) -> None:
    """NaN and infinities pass a schema's number bounds (every comparison with NaN is false)."""
    if not math.isfinite(x):
        raise doc.error(f"{shown} is not a finite number", kp, DeviceError)


def _build_scaled(tp: Any, data: dict[str, Any], doc: Document, kp: KeyPath, scale: float) -> Any:
    hints = typing.get_type_hints(tp)
    kwargs = {
        f.name: _value(hints[f.name], data[f.name], doc, (*kp, f.name), scale)
        for f in dataclasses.fields(tp)
    }
    return tp(**kwargs)


def _check_consistency(dev: Device, doc: Document, pdoc: Document, pkp: KeyPath) -> None:
    """What a schema cannot express: defaults inside ranges, the grip inside the hand."""
    m = dev.machine
    checks: list[tuple[bool, Document, KeyPath, str]] = [
        (
            m.bed.lift_m.contains(m.bed.lift_default_m),
            doc,
            ("machine", "bed", "lift_default_m"),
            f"default {m.bed.lift_default_m} outside lift_m {_fmt(m.bed.lift_m)}",
        ),
        (
            m.abdominal_support.height_m.contains(m.abdominal_support.height_default_m),
            doc,
            ("machine", "abdominal_support", "height_default_m"),
            f"default {m.abdominal_support.height_default_m} outside height_m "
            f"{_fmt(m.abdominal_support.height_m)}",
        ),
        (
            m.abdominal_support.fore_aft_m.contains(m.abdominal_support.fore_aft_default_m),
            doc,
            ("machine", "abdominal_support", "fore_aft_default_m"),
            f"default {m.abdominal_support.fore_aft_default_m} outside fore_aft_m "
            f"{_fmt(m.abdominal_support.fore_aft_m)}",
        ),
        (
            m.knee_pad.travel_x_m.contains(m.knee_pad.home_x_m),
            doc,
            ("machine", "knee_pad", "home_x_m"),
            f"home {m.knee_pad.home_x_m} outside travel_x_m {_fmt(m.knee_pad.travel_x_m)}",
        ),
        (
            m.handle.travel_x_m.contains(m.knee_pad.handle_home_x_m),
            doc,
            ("machine", "knee_pad", "handle_home_x_m"),
            f"{m.knee_pad.handle_home_x_m} outside handle travel_x_m {_fmt(m.handle.travel_x_m)}",
        ),
        *(
            (
                r.contains(off),
                doc,
                ("trajectory", "offsets_deg"),
                f"{joint} offset {math.degrees(off):g} deg outside the joint range "
                f"[{math.degrees(r.min):g}, {math.degrees(r.max):g}] deg",
            )
            for joint, off, r in zip(
                ("shoulder", "elbow", "wrist"),
                dev.trajectory.offsets_rad,
                dev.kinematics.joint_ranges_rad.as_tuple(),
                strict=True,
            )
        ),
        (
            dev.patient.model != "realistic" or dev.patient.realistic is not None,
            pdoc,
            (*pkp, "model"),
            "model 'realistic' needs the patient's 'realistic' section",
        ),
        (
            dev.patient.wrist_to_grip_m <= dev.patient.hand_m,
            pdoc,
            (*pkp, "wrist_to_grip_m"),
            f"{dev.patient.wrist_to_grip_m} longer than the hand ({dev.patient.hand_m})",
        ),
    ]
    for ok, d, kp, msg in checks:
        if not ok:
            raise d.error(msg, kp, DeviceError)


def _fmt(r: Range) -> str:
    return f"[{r.min:g}, {r.max:g}]"
