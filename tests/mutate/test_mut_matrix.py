"""The kill matrix: the rate leaves reviewed equivalents out, survivors and stale ids are
listed, and the JSON reads back."""

from __future__ import annotations

import json
from pathlib import Path

from bench.mutate.equivalent import Equivalent
from bench.mutate.matrix import Matrix, outcome_from_dict, reviewed, write
from bench.mutate.model import Mutant, Outcome, Verdict


def mutant(n: int, op: str = "cmp") -> Mutant:
    return Mutant(f"reference.py:C.f:{op}:{n:06x}", "reference.py", "C.f", op, 10 + n, 4,
                  10 + n, 9, "a < b", "a <= b", (10 + n, 10 + n), index=n)  # fmt: skip


def outcomes() -> list[Outcome]:
    return [
        Outcome(mutant(1), Verdict.KILLED, "check", "short_estop", ("reaction.estop",), "late"),
        Outcome(mutant(2), Verdict.KILLED, "timeout", "short_sync", ("firmware",), "budget"),
        Outcome(mutant(3, "const"), Verdict.SURVIVED, "ran", scenarios_run=2),
        Outcome(mutant(4, "del"), Verdict.SURVIVED, "unreached"),
        Outcome(mutant(5, "const"), Verdict.SURVIVED, "ran", scenarios_run=2),  # reviewed
        Outcome(mutant(6), Verdict.KILLED, "check", "short_sync", ("tracking",), "3 deg"),
    ]


EQ = {
    mutant(5, "const").id: Equivalent(mutant(5, "const").id, "below any sensor step", 3),
    mutant(6).id: Equivalent(mutant(6).id, "thought equivalent, wrongly", 5),
}
STALE = [Equivalent("reference.py:C.gone:neg:abcdef", "code that was removed", 7)]


def test_the_rate_leaves_reviewed_equivalents_out_of_the_denominator() -> None:
    mx = Matrix(reviewed(outcomes(), EQ), 40, STALE, {"firmware": "reference"})
    t = mx.totals()
    assert (t["run"], t["killed"], t["survived"], t["unreached"], t["equivalent"]) == (
        6,
        3,
        2,
        1,
        1,
    )
    assert t["kill_rate"] == round(3 / 5, 4)
    assert t["killed_by"] == {"check": 2, "timeout": 1}
    assert t["by_operator"]["const"] == {"run": 2, "killed": 0, "equivalent": 1}


def test_the_markdown_lists_survivors_equivalents_kills_and_stale_ids(tmp_path: Path) -> None:
    mx = Matrix(reviewed(outcomes(), EQ), 40, STALE, {"firmware": "reference"})
    jp, mp = write(mx, tmp_path)
    md = mp.read_text(encoding="utf-8")
    assert "**Kill rate 60.0 %**: 3 killed of 5" in md
    survivors = md.split("## Survivors (2)")[1].split("##")[0]
    assert mutant(3, "const").id in survivors and "no scenario reaches it" in survivors
    equivalent = md.split("## Equivalent (reviewed) (1)")[1].split("##")[0]
    assert "below any sensor step" in equivalent
    killed = md.split("## Killed (3)")[1].split("##")[0]
    assert "killed (check) by short_estop / reaction.estop: late" in killed
    assert "listed as equivalent, but killed: remove the entry" in killed
    assert "`reference.py:C.gone:neg:abcdef` (line 7): no such mutant any more" in md
    data = json.loads(jp.read_text(encoding="utf-8"))
    assert data["totals"]["kill_rate"] == 0.6
    back = [outcome_from_dict(d) for d in data["mutants"]]
    assert [o.mutant.id for o in back] == [o.mutant.id for o in mx.outcomes]
    assert back[0].checks == ("reaction.estop",)
