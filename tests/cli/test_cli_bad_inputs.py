"""Every row of the bad-input table (tests/cli/bad_inputs.py): the exit code, the message the
user reads, one line of it, and no traceback."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from bad_inputs import ASSETS, ROWS, Bad

from bench.cli import main


def test_the_table_is_long_and_its_ids_are_unique() -> None:
    ids = [r.id for r in ROWS]
    assert len(ids) == len(set(ids))
    assert len(ROWS) >= 150


@pytest.mark.parametrize("row", ROWS, ids=[r.id for r in ROWS])
def test_a_bad_input_gets_a_clear_error(
    row: Bad, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    for name, content in row.files.items():
        p = tmp_path / name
        p.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, bytes):
            p.write_bytes(content)
        else:
            p.write_text(content.replace("{assets}", str(ASSETS)), encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    try:
        rc = main(list(row.argv))
    except SystemExit as exc:  # argparse's own errors: usage and one line, exit 2
        rc = int(exc.code or 0)
    out = capsys.readouterr()
    text = out.err + out.out
    assert "Traceback" not in text, text
    assert row.fragment in text, text
    assert rc == row.rc, text
    said = [ln for ln in text.splitlines() if row.fragment in ln]
    assert said, f"the message is on one line: {text!r}"
    assert not any(tmp_path.glob("**/.*.tmp")), "no temporary file is left behind"
    assert os.getcwd() == str(tmp_path)
