"""A run record on disk: ``NAME.npz`` (every array) and ``NAME.json`` (everything else).

Both are written from the record's dataclass fields and read back by their type hints, so a
field added to :mod:`bench.scenario.record.model` is saved and loaded with no code here.
Arrays live under dotted names (``sides.left.q_meas_rad``, ``frames.3``); the JSON keeps the
structure, with ``"@npz"`` where an array is, and non-finite floats as null.
"""

from __future__ import annotations

import dataclasses
import json
import math
import types
import typing
from pathlib import Path
from typing import Any

import numpy as np

from bench.device.model import ArmModel
from bench.scenario.record import model
from bench.scenario.record.model import RunRecord, arm_dict, arm_of

FORMAT = "crawl-bench run record 2"
ARRAY = "@npz"


def _stem(path: str | Path) -> Path:
    base = Path(path)
    return base.with_suffix("") if base.suffix in (".npz", ".json") else base


def save(record: RunRecord, path: str | Path) -> tuple[Path, Path]:
    """Write the record next to ``path`` (.npz + .json); returns both paths."""
    base = _stem(path)
    base.parent.mkdir(parents=True, exist_ok=True)
    arrays: dict[str, np.ndarray] = {}
    meta = {"format": FORMAT, **_out(record, "", arrays)}
    npz = base.with_suffix(".npz")
    with npz.open("wb") as fh:
        np.savez_compressed(fh, **arrays)  # type: ignore[arg-type]
    js = base.with_suffix(".json")
    js.write_text(json.dumps(meta, indent=1, default=_plain), encoding="utf-8")
    return npz, js


def _out(value: Any, key: str, arrays: dict[str, np.ndarray]) -> Any:
    if value is None:
        return None
    if isinstance(value, np.ndarray):
        arrays[key] = value
        return ARRAY
    if isinstance(value, ArmModel):
        return arm_dict(value)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {
            f.name: _out(getattr(value, f.name), f"{key}.{f.name}".lstrip("."), arrays)
            for f in dataclasses.fields(value)
        }
    if isinstance(value, dict):
        if value and all(isinstance(v, np.ndarray) or _is_dc(v) for v in value.values()):
            names = list(value)
            return {
                "@keys": names,
                "@values": [_out(value[n], f"{key}.{i}", arrays) for i, n in enumerate(names)],
            }
        return {str(k): _out(v, f"{key}.{k}", arrays) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_out(v, f"{key}.{i}", arrays) for i, v in enumerate(value)]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, np.generic):
        return value.item()
    return value


def _is_dc(v: Any) -> bool:
    return dataclasses.is_dataclass(v) and not isinstance(v, type)


def load(path: str | Path) -> RunRecord:
    """Read a record written by :func:`save` (either file name, or the common stem)."""
    base = _stem(path)
    meta = json.loads(base.with_suffix(".json").read_text(encoding="utf-8"))
    if meta.get("format") != FORMAT:
        raise ValueError(f"{base}.json: not a {FORMAT} (format {meta.get('format')!r})")
    with np.load(base.with_suffix(".npz")) as z:
        arrays = {k: z[k] for k in z.files}
    out = _in(meta, RunRecord, "", arrays)
    assert isinstance(out, RunRecord)
    return out


def _hints(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls, vars(model))


def _in(data: Any, tp: Any, key: str, arrays: dict[str, np.ndarray]) -> Any:
    if data is None:
        return math.nan if tp is float else None
    if data == ARRAY:
        return arrays[key]
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        return _in(data, args[0], key, arrays)
    if tp is ArmModel:
        return arm_of(data)
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        hints = _hints(tp)
        kwargs = {
            f.name: _in(data[f.name], hints[f.name], f"{key}.{f.name}".lstrip("."), arrays)
            for f in dataclasses.fields(tp)
            if f.name in data
        }
        return tp(**kwargs)
    if origin is dict:
        _, vt = typing.get_args(tp)
        if isinstance(data, dict) and "@keys" in data:
            return {
                n: _in(v, vt, f"{key}.{i}", arrays)
                for i, (n, v) in enumerate(zip(data["@keys"], data["@values"], strict=True))
            }
        return {k: _in(v, vt, f"{key}.{k}", arrays) for k, v in data.items()}
    if origin is list:
        (vt,) = typing.get_args(tp)
        return [_in(v, vt, f"{key}.{i}", arrays) for i, v in enumerate(data)]
    if tp is float:
        return float(data)
    if tp is int:
        return int(data)
    return data


def _plain(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, set | frozenset):
        return sorted(v)
    return str(v)
