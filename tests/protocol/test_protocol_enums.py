"""The protocol's enums are the DBC's value tables, word for word, and have no second home."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from bench.canbus import default_codec
from bench.protocol import DBC_TABLES
from bench.protocol.generate import member_name, render

ROOT = Path(__file__).resolve().parents[2]


def test_the_generated_module_matches_the_dbc() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "bench.protocol.generate", "--check"],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stdout + out.stderr


@pytest.mark.parametrize("enum_cls", list(DBC_TABLES), ids=lambda e: e.__name__)
def test_enum_matches_dbc_value_table(enum_cls: type) -> None:
    msg, sig = DBC_TABLES[enum_cls]
    choices = default_codec().spec(msg).signals[sig].choices
    assert choices is not None, f"{msg}.{sig} has no value table"
    ours = {int(m): m.name for m in enum_cls}  # type: ignore[attr-defined]
    assert ours == {k: member_name(v) for k, v in choices.items()}, f"{enum_cls.__name__}"


@pytest.mark.parametrize(
    ("text", "name"),
    [("EStopLatched", "ESTOP_LATCHED"), ("PassiveSync", "PASSIVE_SYNC"), ("E2E", "E2E"),
     ("NotReadyToSwitchOn", "NOT_READY_TO_SWITCH_ON")],
)  # fmt: skip
def test_member_names_follow_the_value_descriptions(text: str, name: str) -> None:
    assert member_name(text) == name


def test_a_dbc_whose_tables_disagree_is_refused(tmp_path: Path) -> None:
    dbc = (ROOT / "assets" / "trainer.dbc").read_text()
    bad = dbc.replace('VAL_ 24 Mode 4 "Active"', 'VAL_ 24 Mode 4 "Aktiv"')
    path = tmp_path / "bad.dbc"
    path.write_text(bad)
    with pytest.raises(ValueError, match="Controller_State.Mode differs from Hmi_SessionCommand"):
        render(path)


def test_no_module_defines_a_value_table_of_its_own() -> None:
    names = "|".join(e.__name__ for e in DBC_TABLES)
    pattern = re.compile(rf"^class ({names})\((enum\.)?IntEnum\)", re.MULTILINE)
    found = [
        str(p.relative_to(ROOT))
        for p in (ROOT / "bench").rglob("*.py")
        if p.name != "enums.py" and pattern.search(p.read_text(encoding="utf-8"))
    ]
    assert not found, f"value tables defined outside bench/protocol/enums.py: {found}"
