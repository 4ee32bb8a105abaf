"""The kill matrix: every mutant run, what killed it or that it survived; JSON and markdown.

The kill rate is killed / (run - equivalent): a survivor reviewed as equivalent is reported
apart and is not in the denominator; an unreached survivor (no scenario executes its code) is.
"""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from bench.mutate.equivalent import Equivalent
from bench.mutate.model import OPERATORS, Mutant, Outcome, Verdict

JSON_NAME = "mutation.json"
MD_NAME = "mutation.md"
JOURNAL_NAME = "mutation.jsonl"


def reviewed(outcomes: Iterable[Outcome], equivalents: Mapping[str, Equivalent]) -> list[Outcome]:
    """The outcomes with the reviewed list applied: a listed survivor becomes equivalent; a
    listed mutant that was killed keeps its verdict, with a note that the entry is wrong."""
    out = []
    for o in outcomes:
        eq = equivalents.get(o.mutant.id)
        if eq is None:
            out.append(o)
        elif o.verdict == Verdict.SURVIVED:
            out.append(replace(o, verdict=Verdict.EQUIVALENT, note=eq.reason))
        else:
            out.append(replace(o, note="listed as equivalent, but killed: remove the entry"))
    return out


@dataclass
class Matrix:
    outcomes: list[Outcome]
    discovered: int  # every mutant of the sources, run or not
    stale: list[Equivalent] = field(default_factory=list)
    meta: dict[str, Any] = field(default_factory=dict)

    def count(self, verdict: str) -> int:
        return sum(1 for o in self.outcomes if o.verdict == verdict)

    @property
    def rate(self) -> float | None:
        """Killed over run less equivalent, or None when that is zero."""
        denom = len(self.outcomes) - self.count(Verdict.EQUIVALENT)
        return self.count(Verdict.KILLED) / denom if denom else None

    def totals(self) -> dict[str, Any]:
        reasons = Counter(o.reason for o in self.outcomes if o.killed)
        ops: dict[str, dict[str, int]] = {}
        for o in self.outcomes:
            row = ops.setdefault(o.mutant.operator, {"run": 0, "killed": 0, "equivalent": 0})
            row["run"] += 1
            row["killed"] += o.killed
            row["equivalent"] += o.verdict == Verdict.EQUIVALENT
        return {
            "discovered": self.discovered,
            "run": len(self.outcomes),
            "killed": self.count(Verdict.KILLED),
            "survived": self.count(Verdict.SURVIVED),
            "unreached": sum(1 for o in self.outcomes if o.reason == "unreached"),
            "equivalent": self.count(Verdict.EQUIVALENT),
            "stale_equivalent_ids": len(self.stale),
            "kill_rate": None if self.rate is None else round(self.rate, 4),
            "killed_by": dict(sorted(reasons.items())),
            "by_operator": {k: ops[k] for k in OPERATORS if k in ops},
        }

    def to_json(self) -> dict[str, Any]:
        order = sorted(self.outcomes, key=lambda o: _position(o.mutant))
        return {
            "meta": self.meta,
            "totals": self.totals(),
            "mutants": [o.to_dict() for o in order],
            "stale_equivalent": [
                {"id": e.id, "reason": e.reason, "line": e.line} for e in self.stale
            ],
        }

    def markdown(self) -> str:
        t = self.totals()
        rate = "n/a" if t["kill_rate"] is None else f"{100.0 * t['kill_rate']:.1f} %"
        m = self.meta
        lines = [
            "# Mutation testing: kill matrix",
            "",
            f"Firmware `{m.get('firmware', '?')}`, suite `{m.get('suite', '?')}` "
            f"({m.get('scenarios', '?')} scenarios); {t['discovered']} mutants found, "
            f"{t['run']} run.",
            "",
            *(
                [f"Interrupted {m['interrupted']}: the figures are those of a sample.", ""]
                if m.get("interrupted")
                else []
            ),
            *(
                [f"In progress: {m['in_progress']} so far (a sample).", ""]
                if m.get("in_progress")
                else []
            ),
            f"**Kill rate {rate}**: {t['killed']} killed of {t['run'] - t['equivalent']} "
            f"(run {t['run']}, less {t['equivalent']} reviewed as equivalent). "
            f"{t['survived']} survived, {t['unreached']} of them reached by no scenario.",
            "",
            "| operator | run | killed | equivalent | rate |",
            "| --- | ---: | ---: | ---: | ---: |",
        ]
        for op, row in t["by_operator"].items():
            denom = row["run"] - row["equivalent"]
            r = f"{100.0 * row['killed'] / denom:.0f} %" if denom else "n/a"
            lines.append(f"| {op} | {row['run']} | {row['killed']} | {row['equivalent']} | {r} |")
        if t["killed_by"]:
            how = ", ".join(f"{k} {v}" for k, v in t["killed_by"].items())
            lines += ["", f"Killed by: {how}."]
        order = sorted(self.outcomes, key=lambda o: _position(o.mutant))
        sections = [
            ("Survivors", [o for o in order if o.verdict == Verdict.SURVIVED]),
            ("Equivalent (reviewed)", [o for o in order if o.verdict == Verdict.EQUIVALENT]),
            ("Killed", [o for o in order if o.killed]),
        ]
        for title, rows in sections:
            lines += ["", f"## {title} ({len(rows)})", ""]
            if not rows:
                lines.append("None.")
                continue
            lines += [
                "| mutant | where | operator | original -> mutated | verdict |",
                "| --- | --- | --- | --- | --- |",
            ]
            for o in rows:
                mu = o.mutant
                change = f"`{_cell(mu.original)}` -> `{_cell(mu.mutated)}`"
                lines.append(
                    f"| `{mu.id}` | {mu.file}:{mu.line} | {mu.operator} | {change} | "
                    f"{_cell(_verdict(o))} |"
                )
        if self.stale:
            lines += ["", f"## Stale equivalent entries ({len(self.stale)})", ""]
            lines += [f"- `{e.id}` (line {e.line}): no such mutant any more" for e in self.stale]
        return "\n".join(lines) + "\n"


def _verdict(o: Outcome) -> str:
    if o.verdict == Verdict.KILLED:
        by = f"{o.scenario} / {', '.join(o.checks)}" if o.scenario else "load"
        text = f"killed ({o.reason}) by {by}: {o.message}"
    elif o.verdict == Verdict.EQUIVALENT:
        text = f"equivalent: {o.note}"
    elif o.reason == "unreached":
        text = "survived: no scenario reaches it"
    else:
        text = f"survived {o.scenarios_run} scenario(s)"
    if o.note and o.verdict != Verdict.EQUIVALENT:
        text += f" ({o.note})"
    return text if len(text) <= 300 else text[:297] + "..."


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("`", "'")


def _position(m: Mutant) -> tuple[str, int, int, str]:
    return (m.file, m.line, m.col, m.id)


def write(matrix: Matrix, report_dir: Path) -> tuple[Path, Path]:
    report_dir.mkdir(parents=True, exist_ok=True)
    jp, mp = report_dir / JSON_NAME, report_dir / MD_NAME
    jp.write_text(json.dumps(matrix.to_json(), indent=1) + "\n", encoding="utf-8")
    mp.write_text(matrix.markdown(), encoding="utf-8")
    return jp, mp


def outcome_from_dict(d: Mapping[str, Any]) -> Outcome:
    """An outcome read back from the journal or the JSON matrix."""
    fields = Mutant.__dataclass_fields__
    mutant = Mutant(
        **{k: d[k] for k in fields if k in d and k != "reach"}, reach=tuple(d.get("reach", (0, 0)))
    )
    return Outcome(
        mutant,
        str(d["verdict"]),
        str(d["reason"]),
        str(d.get("scenario", "")),
        tuple(d.get("checks", ())),
        str(d.get("message", "")),
        int(d.get("scenarios_run", 0)),
        float(d.get("wall_s", 0.0)),
        str(d.get("note", "")),
    )
