"""Which mutants a run makes: every site of every controller file, then the user's selection."""

from __future__ import annotations

import difflib
import random
from collections.abc import Iterable, Sequence
from pathlib import Path

from bench.errors import InputError
from bench.mutate.model import OPERATORS, Mutant
from bench.mutate.package import controller_dir, controller_files
from bench.mutate.python_ops import python_mutants


def python_mutants_of(
    root: Path | None = None, operators: frozenset[str] | None = None
) -> list[Mutant]:
    """Every mutant of the controller sources, numbered 1, 2, ... in file order."""
    out: list[Mutant] = []
    for path in controller_files(root or controller_dir()):
        try:
            out += python_mutants(path.read_text(encoding="utf-8"), path.name, operators)
        except SyntaxError as exc:
            raise InputError(f"cannot parse: {exc.msg}", path=str(path), line=exc.lineno) from None
    return [m.numbered(i) for i, m in enumerate(out, start=1)]


def find_python_mutant(ident: str, root: Path | None = None) -> Mutant | None:
    return next((m for m in python_mutants_of(root) if m.id == ident), None)


def parse_operators(text: str | None) -> frozenset[str] | None:
    """``"cmp,neg"`` -> the operator set; InputError naming an unknown operator."""
    if not text:
        return None
    ops = frozenset(p.strip() for p in text.split(",") if p.strip())
    unknown = sorted(ops - set(OPERATORS))
    if unknown:
        hint = difflib.get_close_matches(unknown[0], list(OPERATORS), n=1)
        sugg = f"; did you mean '{hint[0]}'?" if hint else ""
        raise InputError(
            f"--operators: unknown operator '{unknown[0]}'{sugg} (known: {', '.join(OPERATORS)})"
        )
    return ops


def select(
    mutants: Sequence[Mutant],
    only: Iterable[str] = (),
    max_count: int | None = None,
    seed: int = 0,
    operators: frozenset[str] | None = None,
) -> list[Mutant]:
    """The mutants to run, in run order.

    ``only``: these ids (an unknown id is an InputError with the nearest one). The rest run in
    an order shuffled by ``seed``, so that a run cut short (or ``max_count``) is a fair sample.
    ``operators`` keeps those operators' mutants only (the numbering and the ids stay those of
    the whole set, and so does the check for stale equivalents).
    """
    if operators is not None:
        mutants = [m for m in mutants if m.operator in operators]
    wanted = list(dict.fromkeys(only))
    if wanted:
        by_id = {m.id: m for m in mutants}
        for ident in wanted:
            if ident not in by_id:
                hint = difflib.get_close_matches(ident, list(by_id), n=1, cutoff=0.5)
                sugg = f"; did you mean '{hint[0]}'?" if hint else ""
                raise InputError(f"--only {ident}: no such mutant{sugg}")
        chosen = [by_id[i] for i in wanted]
    else:
        chosen = list(mutants)
        random.Random(seed).shuffle(chosen)
    if max_count is not None:
        chosen = chosen[:max_count]
    return chosen
