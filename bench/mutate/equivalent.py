"""The reviewed list of equivalent mutants (``assets/mutation/equivalent.yaml``).

A survivor that a person judged equivalent (nothing the firmware does can tell it from the
original) is listed with the reason; ``bench mutate`` reports it apart and leaves it out of the
kill rate. An id that no longer names a mutant (the code moved on) is reported as stale.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from bench.errors import InputError
from bench.yamlio import load_schema, load_yaml, validate

SCHEMA = "equivalent.schema.json"


@dataclass(frozen=True)
class Equivalent:
    id: str
    reason: str
    line: int | None


def default_path() -> Path:
    from bench.device.loader import assets_dir

    return assets_dir() / "mutation" / "equivalent.yaml"


def load_equivalents(path: str | Path | None = None) -> dict[str, Equivalent]:
    """id -> entry; InputError naming the file and line for a bad file or a repeated id.

    A missing default file is an empty list; a missing file that was asked for is an error.
    """
    p = Path(path) if path is not None else default_path()
    if path is None and not p.is_file():
        return {}
    doc = load_yaml(p)
    if doc.data is None:
        raise InputError("empty file (expected 'equivalent:' with a list)", path=str(p), line=1)
    validate(doc, load_schema(SCHEMA))
    out: dict[str, Equivalent] = {}
    for i, item in enumerate(doc.data["equivalent"]):
        line = doc.line(("equivalent", i, "id"))
        if item["id"] in out:
            first = out[item["id"]].line
            raise InputError(
                f"mutant {item['id']} listed twice (first on line {first})",
                path=str(p),
                line=line,
                key=f"equivalent[{i}].id",
            )
        out[item["id"]] = Equivalent(item["id"], " ".join(str(item["reason"]).split()), line)
    return out
