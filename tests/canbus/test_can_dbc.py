"""The protocol file itself: documentation, cycle times, E2E layout, budget, generated C."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from bench.canbus import default_codec
from bench.canbus.budget import main as budget_main
from bench.canbus.budget import total_load
from bench.plant.api import SERVO_AXES

CODEC = default_codec()
DBC = Path(CODEC.path)


def test_every_message_and_signal_has_a_comment_and_a_cycle_time() -> None:
    for m in CODEC.messages:
        assert m.comment.strip(), m.name
        assert m.cycle_s and m.cycle_s > 0, m.name
        assert m.senders, m.name
        for s in m.dbc.signals:
            assert (s.comment or "").strip(), f"{m.name}.{s.name}"
            assert s.minimum is not None and s.maximum is not None, f"{m.name}.{s.name}"


def test_physical_signals_have_units() -> None:
    unitless = {
        "CRC",
        "Counter",
        "Command",
        "State",
        "Mode",
        "FaultCode",
        "NodeState",
        "Status",
        "SafetyState",
        "Reason",
        "Major",
        "Minor",
        "Patch",
        "ProtocolMajor",
        "ProtocolMinor",
        "EStopPressed",
        "EStopLatched",
        "StoActive",
        "LimitSwitches",
        "LostSteps",
        "AtTarget",
        "Accepted",
        "Sequence",
    }
    for m in CODEC.messages:
        for s in m.dbc.signals:
            if s.name not in unitless:
                assert s.unit, f"{m.name}.{s.name} has no unit"


def test_safety_relevant_messages_carry_counter_and_crc() -> None:
    for m in CODEC.messages:
        attr = m.dbc.dbc.attributes.get("SafetyRelevant") if m.dbc.dbc else None
        safety = attr is not None and attr.value == 1
        if safety:
            assert m.counter == "Counter" and m.crc == "CRC" and m.crc_byte == 0, m.name
    for axis in SERVO_AXES:  # setpoints and status of every drive are protected
        side, joint = axis.split(".")
        node = (
            side.capitalize()
            + "Handle"
            + {"handle_x": "X", "handle_z": "Z", "handle_phi": "Phi"}[joint]
        )
        for kind in ("Setpoint", "Status"):
            spec = CODEC.spec(f"{node}_{kind}")
            assert spec.protected and spec.cycle_s == 0.005


def test_position_resolution_is_fine_enough() -> None:
    for m in CODEC.messages:
        if m.name.endswith(("_Setpoint", "_Status")) and "Handle" in m.name:
            assert m.signals["Position"].scale <= 1e-5  # 0.01 mm / 0.0006 deg


def test_bus_load_at_default_cycle_times_is_within_half_the_bitrate() -> None:
    assert total_load(CODEC) <= 0.50


def test_budget_command_prints_every_message(capsys: pytest.CaptureFixture[str]) -> None:
    assert budget_main([]) == 0
    out = capsys.readouterr().out
    for m in CODEC.messages:
        assert m.name in out
    assert "OK" in out and "%" in out
    assert budget_main(["--limit", "10"]) == 1


def test_generated_c_source_compiles(tmp_path: Path) -> None:
    gcc = shutil.which("gcc")
    if gcc is None:
        pytest.skip("gcc is not installed")
    res = subprocess.run(
        [sys.executable, "-m", "cantools", "generate_c_source", str(DBC), "-o", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode == 0, res.stderr
    src = tmp_path / "trainer.c"
    assert src.is_file() and (tmp_path / "trainer.h").is_file()
    res = subprocess.run(
        [
            gcc,
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-c",
            str(src),
            "-o",
            str(tmp_path / "trainer.o"),
        ],
        capture_output=True,
        text=True,
        timeout=60,
        cwd=tmp_path,
    )
    assert res.returncode == 0, res.stderr
