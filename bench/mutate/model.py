"""What a mutant is and what became of it: plain data shared by the generators, the workers and
the kill matrix."""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from dataclasses import asdict, dataclass, field, replace
from typing import Any

#: the operators, by the short name that appears in a mutant id
OPERATORS: dict[str, str] = {
    "const": "numeric constant x0.5, x2, +1, -1 (booleans flipped)",
    "cmp": "comparison flipped (< <=, < >, == !=, is / is not, in / not in)",
    "bool": "and / or swapped (&& / || in C)",
    "neg": "condition negated (if, elif, while, ternary)",
    "del": "statement deleted (a call or an assignment becomes pass)",
    "ret": "return x becomes return None (where the function may return None)",
    "swap": "operands of a non-commutative operation swapped (a - b -> b - a, a / b, ...)",
    "minmax": "min and max swapped",
}


@dataclass(frozen=True)
class Mutant:
    """One small change of one source file.

    ``id`` survives unrelated edits: it is built from the file, the enclosing function, the
    operator and a hash of the mutated node's source, the variant and its rank among identical
    nodes of that function (see :func:`stable_id`). ``index`` numbers the mutants of one build
    (1, 2, ...; 0 is the unmutated control): it picks the active site of a C build and names
    the Python package a mutant is loaded as.
    """

    id: str
    file: str  # the file's name inside its source directory, e.g. "reference.py"
    scope: str  # the enclosing function or class ("Class.method"), "<module>" at the top
    operator: str  # a key of OPERATORS
    line: int
    col: int
    end_line: int
    end_col: int
    original: str  # source snippet, whitespace collapsed
    mutated: str
    #: the lines whose execution means the mutated code was reached (coverage)
    reach: tuple[int, int] = (0, 0)
    index: int = 0
    #: the exact text that replaces lines ``line``..``end_line`` (byte columns ``col``,
    #: ``end_col``) of the file to make the mutant
    replacement: str = ""

    @property
    def where(self) -> str:
        return f"{self.file}:{self.line}:{self.col + 1}"

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["reach"] = list(self.reach)
        del d["replacement"]
        return d

    def numbered(self, index: int) -> Mutant:
        return replace(self, index=index)


def stable_id(file: str, scope: str, operator: str, key: str) -> str:
    """``reference.py:ReferenceController._monitor:cmp:3f2a1c`` (``key``: node source, variant
    and rank among identical nodes of the scope)."""
    digest = hashlib.sha1(key.encode("utf-8")).hexdigest()[:6]
    return f"{file}:{scope}:{operator}:{digest}"


def compact(text: str) -> str:
    """A snippet on one line: runs of whitespace become one space."""
    return " ".join(text.split())


class Ranker:
    """Ranks identical nodes of one scope, so that two equal snippets get distinct ids."""

    def __init__(self) -> None:
        self._seen: dict[tuple[str, ...], int] = {}

    def rank(self, *key: str) -> int:
        n = self._seen.get(key, 0)
        self._seen[key] = n + 1
        return n


def unique_ids(mutants: Iterable[Mutant]) -> list[Mutant]:
    """The mutants with any (very unlikely) hash collision resolved by a suffix, in order."""
    out: list[Mutant] = []
    seen: dict[str, int] = {}
    for m in mutants:
        n = seen.get(m.id, 0)
        seen[m.id] = n + 1
        out.append(m if n == 0 else replace(m, id=f"{m.id}.{n}"))
    return out


class Verdict:
    KILLED = "killed"
    SURVIVED = "survived"
    EQUIVALENT = "equivalent"  # survived, and reviewed as equivalent


@dataclass
class Outcome:
    """What one mutant's run came to.

    ``reason`` says how a killed mutant was killed: ``check`` (a check failed), ``raised`` (the
    controller raised), ``timeout`` (a scenario ran past its wall-clock budget), ``crash`` (the
    worker process died), ``error`` (the run ended in a bench error), ``load`` (the mutated
    sources did not load). A survivor's reason is ``ran`` (it passed every scenario that
    reaches it) or ``unreached`` (no scenario executes the mutated code).
    """

    mutant: Mutant
    verdict: str
    reason: str
    scenario: str = ""
    checks: tuple[str, ...] = ()
    message: str = ""
    scenarios_run: int = 0
    wall_s: float = 0.0
    note: str = ""  # e.g. "listed as equivalent" for a killed mutant in the reviewed file
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def killed(self) -> bool:
        return self.verdict == Verdict.KILLED

    def to_dict(self) -> dict[str, Any]:
        return {
            **self.mutant.to_dict(),
            "verdict": self.verdict,
            "reason": self.reason,
            "scenario": self.scenario,
            "checks": list(self.checks),
            "message": self.message,
            "scenarios_run": self.scenarios_run,
            "wall_s": round(self.wall_s, 3),
            "note": self.note,
        }
