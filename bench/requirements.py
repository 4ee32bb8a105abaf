"""The firmware's requirements (``assets/requirements.yaml``): the only home of their limits.

Every oracle takes its limit from here by requirement id, and every check result names the ids
it verifies; ``bench trace`` maps them back. The file is checked against
``bench/schemas/requirements.schema.json`` and for what a schema cannot say (unique ids, finite
numbers), each error naming the file, line and key.

    from bench.requirements import requirement
    requirement("REQ-SAFE-004").limit_si   # 0.33 (s)
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

from bench.errors import InputError
from bench.yamlio import load_schema, load_yaml, validate

SCHEMA = "requirements.schema.json"
FILE = "requirements.yaml"

#: unit -> factor to SI (times in s, angles in rad, lengths in m, shares as fractions of 1)
TO_SI: dict[str, float] = {
    "ms": 1e-3,
    "s": 1.0,
    "deg": math.pi / 180.0,
    "mm": 1e-3,
    "m": 1.0,
    "%": 1.0,  # kept in percent: checks report percentages
    "N": 1.0,
    "N m": 1.0,
}


class RequirementsError(InputError):
    """The requirements file is invalid, or an id is unknown."""


@dataclass(frozen=True)
class Requirement:
    """One requirement; ``limit`` in ``unit``, ``limit_si`` in SI (see :data:`TO_SI`)."""

    id: str
    title: str
    statement: str
    quantity: str
    kind: str
    limit: float
    unit: str
    source: str
    nominal: float | None = None
    nominal_unit: str | None = None
    noise_floor: str = ""
    margin: str = ""
    parameters: Mapping[str, float] = field(default_factory=dict)
    line: int | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)

    @property
    def limit_si(self) -> float:
        return self.limit * TO_SI.get(self.unit, 1.0)

    @property
    def nominal_si(self) -> float:
        """The design value in SI (its own unit, else the limit's); NaN when none is given."""
        if self.nominal is None:
            return math.nan
        return self.nominal * TO_SI.get(self.nominal_unit or self.unit, 1.0)

    def short(self) -> str:
        return f"{self.id} ({self.title})"


@dataclass(frozen=True)
class Requirements:
    """The whole file, by id, in file order."""

    name: str
    path: Path
    by_id: Mapping[str, Requirement]

    def __getitem__(self, rid: str) -> Requirement:
        try:
            return self.by_id[rid]
        except KeyError:
            import difflib

            hint = difflib.get_close_matches(rid, list(self.by_id), n=1, cutoff=0.6)
            sugg = f"; did you mean '{hint[0]}'?" if hint else ""
            raise RequirementsError(f"unknown requirement '{rid}'{sugg}", str(self.path)) from None

    def __iter__(self) -> Iterator[Requirement]:
        return iter(self.by_id.values())

    def __len__(self) -> int:
        return len(self.by_id)

    def __contains__(self, rid: object) -> bool:
        return rid in self.by_id


def default_path() -> Path:
    from bench.device import assets_dir

    return assets_dir() / FILE


def load_requirements(path: str | Path | None = None) -> Requirements:
    """Read and check a requirements file (default: the shipped one)."""
    p = Path(path) if path is not None else default_path()
    if not p.is_file():
        raise RequirementsError("requirements file not found", str(p))
    doc = load_yaml(p, RequirementsError)
    if doc.data is None:
        raise RequirementsError("empty requirements file", str(p), 1)
    validate(doc, load_schema(SCHEMA), RequirementsError)
    known = set(Requirement.__dataclass_fields__) - {"line", "extra"}
    out: dict[str, Requirement] = {}
    for i, item in enumerate(doc.data["requirements"]):
        kp: tuple[str | int, ...] = ("requirements", i)
        rid = item["id"]
        if rid in out:
            first = out[rid].line
            raise doc.error(
                f"duplicate id {rid} (first at line {first})", (*kp, "id"), RequirementsError
            )
        for key in ("limit", "nominal"):
            v = item.get(key)
            if v is not None and not math.isfinite(float(v)):
                raise doc.error(f"{v} is not a finite number", (*kp, key), RequirementsError)
        fields: dict[str, Any] = {
            k: (float(v) if k in ("limit", "nominal") else v) for k, v in item.items() if k in known
        }
        extra = {k: v for k, v in item.items() if k not in known}
        out[rid] = Requirement(**fields, line=doc.line(kp), extra=extra)
    return Requirements(str(doc.data["name"]), p, out)


@cache
def shipped() -> Requirements:
    """The shipped requirements, loaded once."""
    return load_requirements()


def requirement(rid: str) -> Requirement:
    """One shipped requirement by id (RequirementsError naming the nearest id if unknown)."""
    return shipped()[rid]


def limit_si(rid: str) -> float:
    """The shipped requirement's limit in SI."""
    return shipped()[rid].limit_si


def nominal_si(rid: str) -> float:
    return shipped()[rid].nominal_si


__all__ = [
    "Requirement",
    "Requirements",
    "RequirementsError",
    "limit_si",
    "load_requirements",
    "nominal_si",
    "requirement",
    "shipped",
]
