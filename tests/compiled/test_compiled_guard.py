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
    d = C.decide(_tree(tmp_path), env={})
    assert d.compiled and d.status == "compiled (mypyc)" and not d.warning and not d.sources


def test_a_plain_install_is_plain_python_without_a_warning(tmp_path: Path) -> None:
    d = C.decide(_tree(tmp_path, compiled=False, digests=False), env={})
    assert not d.compiled and d.status == "pure Python (not compiled)" and not d.warning


def test_an_edited_source_loads_every_compiled_module_from_source(tmp_path: Path) -> None:
    root = _tree(tmp_path)
    C.source_path("bench.nodes.drive", root).write_text("# edited\n", encoding="utf-8")
    d = C.decide(root, env={})
    assert not d.compiled
    assert "sources changed since the build: bench/nodes/drive.py" in d.warning
    assert "pip install -e ." in d.warning
    assert d.sources == frozenset(C.COMPILED)  # all or none


def test_bench_pure_runs_the_sources_without_a_warning(tmp_path: Path) -> None:
    d = C.decide(_tree(tmp_path), env={C.PURE_ENV: "1"})
    assert not d.compiled and d.status == "pure Python (BENCH_PURE is set)" and not d.warning
    assert d.sources == frozenset(C.COMPILED)
    assert C.decide(_tree(tmp_path), env={C.PURE_ENV: "0"}).compiled


def test_a_module_compiled_by_an_earlier_build_is_refused(tmp_path: Path) -> None:
    root = _tree(tmp_path)
    old = root / "bench" / "plant" / "api.py"
    old.write_text("# not compiled any more\n", encoding="utf-8")
    old.with_name("api" + EXT).write_bytes(b"")
    d = C.decide(root, env={})
    assert not d.compiled and f"api{EXT} is not part of this build" in d.warning
    assert "bench.plant.api" in d.sources


def test_extensions_without_the_build_record_are_refused(tmp_path: Path) -> None:
    d = C.decide(_tree(tmp_path, digests=False), env={})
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
    else:
        pytest.skip(f"nothing to compare: this install runs {status}")
    a = (tmp_path / "default.log").read_text().splitlines()
    b = (tmp_path / "pure.log").read_text().splitlines()
    assert len(a) > 1000 and a == b
