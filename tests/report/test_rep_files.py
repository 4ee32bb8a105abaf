"""Record file names: unique, safe and bounded, inside the report directory, for any id; and
files written for the report are readable by everyone the umask allows (not 0600)."""

from __future__ import annotations

import os
import re
import stat
from pathlib import Path

import pytest

from bench.report.files import STEM_CHARS, atomic_write_text, file_stem

IDS = [
    "patient_sweep[patient=male_p95-speed=0.5]",
    "patient_sweep[patient=male_p95-speed=0.55]",
    "patient_sweep[patient=male_p95-speed=0.50]",
    ".",
    "..",
    "../../etc/passwd",
    "a/b",
    "x" * 5000,
    "x" * 4999 + "y",
    "évaluation[ü=1]",
    "",
    "con",
    "-rf",
]


def test_stems_are_unique_safe_and_bounded(tmp_path: Path) -> None:
    stems = [file_stem(i) for i in IDS]
    assert len(set(stems)) == len(IDS), "two ids never share a file"
    for s in stems:
        assert re.fullmatch(r"[A-Za-z0-9_=-]+-[0-9a-f]{8}", s), s
        assert len(s) <= STEM_CHARS + 9
        assert "." not in s, "no suffix can be cut off, no '..'"
        p = tmp_path / f"{s}.npz"
        assert p.resolve().parent == tmp_path.resolve()
        p.write_bytes(b"x")  # the file system takes it
    assert len(list(tmp_path.iterdir())) == len(IDS)


def test_the_speeds_of_patient_sweep_keep_their_own_records() -> None:
    a, b = (file_stem(f"patient_sweep[patient=male_p95-speed={v}]") for v in ("0.5", "0.55"))
    assert a.startswith("patient_sweep_patient=male_p95-speed=0_5-")
    assert b.startswith("patient_sweep_patient=male_p95-speed=0_55-")
    assert Path(a + ".npz").with_suffix(".json").name == a + ".json"


@pytest.mark.skipif(os.name != "posix", reason="file modes are POSIX")
def test_report_files_follow_the_umask_not_0600(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import bench.report.files as files

    monkeypatch.setattr(files, "_UMASK", 0o022)  # the usual umask (the process's is read once)
    p = atomic_write_text(tmp_path / "junit.xml", "<x/>")
    assert stat.S_IMODE(p.stat().st_mode) == 0o644
    monkeypatch.setattr(files, "_UMASK", 0o027)
    p = atomic_write_text(tmp_path / "a.png", "x")
    assert stat.S_IMODE(p.stat().st_mode) == 0o640
