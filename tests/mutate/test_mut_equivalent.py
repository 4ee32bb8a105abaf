"""The reviewed equivalents file: checked by its schema, errors naming the file and line."""

from __future__ import annotations

from pathlib import Path

import pytest

from bench.errors import InputError
from bench.mutate.equivalent import default_path, load_equivalents

GOOD_ID = "reference.py:ReferenceController._still:const:0a1b2c"


def write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "equivalent.yaml"
    p.write_text(text, encoding="utf-8")
    return p


def test_the_shipped_file_is_valid() -> None:
    assert default_path().is_file()
    load_equivalents()  # raises on a bad entry


def test_entries_are_read_with_their_lines(tmp_path: Path) -> None:
    p = write(
        tmp_path, f"equivalent:\n  - id: {GOOD_ID}\n    reason: an epsilon below any sensor step\n"
    )
    eq = load_equivalents(p)
    assert eq[GOOD_ID].line == 2 and eq[GOOD_ID].reason == "an epsilon below any sensor step"


@pytest.mark.parametrize(
    ("text", "message", "line"),
    [
        ("equivalent:\n  - id: " + GOOD_ID + "\n", "missing key 'reason'", 2),
        ("equivalent:\n  - id: not-an-id\n    reason: because it is so\n", "does not match", 2),
        ("equivalent:\n  - id: " + GOOD_ID + "\n    reason: short\n", "short", 3),
        (
            f"equivalent:\n  - id: {GOOD_ID}\n    reason: the first reason\n"
            f"  - id: {GOOD_ID}\n    reason: the second reason\n",
            r"listed twice \(first on line 2\)",
            4,
        ),
        ("equivalnt: []\n", "unknown key 'equivalnt'; did you mean 'equivalent'?", 1),
    ],
)
def test_a_bad_file_names_the_file_line_and_problem(
    tmp_path: Path, text: str, message: str, line: int
) -> None:
    p = write(tmp_path, text)
    with pytest.raises(InputError, match=message) as err:
        load_equivalents(p)
    assert str(p) in str(err.value) and f":{line}" in str(err.value)


def test_a_missing_file_that_was_asked_for_is_an_error(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="file not found"):
        load_equivalents(tmp_path / "nope.yaml")
