"""A C firmware that dies ends its scenario as a failure naming the cause, with the CAN log up
to then and the firmware's own output on disk, and the next scenario of the run still runs."""

from __future__ import annotations

import json
from pathlib import Path

import can
import pytest
from conftest import FIXTURES, BuildFixture

from bench.cli import main
from bench.firmware.sil import TIMEOUT_ENV
from bench.report.files import file_stem
from bench.report.results import Ending
from bench.scenario import load_scenario
from bench.scenario.runner import ScenarioRun

SCENARIO = FIXTURES / "boot_wait.yaml"
HEARTBEAT_ID = 0x701  # what the crashing firmware sends each step

CASES = {
    "segfault": (
        ("-DFAULT=1",),
        "killed by SIGSEGV (segmentation fault) in bench_fw_step at t=0.200 s",
    ),
    "abort": (("-DFAULT=2",), "killed by SIGABRT (aborted) in bench_fw_step at t=0.200 s"),
    "asan": (
        ("-DFAULT=3", "-fsanitize=address", "-fno-omit-frame-pointer"),
        "AddressSanitizer: heap-buffer-overflow on address",
    ),
    "ubsan": (
        ("-DFAULT=4", "-fsanitize=undefined", "-fno-sanitize-recover=undefined"),
        "UndefinedBehaviorSanitizer: signed integer overflow: 2147483647 + 1 cannot be "
        "represented in type 'int' (",
    ),
    "hang": (("-DFAULT=5",), "step did not return within 1 s of wall time (in bench_fw_step at "
                             "t=0.200 s; killed)"),
    "exit": (("-DFAULT=6",), "exited with status 3 in bench_fw_step at t=0.200 s"),
}  # fmt: skip


@pytest.mark.parametrize("kind", list(CASES))
def test_a_dying_firmware_fails_its_scenario_naming_the_cause(
    kind: str, build_fixture: BuildFixture, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    flags, cause = CASES[kind]
    lib = build_fixture(kind, *flags)
    monkeypatch.setenv(TIMEOUT_ENV, "1")
    [scenario] = load_scenario(SCENARIO)
    out = ScenarioRun(scenario, firmware=f"sil:{lib}", report_dir=tmp_path).run()
    r = out.result
    assert not r.passed and r.ended is Ending.ERROR
    assert r.error.startswith("firmware died: ") and cause in r.error, r.error
    [check] = [c for c in r.checks if c.name == "firmware"]
    assert cause in check.message and not check.passed
    assert out.log_path is not None
    frames = [m for m in can.LogReader(str(out.log_path)) if m.arbitration_id == HEARTBEAT_ID]
    # one per step at 5, 10, ... 195 ms: every frame the firmware sent before it died
    assert len(frames) == 39, "the firmware's frames up to the crash are in the CAN log"
    output = out.log_path.with_suffix(".firmware.txt").read_text()
    assert f"bench: firmware died: {r.error.removeprefix('firmware died: ')}" in output
    if kind in ("asan", "ubsan"):
        assert "SUMMARY:" in output or "runtime error" in output, "the whole report is kept"


def test_the_next_scenario_of_a_run_still_runs(
    build_fixture: BuildFixture, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    lib = build_fixture("segfault", "-DFAULT=1")
    other = tmp_path / "boot_wait_again.yaml"
    other.write_text(SCENARIO.read_text().replace("name: boot_wait", "name: boot_wait_again"))
    report = tmp_path / "report"
    rc = main(["run", str(SCENARIO), str(other), "--firmware", f"sil:{lib}",
               "--report", str(report), "-q"])  # fmt: skip
    out = capsys.readouterr().out
    assert rc == 1
    assert "FAIL boot_wait " in out and "FAIL boot_wait_again " in out, out
    results = json.loads((report / "report.json").read_text())["scenarios"]
    assert [s["passed"] for s in results] == [False, False]
    for s in results:  # each scenario ran its own child, which died on its own
        assert "killed by SIGSEGV (segmentation fault) in bench_fw_step" in s["error"], s
    for name in ("boot_wait", "boot_wait_again"):
        assert (report / f"{file_stem(name)}.log").stat().st_size > 0
        assert (report / f"{file_stem(name)}.firmware.txt").is_file()


def test_a_library_that_cannot_load_fails_each_scenario_with_the_reason(
    build_fixture: BuildFixture, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    lib = build_fixture("no_tx", "-DNO_TX")
    other = tmp_path / "boot_wait_again.yaml"
    other.write_text(SCENARIO.read_text().replace("name: boot_wait", "name: boot_wait_again"))
    report = tmp_path / "report"
    rc = main(["run", str(SCENARIO), str(other), "--firmware", f"sil:{lib}",
               "--report", str(report), "-q"])  # fmt: skip
    capsys.readouterr()
    assert rc == 1
    results = json.loads((report / "report.json").read_text())["scenarios"]
    assert len(results) == 2
    for s in results:
        assert not s["passed"] and s["ended"] == "error"
        assert f"firmware 'sil:{lib}': the library does not export bench_fw_tx" in s["error"], s
