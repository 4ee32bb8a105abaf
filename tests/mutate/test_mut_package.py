"""A mutant package: the controller sources loaded as ``bench_mutant_<n>``, imports rewritten,
whatever files the controller is split into."""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path

import pytest

from bench.mutate.discover import python_mutants_of
from bench.mutate.package import EXCLUDED, MutantPackage, controller_files, read_sources


def test_every_controller_file_but_the_faulty_variants_is_mutated() -> None:
    names = [p.name for p in controller_files()]
    assert "reference.py" in names and "states.py" in names
    assert not set(names) & EXCLUDED


def test_the_control_package_is_the_reference_loaded_as_plain_python() -> None:
    pkg = MutantPackage(0)
    try:
        pkg.load()
        ref = pkg.module("reference")
        states = pkg.module("states")
        assert ref.__name__ == "bench_mutant_0.reference"
        assert ref.State is states.State  # its imports point into the package
        assert not hasattr(ref, "__compiled__")
        assert ref.__file__ == "<bench_mutant_0>/reference.py"
        assert pkg.find("ReferenceController").__module__ == "bench_mutant_0.reference"
    finally:
        pkg.unload()
    assert "bench_mutant_0" not in sys.modules


def test_a_mutant_package_holds_the_mutated_source() -> None:
    m = next(m for m in python_mutants_of() if m.operator == "cmp" and m.file == "states.py")
    pkg = MutantPackage(m.index, m)
    try:
        lines = pkg.sources["states.py"].splitlines()
        assert m.mutated in " ".join(lines[m.line - 1].split())
        assert read_sources()["states.py"] != pkg.sources["states.py"]
        pkg.load()
    finally:
        pkg.unload()


def _split_controller(root: Path) -> None:
    """A controller split into modules with names the bench has never seen."""
    files = {
        "__init__.py": '"""A split controller."""\n',
        "limits.py": "LIMIT = 3\n\ndef over(x):\n    return x > LIMIT\n",
        "motion.py": textwrap.dedent(
            """
            from bench.controller.limits import over
            from bench.controller import limits as lim
            import bench.controller.limits as lim2

            class ReferenceController:
                def __init__(self, port, device):
                    self.port = port

                def check(self, x):
                    return over(x) and lim.LIMIT == lim2.LIMIT
            """
        ),
        "faulty.py": "raise RuntimeError('never loaded')\n",
    }
    for name, text in files.items():
        (root / name).write_text(text, encoding="utf-8")


def test_a_split_controller_is_discovered_and_rewritten(tmp_path: Path) -> None:
    _split_controller(tmp_path)
    assert [p.name for p in controller_files(tmp_path)] == ["limits.py", "motion.py"]
    ms = python_mutants_of(tmp_path)
    assert {m.file for m in ms} == {"limits.py", "motion.py"}
    flip = next(m for m in ms if m.file == "limits.py" and m.mutated == "x >= LIMIT")
    control = MutantPackage(0, sources=read_sources(tmp_path))
    mutant = MutantPackage(7, flip, sources=read_sources(tmp_path))
    try:
        ctrl0 = control.find("ReferenceController")(None, None)
        ctrl7 = mutant.find("ReferenceController")(None, None)
        assert (ctrl0.check(3), ctrl7.check(3)) == (False, True)
        assert ctrl7.check.__globals__["over"].__module__ == "bench_mutant_7.limits"
    finally:
        control.unload()
        mutant.unload()


def test_a_mutant_that_does_not_load_names_its_error(tmp_path: Path) -> None:
    (tmp_path / "__init__.py").write_text("", encoding="utf-8")
    (tmp_path / "a.py").write_text("X = [1, 2][1]\n", encoding="utf-8")
    m = next(m for m in python_mutants_of(tmp_path) if m.col == 11 and m.mutated == "2")
    pkg = MutantPackage(3, m, sources=read_sources(tmp_path))
    try:
        with pytest.raises(IndexError):
            pkg.load()
    finally:
        pkg.unload()


def test_a_later_package_of_the_same_number_replaces_the_earlier() -> None:
    ms = [m for m in python_mutants_of() if m.file == "states.py" and m.operator == "const"]
    first, second = MutantPackage(5, ms[0]), MutantPackage(5, ms[1])
    try:
        a = first.load()
        b = second.load()
        assert a is not b and second.module("states").__file__ == "<bench_mutant_5>/states.py"
        assert sys.modules["bench_mutant_5"] is b
    finally:
        second.unload()
