"""The compiled hot path: the guard that keeps a stale build from running, and the proof that
compiled and plain-Python runs give the same frames."""

from __future__ import annotations

import importlib.machinery
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from bench import _compiled as C

EXT = importlib.machinery.EXTENSION_SUFFIXES[0]


def _yes(name: str) -> bool:
    return True


def _tree(tmp_path: Path, compiled: bool = True, digests: bool = True) -> Path:
    """A fake installed package: a source per compiled module, an extension beside each."""
    for m in C.COMPILED:
        src = C.source_path(m, tmp_path)
        src.parent.mkdir(parents=True, exist_ok=True)
        src.write_text(f"# {m}\n", encoding="utf-8")
        if compiled:
            src.with_name(src.stem + EXT).write_bytes(b"")
    if digests:
        (tmp_path / "bench" / C.DIGEST_FILE).write_text(json.dumps(C.digests(tmp_path)))
    return tmp_path


def test_a_build_whose_sources_are_unchanged_runs_compiled(tmp_path: Path) -> None:
    d = C.decide(_tree(tmp_path), env={}, importable=_yes)
    assert d.compiled and d.status == "compiled (mypyc)" and not d.warning and not d.sources


def test_a_plain_install_is_plain_python_without_a_warning(tmp_path: Path) -> None:
    d = C.decide(_tree(tmp_path, compiled=False, digests=False), env={}, importable=_yes)
    assert not d.compiled and d.status == "pure Python (not compiled)" and not d.warning


def test_an_edited_source_loads_every_compiled_module_from_source(tmp_path: Path) -> None:
    root = _tree(tmp_path)
    C.source_path("bench.nodes.drive", root).write_text("# edited\n", encoding="utf-8")
    d = C.decide(root, env={}, importable=_yes)
    assert not d.compiled
    assert "sources changed since the build: bench/nodes/drive.py" in d.warning
    assert "pip install -e ." in d.warning
    assert d.sources == frozenset(C.COMPILED)  # all or none


def test_bench_pure_runs_the_sources_without_a_warning(tmp_path: Path) -> None:
    d = C.decide(_tree(tmp_path), env={C.PURE_ENV: "1"})
    assert not d.compiled and d.status == "pure Python (BENCH_PURE is set)" and not d.warning
    assert d.sources == frozenset(C.COMPILED)
    assert C.decide(_tree(tmp_path), env={C.PURE_ENV: "0"}, importable=_yes).compiled


def test_a_module_compiled_by_an_earlier_build_is_refused(tmp_path: Path) -> None:
    root = _tree(tmp_path)
    old = root / "bench" / "plant" / "api.py"
    old.write_text("# not compiled any more\n", encoding="utf-8")
    old.with_name("api" + EXT).write_bytes(b"")
    d = C.decide(root, env={}, importable=_yes)
    assert not d.compiled and f"api{EXT} is not part of this build" in d.warning
    assert "bench.plant.api" in d.sources


def test_extensions_without_the_build_record_are_refused(tmp_path: Path) -> None:
    d = C.decide(_tree(tmp_path, digests=False), env={}, importable=_yes)
    assert not d.compiled and f"no {C.DIGEST_FILE} from the build" in d.warning


def test_compiled_modules_without_their_shared_library_are_refused(tmp_path: Path) -> None:
    d = C.decide(_tree(tmp_path), env={}, importable=lambda name: False)
    assert not d.compiled and f"shared library {C.GROUP}__mypyc cannot be imported" in d.warning


def test_a_malformed_build_record_is_refused(tmp_path: Path) -> None:
    root = _tree(tmp_path)
    (root / "bench" / C.DIGEST_FILE).write_text("{not json", encoding="utf-8")
    d = C.decide(root, env={}, importable=_yes)
    assert not d.compiled and f"no {C.DIGEST_FILE} from the build" in d.warning


SESSION = """
import sys
from bench import _compiled
from bench.controller.states import Command, Mode, State
from bench.rig import BenchRig
import bench.nodes.host as host
with BenchRig(log_path=sys.argv[1]) as rig:
    ctrl = rig.controller
    rig.run_until(lambda: ctrl.state is State.IDLE, 5.0, "boot")
    rig.send_hmi(Command.SETUP)
    rig.run_until(lambda: ctrl.state is State.READY, 60.0, "setup")
    rig.send_hmi(Command.START, mode=int(Mode.PASSIVE_ALTERNATING), repetitions=0)
    rig.run_for(1.0)
    rig.plant.set_estop(True)  # and the stop: safety node, drive faults, brakes, controller
    rig.run_for(0.3)
    rig.plant.set_estop(False)
    rig.run_for(0.3)
print(_compiled.status())
print(host.__file__)
"""


def _session(log: Path, pure: bool) -> list[str]:
    env = {k: v for k, v in os.environ.items() if k != C.PURE_ENV}
    if pure:
        env[C.PURE_ENV] = "1"
    out = subprocess.run(
        [sys.executable, "-c", SESSION, str(log)],
        env=env, capture_output=True, text=True, check=True, timeout=300,
    ).stdout  # fmt: skip
    return out.strip().splitlines()[-2:]


def test_compiled_and_plain_python_runs_give_the_same_can_log(tmp_path: Path) -> None:
    status, where = _session(tmp_path / "default.log", pure=False)
    pure_status, pure_where = _session(tmp_path / "pure.log", pure=True)
    assert pure_status == "pure Python (BENCH_PURE is set)" and pure_where.endswith(".py")
    if status.startswith("compiled"):
        assert not where.endswith(".py")
    elif os.environ.get("BENCH_REQUIRE_COMPILED"):
        pytest.fail(f"BENCH_REQUIRE_COMPILED is set but this install runs {status}")
    else:
        pytest.skip(f"nothing to compare: this install runs {status}")
    a = (tmp_path / "default.log").read_text().splitlines()
    b = (tmp_path / "pure.log").read_text().splitlines()
    assert len(a) > 1000 and a == b


def test_an_edited_source_of_a_compiled_install_runs_from_source_with_a_warning(
    tmp_path: Path,
) -> None:
    """The real guard, on a copy of this install with one compiled source edited."""
    import shutil

    import bench

    root = Path(bench.__file__).resolve().parents[1]
    if not C.decide().compiled:
        pytest.skip(f"this install runs {C.status()}")
    shutil.copytree(
        root / "bench", tmp_path / "bench", ignore=shutil.ignore_patterns("__pycache__")
    )
    for lib in root.glob(f"{C.GROUP}__mypyc.*"):
        shutil.copy2(lib, tmp_path / lib.name)
    assets = root / "assets"
    if assets.is_dir():  # a checkout: the device files are found beside bench/
        shutil.copytree(assets, tmp_path / "assets")
    src = tmp_path / "bench" / "nodes" / "drive.py"
    src.write_text(src.read_text(encoding="utf-8") + "\nEDITED = True\n", encoding="utf-8")
    code = (
        "import bench._compiled as c, bench.nodes.drive as d, bench.nodes.host as h; "
        "print(c.status()); print(d.EDITED, d.__file__.endswith('.py'), h.__file__.endswith('.py'))"
    )
    env = {k: v for k, v in os.environ.items() if k != C.PURE_ENV}
    env["PYTHONPATH"] = str(tmp_path)
    run = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, cwd=tmp_path,
        timeout=120,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    status, loaded = run.stdout.strip().splitlines()[-2:]
    assert status == "pure Python (sources changed since the build: bench/nodes/drive.py)"
    assert loaded == "True True True"  # the edit runs, and so does every other compiled module
    assert "RuntimeWarning" in run.stderr and "pip install -e ." in run.stderr
