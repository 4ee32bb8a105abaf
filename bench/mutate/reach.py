"""Which controller lines each scenario executes, recorded during the control run.

A scenario that never executes a mutated line runs exactly as it does on the reference (a run
is deterministic), so it cannot kill that mutant: a mutant runs only the scenarios that reach
it, and a mutant that no scenario reaches survives without running ("unreached"). The tracer
follows only the code of the mutant package (``<bench_mutant_0>/...``), whose modules are
plain Python in every build.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterable, Mapping
from types import FrameType
from typing import Any

from bench.mutate.model import Mutant

Lines = dict[str, set[int]]  # file name ("reference.py") -> executed line numbers
_Tracer = Callable[[FrameType, str, Any], Any]


class LineTracer:
    """Records the executed lines of files whose name starts with ``prefix`` (a context
    manager around the traced code)."""

    def __init__(self, prefix: str) -> None:
        self.prefix = prefix
        self.lines: Lines = {}
        self._previous: Any = None

    def _global(self, frame: FrameType, event: str, arg: Any) -> _Tracer | None:
        name = frame.f_code.co_filename
        if not name.startswith(self.prefix):
            return None
        seen = self.lines.setdefault(name[len(self.prefix) :], set())
        seen.add(frame.f_lineno)

        def local(frame: FrameType, event: str, arg: Any) -> _Tracer | None:
            if event == "line":
                seen.add(frame.f_lineno)
            return local

        return local

    def __enter__(self) -> LineTracer:
        self._previous = sys.gettrace()
        sys.settrace(self._global)
        return self

    def __exit__(self, *exc: object) -> None:
        sys.settrace(self._previous)


def reaches(mutant: Mutant, lines: Mapping[str, Iterable[int]]) -> bool:
    """Whether a run that executed ``lines`` executed the mutant's statement."""
    got = lines.get(mutant.file)
    if not got:
        return False
    lo, hi = mutant.reach
    return any(lo <= n <= hi for n in got)
