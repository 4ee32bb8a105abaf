"""The requirements file: the shipped one is valid, a bad one is refused naming file, line, key."""

from __future__ import annotations

from pathlib import Path

import pytest

from bench.requirements import RequirementsError, load_requirements, requirement, shipped

SHIPPED = Path(__file__).resolve().parents[2] / "assets" / "requirements.yaml"


def test_the_shipped_file_is_valid_and_covers_every_area() -> None:
    reqs = shipped()
    areas = {r.id.split("-")[1] for r in reqs}
    assert {"SAFE", "ROM", "MOT", "SET", "BEND", "ACT", "PROT"} <= areas
    assert all(r.source and r.statement for r in reqs)


def test_limits_convert_to_si() -> None:
    assert requirement("REQ-SAFE-004").limit_si == pytest.approx(0.33)
    assert requirement("REQ-MOT-001").limit_si == pytest.approx(0.1 * 3.141592653589793 / 180)
    assert requirement("REQ-SAFE-008").nominal_si == 150.0


def test_an_unknown_id_names_the_nearest() -> None:
    with pytest.raises(RequirementsError, match="unknown requirement 'REQ-SAFE-04'; did you mean"):
        requirement("REQ-SAFE-04")


def _write(tmp_path: Path, old: str, new: str) -> Path:
    text = SHIPPED.read_text(encoding="utf-8")
    assert old in text
    p = tmp_path / "requirements.yaml"
    p.write_text(text.replace(old, new, 1), encoding="utf-8")
    return p


@pytest.mark.parametrize(
    ("old", "new", "says"),
    [
        ("id: REQ-SAFE-002", "id: REQ-SAFE-001", "duplicate id REQ-SAFE-001 (first at line"),
        ("    limit: 20\n", "    limit: .nan\n", "nan is not a finite number"),
        ("    limit: 20\n", "    limt: 20\n", "did you mean 'limit'"),
        ("    unit: ms\n", "    unit: fortnights\n", "unit"),
        ("id: REQ-SAFE-001", "id: SAFE-1", "does not match"),
    ],
)
def test_a_bad_file_names_its_line_and_key(tmp_path: Path, old: str, new: str, says: str) -> None:
    path = _write(tmp_path, old, new)
    with pytest.raises(RequirementsError) as exc:
        load_requirements(path)
    msg = str(exc.value)
    assert msg.startswith(f"{path}:") and says in msg, msg


def test_a_missing_file_is_named(tmp_path: Path) -> None:
    with pytest.raises(RequirementsError, match="requirements file not found"):
        load_requirements(tmp_path / "nope.yaml")
