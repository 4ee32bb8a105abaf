"""junit.xml parses with xml.etree: a testcase per check, failures naming check and YAML line."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from bench.report import CheckResult, Ending, ScenarioResult, write_junit


def _results() -> list[ScenarioResult]:
    return [
        ScenarioResult(
            name="passive_sync",
            checks=(
                CheckResult("ik_consistency", 1.2, 3.0, "deg", True, line=25),
                CheckResult("tracking", 3.41, 1.0, "deg", False, line=26),
            ),
            wall_time_s=2.5,
            path="scenarios/passive_sync.yaml",
            line=7,
            seed=3,
        ),
        ScenarioResult(
            name="force_cap",
            checks=(CheckResult("reaction.force_cap", 80.0, 100.0, "ms", True, line=20),),
            ended=Ending.ERROR,
            error="firmware crashed",
            path="scenarios/force_cap.yaml",
            line=6,
        ),
        ScenarioResult(name="empty", path="scenarios/empty.yaml", line=3),
    ]


def test_junit_structure_and_failure_messages(tmp_path: Path) -> None:
    path = write_junit(tmp_path / "junit.xml", _results())
    root = ET.parse(path).getroot()
    assert root.tag == "testsuites"
    assert (root.get("tests"), root.get("failures"), root.get("errors")) == ("5", "1", "1")
    suites = root.findall("testsuite")
    assert [s.get("name") for s in suites] == ["passive_sync", "force_cap", "empty"]
    first = suites[0]
    assert (first.get("tests"), first.get("failures"), first.get("errors")) == ("2", "1", "0")
    assert first.get("time") == "2.500" and first.get("file") == "scenarios/passive_sync.yaml"
    props = {p.get("name"): p.get("value") for p in first.iter("property")}
    assert props["seed"] == "3" and props["ended"] == "completed"
    cases = first.findall("testcase")
    assert [c.get("name") for c in cases] == ["ik_consistency", "tracking"]
    assert cases[0].find("failure") is None
    assert cases[1].get("line") == "26" and cases[1].get("classname") == "passive_sync"
    failure = cases[1].find("failure")
    assert failure is not None
    msg = failure.get("message") or ""
    assert msg.startswith("check tracking failed at scenarios/passive_sync.yaml:26: ")
    assert "3.41 deg" in msg and "limit 1 deg" in msg


def test_a_run_that_did_not_complete_is_an_error_testcase(tmp_path: Path) -> None:
    root = ET.parse(write_junit(tmp_path / "junit.xml", _results())).getroot()
    suite = root.findall("testsuite")[1]
    run = [c for c in suite.findall("testcase") if c.get("name") == "run"]
    assert len(run) == 1
    error = run[0].find("error")
    assert error is not None and error.get("type") == "error"
    assert "scenarios/force_cap.yaml:6" in (error.get("message") or "")
    assert "firmware crashed" in (error.get("message") or "")


def test_a_completed_run_without_checks_is_one_passing_testcase(tmp_path: Path) -> None:
    root = ET.parse(write_junit(tmp_path / "junit.xml", _results())).getroot()
    suite = root.findall("testsuite")[2]
    (case,) = suite.findall("testcase")
    assert case.get("name") == "run" and list(case) == []


def test_empty_run_is_valid_junit(tmp_path: Path) -> None:
    root = ET.parse(write_junit(tmp_path / "junit.xml", [])).getroot()
    assert root.tag == "testsuites" and root.get("tests") == "0"
