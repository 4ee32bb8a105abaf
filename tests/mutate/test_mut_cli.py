"""``bench mutate`` end to end on a tiny suite: the kill matrix names the scenario and check
that killed each mutant, lists survivors, reports reviewed equivalents and stale ids apart,
and the exit code follows --min-rate; a suite that fails on the reference stops the run."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bench.cli import main as bench_main
from bench.mutate.discover import python_mutants_of
from bench.mutate.model import Mutant

RUNS = Path(__file__).resolve().parents[1] / "scenario" / "runs"
ESTOP = str(RUNS / "short_estop.yaml")
STALE = "reference.py:ReferenceController._gone:neg:abcdef"


def pick(scope: str, operator: str, original: str) -> Mutant:
    return next(
        m
        for m in python_mutants_of()
        if m.scope in (scope, f"ReferenceController.{scope}")
        and m.operator == operator
        and m.original == original
    )


@pytest.fixture(scope="module")
def chosen() -> dict[str, Mutant]:
    return {
        # a pressed e-stop is never latched: short_estop must catch it
        "killed": pick("monitor", "cmp", "sm.state is not State.ESTOP_LATCHED"),
        # the force plausibility's tare one cycle later: nothing of short_estop tells it apart
        "survived": pick("_force_plausibility", "cmp", "now >= self.plan_t0"),
        # abs(a - b) == abs(b - a): equivalent, and so reviewed
        "equivalent": pick("_telemetry", "swap", "sp - self.drives[axis].position"),
        # active mode: short_estop never runs it
        "unreached": pick("_active", "minmax", "min(accel, -self.cfg.approach_accel)"),
    }


def test_the_kill_matrix_of_a_tiny_suite(
    tmp_path: Path, chosen: dict[str, Mutant], capsys: pytest.CaptureFixture[str]
) -> None:
    eq = tmp_path / "equivalent.yaml"
    eq.write_text(
        "equivalent:\n"
        f"  - id: {chosen['equivalent'].id}\n    reason: abs() of a difference is symmetric\n"
        f"  - id: {STALE}\n    reason: a function that was removed since\n",
        encoding="utf-8",
    )
    only = [a for m in chosen.values() for a in ("--only", m.id)]
    report = tmp_path / "mut"
    rc = bench_main(["mutate", "--suite", ESTOP, "--max", "4", "-j", "1", "--report",
                     str(report), "--equivalent", str(eq), "--min-rate", "0.5", *only])  # fmt: skip
    out = capsys.readouterr().out
    # 1 killed of 3 (4 run, 1 equivalent): below the 50 % asked for
    assert rc == 1, out
    data = json.loads((report / "mutation.json").read_text(encoding="utf-8"))
    rows = {r["id"]: r for r in data["mutants"]}
    killed = rows[chosen["killed"].id]
    assert (killed["verdict"], killed["reason"], killed["scenario"]) == (
        "killed",
        "check",
        "short_estop",
    )
    assert "final_state" in killed["checks"]
    assert rows[chosen["survived"].id]["verdict"] == "survived"
    assert rows[chosen["survived"].id]["scenarios_run"] == 1
    assert rows[chosen["equivalent"].id]["verdict"] == "equivalent"
    assert rows[chosen["unreached"].id]["reason"] == "unreached"
    t = data["totals"]
    assert (t["run"], t["killed"], t["survived"], t["equivalent"]) == (4, 1, 2, 1)
    assert t["kill_rate"] == round(1 / 3, 4) and t["stale_equivalent_ids"] == 1
    md = (report / "mutation.md").read_text(encoding="utf-8")
    assert "killed (check) by short_estop / " in md and "final_state" in md
    assert f"`{STALE}` (line 4): no such mutant any more" in md
    assert f"stale equivalent entry (line 4): {STALE}" in out
    # one progress line per mutant, with its verdict and wall time
    lines = [ln for ln in out.splitlines() if ln.startswith("[")]
    assert len(lines) == 4 and all(ln.rstrip().endswith(" s)") for ln in lines)
    assert any("KILLED" in ln and "short_estop / " in ln for ln in lines)
    assert "kill rate 33.3 % is below --min-rate 50.0 %" in out


def test_smoke_bench_mutate_two_mutants_on_one_short_scenario(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["mutate", "--suite", ESTOP, "--max", "2", "-j", "1", "--report", str(tmp_path)]
    rc = bench_main(argv)  # one worker: the parallel test suite has the cores
    out = capsys.readouterr().out
    assert rc == 0, out
    assert "PASS short_estop" in out and "mutants: 2 run of" in out
    assert (tmp_path / "mutation.md").is_file()
    assert len((tmp_path / "mutation.jsonl").read_text(encoding="utf-8").splitlines()) == 2


def test_a_suite_that_fails_on_the_reference_stops_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text = (RUNS / "short_estop.yaml").read_text(encoding="utf-8")
    bad = tmp_path / "wrong_estop.yaml"
    bad.write_text(
        text.replace("name: short_estop", "name: wrong_estop").replace(
            "{state: estop_latched, fault: estop}", "{state: ready, fault: none}"
        ),
        encoding="utf-8",
    )
    rc = bench_main(
        ["mutate", "--suite", str(bad), "--max", "1", "-j", "1", "--report", str(tmp_path)]
    )
    err = capsys.readouterr().err
    assert rc == 2
    assert "the suite fails on the unmutated firmware (mutant 0)" in err
    assert "wrong_estop" in err and "final_state" in err


def test_bad_input_exits_2_with_the_reason(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert bench_main(["mutate", "--suite", ESTOP, "--only", "reference.py:nope:cmp:000000"]) == 2
    assert "--only reference.py:nope:cmp:000000: no such mutant" in capsys.readouterr().err
    assert bench_main(["mutate", "--suite", str(tmp_path / "none")]) == 2
    assert "none: no such file or directory" in capsys.readouterr().err
    assert bench_main(["mutate", "--suite", ESTOP, "--firmware", "faulty:ignores_estop"]) == 2
    assert "mutates the reference controller" in capsys.readouterr().err
    assert bench_main(["mutate", "--firmware", "sil:libfw.so"]) == 2
    assert "needs --c-sources" in capsys.readouterr().err


def test_list_prints_every_mutant_without_running(capsys: pytest.CaptureFixture[str]) -> None:
    assert bench_main(["mutate", "--list", "--operators", "ret"]) == 0
    captured = capsys.readouterr()
    rows = captured.out.strip().splitlines()
    assert rows and all(r.split("\t")[2] == "ret" for r in rows)
    assert f"{len(rows)} mutant(s)" in captured.err
