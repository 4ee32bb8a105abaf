"""Builds for the C firmware tests: the example firmware and small deliberately broken ones.

Each is compiled once per test session into a temporary directory; a machine without a C
compiler (or without make) skips the tests that need them, saying so.
"""

from __future__ import annotations

import fcntl
import os
import shutil
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from bench.firmware.sil import include_dir

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "c_firmware"
FIXTURES = Path(__file__).parent / "fixtures"


def _compiler() -> str:
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        pytest.skip("no C compiler (gcc or cc) on PATH")
    return cc


@pytest.fixture(scope="session")
def example_build(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``make -C examples/c_firmware`` into a temporary build directory; that directory.

    One build for the whole session: the xdist workers share it, one at a time under a lock
    (the second finds it up to date).
    """
    _compiler()
    make = shutil.which("make")
    if make is None:
        pytest.skip("no make on PATH")
    shared = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        shared = shared.parent  # the session's directory, above each worker's
    out = shared / "c_firmware_build"
    with open(shared / "c_firmware_build.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        proc = subprocess.run(
            [make, "-C", str(EXAMPLE), f"BUILD={out}", f"PYTHON={sys.executable}"],
            capture_output=True,
            text=True,
            check=False,
        )
    assert proc.returncode == 0, (
        f"the example firmware does not build:\n{proc.stdout}\n{proc.stderr}"
    )
    return out


@pytest.fixture(scope="session")
def example_lib(example_build: Path) -> Path:
    return example_build / "libtrainer_fw.so"


BuildFixture = Callable[..., Path]


@pytest.fixture(scope="session")
def build_fixture(tmp_path_factory: pytest.TempPathFactory) -> BuildFixture:
    """``build_fixture(name, "-DFAULT=1", ...)``: tests/firmware/fixtures/crashing_fw.c built
    as a shared library with the given flags (cached by name)."""
    cc = _compiler()
    out = tmp_path_factory.mktemp("crashing")
    built: dict[str, Path] = {}

    def build(name: str, *flags: str) -> Path:
        if name in built:
            return built[name]
        lib = out / f"lib{name}.so"
        cmd = [cc, "-std=c99", "-shared", "-fPIC", "-g", "-O1", f"-I{include_dir()}", *flags,
               str(FIXTURES / "crashing_fw.c"), "-o", str(lib)]  # fmt: skip
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if proc.returncode != 0 and any("sanitize" in f for f in flags):
            pytest.skip(f"this compiler cannot build with {' '.join(flags)}: {proc.stderr[-300:]}")
        assert proc.returncode == 0, f"{' '.join(cmd)}\n{proc.stderr}"
        built[name] = lib
        return lib

    return build
