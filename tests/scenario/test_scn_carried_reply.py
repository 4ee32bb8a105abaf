"""A long-running firmware repeats its last command reply (a cyclic message) at the start of
the next run: that frame answers no command of the run, and is not judged as one. A freshly
started firmware that names a command nobody sent is still judged."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from bench.rig import BenchRig
from bench.scenario.loader import load_scenario
from bench.scenario.model import Scenario
from bench.scenario.runner import ScenarioRun

TEXT = """name: carried_reply
description: One STOP (refused in idle) after the firmware's last answer of an earlier run.
steps:
  - wait: {for_s: 0.3}
  - hmi: {command: stop}
  - wait: {for_s: 0.2}
checks:
  - final_state: {state: idle, fault: none}
"""


def _scenario(tmp_path: Path) -> Scenario:
    path = tmp_path / "carried_reply.yaml"
    path.write_text(TEXT)
    [scenario] = load_scenario(path)
    return scenario


def _run(tmp_path: Path, ran_before: bool) -> Any:
    """The reference controller with the answer to a RESET of an earlier run (sequence 7) in
    its reply; ``ran_before``: the bench takes it for a firmware that ran before this record
    (as an external one does) while the rig still steps it on the virtual clock."""
    runner = ScenarioRun(_scenario(tmp_path))
    instrument = runner._instrument

    def aged(rig: BenchRig) -> None:
        instrument(rig)
        ctrl = rig.firmware.controller  # type: ignore[attr-defined]
        ctrl.reply = {"command": 4, "accepted": 1, "reason": 0, "sequence": 7}
        if ran_before:
            rig.firmware.lockstep = False  # the rig decided to step it when it was made

    runner._instrument = aged  # type: ignore[method-assign]
    out = runner.run()
    assert out.record is not None
    return out


def _replies_check(out: Any) -> Any:
    return next(c for c in out.result.checks if c.name == "command_replies")


def test_a_firmwares_answer_from_an_earlier_run_is_not_an_answer_of_this_one(
    tmp_path: Path,
) -> None:
    out = _run(tmp_path, ran_before=True)
    check = _replies_check(out)
    assert check.passed, check.message
    assert "1 command(s) answered" in check.message
    assert [r.command for r in out.record.replies] == [3], out.record.replies  # the STOP only


def test_a_fresh_firmware_naming_a_command_nobody_sent_fails_command_replies(
    tmp_path: Path,
) -> None:
    out = _run(tmp_path, ran_before=False)
    check = _replies_check(out)
    assert not check.passed
    assert "a reply naming reset at t=0.00" in check.message, check.message
    assert "answers no command" in check.message
