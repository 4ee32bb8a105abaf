"""``junit.xml``: a testsuite per scenario and a testcase per check, for CI dashboards.

A failed check's ``<failure message=...>`` names the check, the scenario file and the YAML line
that asked for it; a run that did not complete (an error, an interruption, a scenario never
run because the run was stopped) gets a ``run`` testcase with an ``<error>``, so a cancelled job
never reads as green.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

from bench.report.files import atomic_write_bytes
from bench.report.results import CheckResult, Ending, ScenarioResult

JUNIT_XML = "junit.xml"


def _where(r: ScenarioResult, line: int | None) -> str:
    if not r.path:
        return f"line {line}" if line is not None else "?"
    return f"{r.path}:{line}" if line is not None else r.path


def failure_message(r: ScenarioResult, c: CheckResult) -> str:
    """``check tracking failed at scenarios/x.yaml:31: 3.4 deg (limit 3 deg)``."""
    return f"check {c.name} failed at {_where(r, c.line)}: {c.summary()}"


def junit_element(results: Sequence[ScenarioResult], name: str = "crawl-bench") -> ET.Element:
    root = ET.Element("testsuites", name=name)
    total = {"tests": 0, "failures": 0, "errors": 0}
    wall = 0.0
    for r in results:
        suite = ET.SubElement(root, "testsuite", name=r.name)
        props = ET.SubElement(suite, "properties")
        for key, value in (
            ("ended", r.ended.value),
            ("seed", r.seed),
            ("sim_time_s", r.sim_time_s),
            ("frames", r.frames),
            ("bus_load_pct", r.bus_load_pct),
            ("description", r.description),
        ):
            ET.SubElement(props, "property", name=key, value="" if value is None else str(value))
        tests = failures = errors = skipped = 0
        for c in r.checks:
            case = _case(suite, r, c.name, c.line)
            if c.requirements:  # the requirements the check verifies (a trace per test case)
                cp = ET.SubElement(case, "properties")
                for rid in c.requirements:
                    ET.SubElement(cp, "property", name="requirement", value=rid)
            tests += 1
            if not c.judged:
                ET.SubElement(case, "skipped", message=f"not judged: {c.message}")
                skipped += 1
            elif not c.passed:
                failures += 1
                f = ET.SubElement(
                    case, "failure", message=failure_message(r, c), type="CheckFailed"
                )
                f.text = (
                    f"value: {c.value} {c.unit}\nlimit: {c.limit} {c.unit}\n{c.message}\n"
                ).strip()
        if r.ended is Ending.NOT_APPLICABLE:
            case = _case(suite, r, "run", r.line)
            tests += 1
            skipped += 1
            ET.SubElement(case, "skipped", message=f"not applicable: {r.error}")
        elif r.ended is not Ending.COMPLETED or not r.verdict_known:
            case = _case(suite, r, "run", r.line)
            tests += 1
            errors += 1
            what = r.error
            if r.ended is Ending.PENDING:
                what = r.error or "not run: the run stopped before it"
            elif not r.verdict_known:
                what = "no verdict in the report"
            e = ET.SubElement(
                case,
                "error",
                message=f"run {r.ended.value} at {_where(r, r.line)}: {what}".rstrip(": "),
                type=r.ended.value,
            )
            e.text = what
        elif not r.checks:
            _case(suite, r, "run", r.line)
            tests += 1
        suite.set("tests", str(tests))
        suite.set("failures", str(failures))
        suite.set("errors", str(errors))
        suite.set("skipped", str(skipped))
        suite.set("time", f"{r.wall_time_s:.3f}")
        if r.path:
            suite.set("file", r.path)
        total["tests"] += tests
        total["failures"] += failures
        total["errors"] += errors
        wall += r.wall_time_s
    for k, v in total.items():
        root.set(k, str(v))
    root.set("time", f"{wall:.3f}")
    ET.indent(root)
    return root


def _case(suite: ET.Element, r: ScenarioResult, name: str, line: int | None) -> ET.Element:
    case = ET.SubElement(suite, "testcase", classname=r.name, name=name, time="0")
    if r.path:
        case.set("file", r.path)
    if line is not None:
        case.set("line", str(line))
    return case


def junit_xml(results: Sequence[ScenarioResult]) -> bytes:
    return ET.tostring(junit_element(results), encoding="utf-8", xml_declaration=True)


def write_junit(path: str | Path, results: Sequence[ScenarioResult]) -> Path:
    """Write ``junit.xml`` atomically (temp file + ``os.replace``)."""
    return atomic_write_bytes(path, junit_xml(results) + b"\n")
