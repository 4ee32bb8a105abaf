"""Protocol binding: the shipped one, broken ones (file:line), and a firmware team's own DBC."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from bench.canbus import ROLES, BenchClock, CanPort, load_binding, open_bus
from bench.canbus.binding import default_binding_path
from bench.canbus.codec import default_dbc_path
from bench.errors import InputError

DEFAULT = default_binding_path().read_text(encoding="utf-8")


def _write(tmp_path: Path, text: str, dbc: Path | None = None) -> Path:
    dbc = dbc or default_dbc_path()
    text = text.replace("dbc: ../trainer.dbc", f"dbc: {dbc}")
    p = tmp_path / "binding.yaml"
    p.write_text(text, encoding="utf-8")
    return p


def _line_of(text: str, needle: str) -> int:
    return next(i for i, ln in enumerate(text.splitlines(), 1) if needle in ln)


def test_default_binding_binds_every_role() -> None:
    b = load_binding()
    assert set(b.roles) == set(ROLES)
    assert b.where("left.handle_x.setpoint.position") == ("LeftHandleX_Setpoint", "Position")


def test_unknown_role_names_file_and_line(tmp_path: Path) -> None:
    text = DEFAULT.replace("left.handle_x.setpoint.position:", "left.handle_x.setpoint.positon:")
    p = _write(tmp_path, text)
    with pytest.raises(InputError) as err:
        load_binding(p)
    line = _line_of(text, "setpoint.positon")
    assert err.value.path == str(p) and err.value.line == line
    assert "unknown role 'left.handle_x.setpoint.positon'" in str(err.value)
    assert "did you mean 'left.handle_x.setpoint.position'" in str(err.value)
    assert f"{p}:{line}:" in str(err.value)


def test_unknown_message_names_file_and_line(tmp_path: Path) -> None:
    text = DEFAULT.replace(
        "right.handle_z.status.torque: RightHandleZ_Status.Torque",
        "right.handle_z.status.torque: RightHandleZ_Statu.Torque",
    )
    p = _write(tmp_path, text)
    with pytest.raises(
        InputError, match=re.escape(f"{p}:{_line_of(text, 'RightHandleZ_Statu.')}:")
    ) as err:
        load_binding(p)
    assert "unknown message 'RightHandleZ_Statu'" in str(err.value)


def test_unknown_signal_names_file_and_line(tmp_path: Path) -> None:
    text = DEFAULT.replace("LeftHandleForce.Fz", "LeftHandleForce.Fy")
    p = _write(tmp_path, text)
    with pytest.raises(InputError) as err:
        load_binding(p)
    assert err.value.line == _line_of(text, "LeftHandleForce.Fy")
    assert "has no signal 'Fy'" in str(err.value)


def test_missing_required_role_and_schema_errors(tmp_path: Path) -> None:
    text = "\n".join(ln for ln in DEFAULT.splitlines() if "safety.status.estop_pressed" not in ln)
    with pytest.raises(InputError, match="required role 'safety.status.estop_pressed'"):
        load_binding(_write(tmp_path, text))
    text = DEFAULT.replace("name: default", "nmae: default")
    with pytest.raises(InputError, match="unknown key 'nmae'"):
        load_binding(_write(tmp_path, text))
    text = DEFAULT.replace("LeftHandleForce.Fz", "LeftHandleForce")
    line = _line_of(text, "fz: LeftHandleForce")
    with pytest.raises(InputError, match=re.escape(f":{line}: ") + ".*expected 'Message.Signal'"):
        load_binding(_write(tmp_path, text))


def test_binding_a_counter_is_refused(tmp_path: Path) -> None:
    text = DEFAULT.replace("LeftHandleX_Setpoint.TorqueLimit", "LeftHandleX_Setpoint.Counter")
    with pytest.raises(InputError, match="E2E counter"):
        load_binding(_write(tmp_path, text))


def test_a_firmware_teams_own_dbc_is_used_without_code_changes(tmp_path: Path) -> None:
    """Rename a message and its signals, plus the E2E signals, and bind them."""
    dbc = default_dbc_path().read_text(encoding="utf-8")
    dbc = dbc.replace("LeftHandleX_Setpoint", "DRV_L1_CMD")
    block = re.search(r"BO_ 32 DRV_L1_CMD:.*?\n\n", dbc, re.S)
    assert block is not None
    new_block = (
        block.group(0)
        .replace("SG_ Position ", "SG_ TargetPos ")
        .replace("SG_ Counter ", "SG_ AliveCtr ")
        .replace("SG_ CRC ", "SG_ Chk ")
    )
    dbc = dbc.replace(block.group(0), new_block)
    dbc = dbc.replace("CM_ SG_ 32 Position", "CM_ SG_ 32 TargetPos")
    dbc = dbc.replace("CM_ SG_ 32 Counter", "CM_ SG_ 32 AliveCtr").replace(
        "CM_ SG_ 32 CRC", "CM_ SG_ 32 Chk"
    )
    fw = tmp_path / "firmware.dbc"
    fw.write_text(dbc, encoding="utf-8")
    text = DEFAULT.replace("LeftHandleX_Setpoint.Position", "DRV_L1_CMD.TargetPos")
    text = text.replace("LeftHandleX_Setpoint.", "DRV_L1_CMD.")
    text = text.replace("roles:", "e2e:\n  DRV_L1_CMD: {counter: AliveCtr, crc: Chk}\nroles:")
    b = load_binding(_write(tmp_path, text, fw))
    assert b.where("left.handle_x.setpoint.position") == ("DRV_L1_CMD", "TargetPos")
    spec = b.codec.spec("DRV_L1_CMD")
    assert (spec.counter, spec.crc) == ("AliveCtr", "Chk")

    # and the emulated drive follows setpoints sent in the team's own message
    from bench.nodes import NodeHost
    from bench.testing import FakePlant

    clock = BenchClock()
    ch = f"virtual:fw-{tmp_path.name}"
    plant = FakePlant()
    with (
        NodeHost(open_bus(ch), plant, clock, b) as host,
        CanPort(open_bus(ch), b.codec, clock) as ctrl,
    ):
        for i in range(200):
            if i % 5 == 0:
                cmd = 1 if i < 20 else 3
                ctrl.send("DRV_L1_CMD", {"Command": cmd, "TargetPos": 1.3})
            host.step(0.001)
            ctrl.poll()
        assert host.port.stats.rejected_total == 0
    assert plant.read("left.handle_x").position == pytest.approx(1.3, abs=1e-3)
