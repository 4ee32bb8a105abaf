"""The bench command line: subcommands dispatch, exit codes follow the convention."""

from __future__ import annotations

import pytest

from bench.cli import EXIT_INVALID, EXIT_OK, main


def test_device_summary(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["device", "--patient", "male_p50"]) == EXIT_OK
    out = capsys.readouterr().out
    assert "patient male_p50" in out
    assert "l2=0.3130" in out


def test_bad_patient_is_invalid_input(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["device", "--patient", "nobody"]) == EXIT_INVALID
    assert "shipped patients" in capsys.readouterr().err


def test_can_budget_is_passed_through(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["can-budget"]) == EXIT_OK
    out = capsys.readouterr().out
    assert "Hmi_PatientSetup" in out and "limit 50 %" in out


def test_can_budget_fails_over_its_limit(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["can-budget", "--limit", "10"]) == 1
    assert "10 %" in capsys.readouterr().out


@pytest.mark.parametrize("cmd", ["run", "firmware"])
def test_a_bad_firmware_spec_is_one_line_and_exit_2(
    cmd: str, capsys: pytest.CaptureFixture[str]
) -> None:
    args = [cmd, "scenarios"] if cmd == "run" else [cmd]
    assert main([*args, "--firmware", "faulty:nope"]) == EXIT_INVALID
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: --firmware: unknown faulty firmware 'nope'") and "\n" not in err


def test_include_dir_holds_the_c_header(capsys: pytest.CaptureFixture[str]) -> None:
    from pathlib import Path

    assert main(["include-dir"]) == EXIT_OK
    d = Path(capsys.readouterr().out.strip())
    assert (d / "bench_fw.h").is_file()
    assert "bench_fw_step" in (d / "bench_fw.h").read_text()
