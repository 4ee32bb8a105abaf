"""The pytest plugin: which YAML files become items, their ids, failures naming the check and
its YAML line, collection errors for a broken file, one virtual channel per item under xdist.

The runner is a fake (``bench.scenario.runner`` replaced in ``sys.modules`` by the test
directory's conftest): these tests are about collection and reporting, not about running.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bench.scenario import bus_spec_problem

pytest_plugins = ["pytester"]

SCHEMA_LINE = "# yaml-language-server: $schema=../bench/schemas/scenario.schema.json\n"

FAKE_RUNNER = """
import json, sys, types
from pathlib import Path

from bench.report import CheckResult, Ending, ScenarioResult

LOG = Path(__file__).parent / "runs.jsonl"
mod = types.ModuleType("bench.scenario.runner")


def run_scenario(scenario, *, bus, firmware, clock, seed, report_dir):
    with LOG.open("a") as fh:
        fh.write(json.dumps({"id": scenario.full_id, "bus": bus, "firmware": firmware,
                             "clock": clock, "seed": seed,
                             "report_dir": None if report_dir is None else str(report_dir)}))
        fh.write("\\n")
    if scenario.name == "crash":
        raise RuntimeError("plant exploded")
    bad = scenario.name.startswith("bad")
    checks = tuple(
        CheckResult(c.name, 1.42 if bad else 0.1, 1.0, "deg", not bad,
                    f"{c.name}: max |q_meas - q_pred| = {1.42 if bad else 0.1} deg", c.line)
        for c in scenario.checks
    )
    return ScenarioResult.of(scenario, checks=checks, sim_time_s=3.0)


mod.run_scenario = run_scenario
sys.modules["bench.scenario.runner"] = mod
"""


def scenario_text(name: str, *, marked: bool = True, grid: bool = False) -> str:
    """A valid scenario; its ``tracking`` check is on line 8 and ``final_state`` on 9
    (with the $schema line; one less without)."""
    lines = [f"name: {name}", "description: a test scenario"]
    if grid:
        lines += ["parametrize:", "  speed: [0.5, 1.0]", "steps:"]
        lines += ['  - hmi: {command: start, mode: passive_sync, speed: "${speed}"}']
    else:
        lines += ["steps:", "  - hmi: {command: setup}", "  - wait: {for_s: 1}"]
    lines += ["checks:", "  - tracking: {max_deg: 0.05}", "  - final_state: {state: ready}"]
    return (SCHEMA_LINE if marked else "") + "\n".join(lines) + "\n"


@pytest.fixture
def bench_dir(pytester: pytest.Pytester, monkeypatch: pytest.MonkeyPatch) -> pytest.Pytester:
    # hypothesis' plugin costs most of a second per inner run and is of no use here
    monkeypatch.setenv("PYTEST_ADDOPTS", "-p no:hypothesispytest")
    pytester.makeconftest(FAKE_RUNNER)
    lib = pytester.mkdir("lib")
    (lib / "good.yaml").write_text(scenario_text("good"))
    (lib / "sweep.yaml").write_text(scenario_text("sweep", grid=True))
    (lib / "bad_tracking.yaml").write_text(scenario_text("bad_tracking"))
    (lib / "plain.yaml").write_text(scenario_text("plain", marked=False))
    (lib / "settings.yaml").write_text("answer: 42\n")
    return pytester


def runs(pytester: pytest.Pytester) -> list[dict]:
    log = pytester.path / "runs.jsonl"
    if not log.exists():
        return []
    return [json.loads(line) for line in log.read_text().splitlines()]


def test_collects_marked_files_and_each_parametrisation(bench_dir: pytest.Pytester) -> None:
    result = bench_dir.runpytest("--collect-only", "-q", "lib")
    result.stdout.fnmatch_lines(
        [
            "lib/bad_tracking.yaml::bad_tracking",
            "lib/good.yaml::good",
            "lib/sweep.yaml::sweep[[]speed=0.5[]]",
            "lib/sweep.yaml::sweep[[]speed=1.0[]]",
            "4 tests collected*",
        ]
    )
    out = result.stdout.str()
    assert "plain.yaml" not in out and "settings.yaml" not in out


def test_scenario_directory_option_and_ini(bench_dir: pytest.Pytester) -> None:
    result = bench_dir.runpytest("--collect-only", "-q", "--bench-scenarios", "lib", "lib")
    result.stdout.fnmatch_lines(["lib/plain.yaml::plain", "*collected*"])
    # settings.yaml is under a scenario directory: it is a (bad) scenario now
    result.stdout.fnmatch_lines(["*ERROR collecting lib/settings.yaml*"])
    bench_dir.makeini("[pytest]\nbench_scenarios = lib\n")
    result = bench_dir.runpytest("--collect-only", "-q", "lib/plain.yaml", "lib/good.yaml")
    result.stdout.fnmatch_lines(["lib/plain.yaml::plain", "lib/good.yaml::good", "2 tests*"])


def test_passing_and_failing_items_name_the_check_and_yaml_line(bench_dir: pytest.Pytester) -> None:
    result = bench_dir.runpytest("lib")
    result.assert_outcomes(passed=3, failed=1)
    result.stdout.fnmatch_lines(
        [
            "*scenario bad_tracking failed (lib/bad_tracking.yaml:2)",
            "lib/bad_tracking.yaml:8: tracking: 1.42 deg (limit 1 deg); tracking: max |q_meas -"
            " q_pred| = 1.42 deg",
            "    | - tracking: {max_deg: 0.05}",
            "lib/bad_tracking.yaml:9: final_state: *",
        ]
    )
    ids = sorted(r["id"] for r in runs(bench_dir))
    assert ids == ["bad_tracking", "good", "sweep[speed=0.5]", "sweep[speed=1.0]"]


def test_options_reach_the_runner_and_buses_are_per_item(bench_dir: pytest.Pytester) -> None:
    bench_dir.runpytest("lib", "--bench-firmware", "external", "--bench-seed", "7")
    got = runs(bench_dir)
    assert {r["firmware"] for r in got} == {"external"}
    assert {r["seed"] for r in got} == {7}
    assert {r["clock"] for r in got} == {"virtual"}
    buses = [r["bus"] for r in got]
    assert len(set(buses)) == len(buses)
    assert all(b.startswith("virtual:main-") and bus_spec_problem(b) is None for b in buses)
    (bench_dir.path / "runs.jsonl").unlink()
    bench_dir.runpytest(
        "lib/good.yaml", "--bench-bus", "socketcan:vcan0", "--bench-clock", "realtime"
    )
    (r,) = runs(bench_dir)
    assert r["bus"] == "socketcan:vcan0" and r["clock"] == "realtime"


def test_report_directory_collects_every_result(bench_dir: pytest.Pytester) -> None:
    bench_dir.runpytest("lib", "--bench-report", "out")
    report = json.loads((bench_dir.path / "out" / "report.json").read_text())
    names = sorted(s["name"] for s in report["scenarios"])
    assert names == ["bad_tracking", "good", "sweep[speed=0.5]", "sweep[speed=1.0]"]
    assert report["finished"] is True
    assert (bench_dir.path / "out" / "junit.xml").is_file()
    dirs = {Path(r["report_dir"]).name for r in runs(bench_dir)}
    from bench.report.files import file_stem

    assert file_stem("sweep[speed=0.5]") in dirs and file_stem("sweep[speed=1.0]") in dirs
    assert all(d.startswith(("sweep_speed=", "good-", "bad_tracking-")) for d in dirs), dirs


def test_a_crashing_runner_is_an_error_result(bench_dir: pytest.Pytester) -> None:
    (bench_dir.path / "lib" / "crash.yaml").write_text(scenario_text("crash"))
    result = bench_dir.runpytest("lib/crash.yaml", "--bench-report", "out")
    result.assert_outcomes(failed=1)
    result.stdout.fnmatch_lines(["*RuntimeError: plant exploded*"])
    report = json.loads((bench_dir.path / "out" / "report.json").read_text())
    (s,) = report["scenarios"]
    assert s["ended"] == "error" and "plant exploded" in s["error"]


def test_broken_file_fails_at_collection_with_file_and_line(bench_dir: pytest.Pytester) -> None:
    (bench_dir.path / "lib" / "broken.yaml").write_text(
        SCHEMA_LINE + "name: broken\ndescription: x\nsteps:\n  - hmi: {command: fly}\n"
    )
    result = bench_dir.runpytest("lib")
    result.stdout.fnmatch_lines(
        [
            "*ERROR collecting lib/broken.yaml*",
            "invalid scenario: *lib/broken.yaml:5: *fly*",
        ]
    )
    assert result.ret == pytest.ExitCode.INTERRUPTED
    assert "Traceback" not in result.stdout.str()


def test_broken_fixtures_inside_testpaths_are_not_collected(bench_dir: pytest.Pytester) -> None:
    fixtures = bench_dir.mkdir("tests")
    (fixtures / "broken.yaml").write_text(SCHEMA_LINE + "name: [not, a, name]\n")
    (fixtures / "test_unit.py").write_text("def test_one():\n    pass\n")
    bench_dir.makeini("[pytest]\ntestpaths = tests\n")
    result = bench_dir.runpytest()
    result.assert_outcomes(passed=1)
    result = bench_dir.runpytest("tests")
    result.assert_outcomes(passed=1)
    # named explicitly, it is collected (and fails to load)
    result = bench_dir.runpytest("tests/broken.yaml")
    result.stdout.fnmatch_lines(["*ERROR collecting tests/broken.yaml*", "invalid scenario: *"])
    # the scenario library outside testpaths still is
    result = bench_dir.runpytest("--collect-only", "-q", ".")
    result.stdout.fnmatch_lines(["lib/good.yaml::good"])
    assert "tests/broken.yaml" not in result.stdout.str()


def test_xdist_items_get_their_own_channel_per_worker(bench_dir: pytest.Pytester) -> None:
    pytest.importorskip("xdist")
    result = bench_dir.runpytest_subprocess("-n", "2", "lib")
    result.assert_outcomes(passed=3, failed=1)
    result.stdout.fnmatch_lines(["*lib/bad_tracking.yaml:8: tracking: 1.42 deg*"])
    buses = [r["bus"] for r in runs(bench_dir)]
    assert len(buses) == 4 and len(set(buses)) == 4
    workers = {b.split(":")[1].split("-")[0] for b in buses}
    assert workers <= {"gw0", "gw1"} and workers
