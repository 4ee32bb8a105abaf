"""The compiled hot path: which modules the build compiles with mypyc, and the guard around them.

Every simulated millisecond the bench polls the bus, runs the emulated nodes, steps the physics
and encodes the frames that are due; every control period the reference controller runs. That
loop is ordinary, type-checked Python. When the project is installed (``pip install .`` or
``pip install -e .``) and mypyc and a C compiler are at hand, ``setup.py`` compiles the modules
of :data:`COMPILED` into one extension (mypyc is part of mypy), which runs the closed loop about
twice as fast. Without a compiler, or with ``BENCH_PURE=1`` at install time, the same modules run
as plain Python: nothing else differs, and the results are the same bit for bit.

The build writes the SHA-256 of every compiled source next to the package
(:data:`DIGEST_FILE`). :func:`guard` (run by ``import bench``) compares them with the sources on
disk: a compiled module whose source was edited after the build would otherwise run the old code,
so then every module of the set loads from its source instead (all or none: compiled modules
call each other's compiled classes directly) and a warning says to reinstall. ``BENCH_PURE=1``
at run time loads the sources too. :func:`status` says which of these holds.
"""

from __future__ import annotations

import hashlib
import importlib.machinery
import importlib.util
import json
import os
import sys
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

#: the modules of the per-millisecond loop, compiled together (one mypyc group)
COMPILED: tuple[str, ...] = (
    "bench.canbus.binding",
    "bench.canbus.clock",
    "bench.canbus.codec",
    "bench.canbus.crc",
    "bench.canbus.faults",
    "bench.canbus.bitlayout",
    "bench.canbus.load",
    "bench.canbus.port",
    "bench.canbus.recorder",
    "bench.controller.config",
    "bench.controller.faulty",
    "bench.controller.geometry",
    "bench.controller.inputs",
    "bench.controller.limits",
    "bench.controller.monitor",
    "bench.controller.reference",
    "bench.controller.states",
    "bench.kinematics.session",
    "bench.kinematics.single",
    "bench.nodes.base",
    "bench.nodes.drive",
    "bench.nodes.force",
    "bench.nodes.hmi",
    "bench.nodes.host",
    "bench.nodes.safety",
    "bench.nodes.setup",
    "bench.nodes.stepper",
    "bench.plant.readings",
    "bench.plant.drives",
    "bench.plant.person",
    "bench.plant.params",
    "bench.plant.world",
    "bench.plant.stepping",
    "bench.plant.truth",
    "bench.plant.pybullet_plant",
    "bench.protocol.enums",
)
DIGEST_FILE = "_compiled.json"
#: the mypyc group: the compiled modules share the C library ``<GROUP>__mypyc``
GROUP = "bench_hotpath"
PURE_ENV = "BENCH_PURE"
_PACKAGE = Path(__file__).resolve().parent
_status = "pure Python (not compiled)"


def source_path(module: str, root: Path = _PACKAGE.parent) -> Path:
    return root.joinpath(*module.split(".")).with_suffix(".py")


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def digests(root: Path) -> dict[str, str]:
    """SHA-256 of each compiled module's source under ``root`` (the folder holding bench/)."""
    return {m: digest(source_path(m, root)) for m in COMPILED}


def _built(root: Path) -> dict[str, Any] | None:
    try:
        data = json.loads((root / "bench" / DIGEST_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def extension_modules(root: Path = _PACKAGE.parent) -> dict[str, Path]:
    """Module name -> compiled file, for every extension module under ``root``/bench."""
    suffixes = sorted(importlib.machinery.EXTENSION_SUFFIXES, key=len, reverse=True)
    out: dict[str, Path] = {}
    for path in (root / "bench").rglob("*"):
        sfx = next((x for x in suffixes if path.name.endswith(x)), None)
        if sfx is not None and path.name != sfx:
            rel = path.relative_to(root).with_name(path.name[: -len(sfx)])
            out[".".join(rel.parts)] = path
    return out


class _SourceFinder:
    """Loads the compiled set from the .py files (a meta path finder ahead of the default one)."""

    def __init__(self, modules: set[str]) -> None:
        self.modules = modules

    def find_spec(self, name: str, path: Any = None, target: Any = None) -> Any:
        if name not in self.modules:
            return None
        return importlib.util.spec_from_file_location(name, source_path(name))


@dataclass(frozen=True)
class Decision:
    """What :func:`decide` found: how the hot path runs, and what to tell the user."""

    compiled: bool
    status: str  # "compiled (mypyc)" or "pure Python (why)"
    warning: str = ""  # non-empty: the compiled modules are there but must not run
    sources: frozenset[str] = frozenset()  # modules to load from their .py files


def _importable(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except (ImportError, ValueError):
        return False


def decide(
    root: Path = _PACKAGE.parent,
    env: Mapping[str, str] = os.environ,
    importable: Callable[[str], bool] = _importable,
) -> Decision:
    """Whether the compiled modules under ``root``/bench may run (see the module docstring);
    ``importable`` says whether a top-level module can be imported (the group's library)."""
    found = extension_modules(root)
    if not found:
        return Decision(False, "pure Python (not compiled)")
    stray = sorted(m for m in found if m not in COMPILED)
    sources = frozenset(m for m in (*COMPILED, *found) if source_path(m, root).is_file())
    if env.get(PURE_ENV, "") not in ("", "0"):
        return Decision(False, f"pure Python ({PURE_ENV} is set)", "", sources)
    built = _built(root)
    what = ""
    if stray:
        what = f"{found[stray[0]].name} is not part of this build"
    elif not importable(f"{GROUP}__mypyc"):
        what = f"their shared library {GROUP}__mypyc cannot be imported"
    elif built is None:
        what = f"no {DIGEST_FILE} from the build"
    else:
        changed = [m for m in COMPILED if built.get(m) != _safe_digest(source_path(m, root))]
        if changed:
            first = source_path(changed[0], root).relative_to(root)
            more = f" and {len(changed) - 1} more" if len(changed) > 1 else ""
            what = f"sources changed since the build: {first}{more}"
    if not what:
        return Decision(True, "compiled (mypyc)")
    warning = (
        f"bench: the compiled modules do not match their sources ({what}); running them as "
        "plain Python, about half as fast. Reinstall (pip install -e .) to compile them again."
    )
    return Decision(False, f"pure Python ({what})", warning, sources)


def guard() -> None:
    """Decide, once, whether the compiled modules may run; if not, load their sources."""
    global _status
    d = decide()
    if d.warning:
        warnings.warn(d.warning, RuntimeWarning, stacklevel=2)
    if d.sources and not any(isinstance(f, _SourceFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, _SourceFinder(set(d.sources)))
    _status = d.status


def _safe_digest(path: Path) -> str | None:
    try:
        return digest(path)
    except OSError:
        return None


def status() -> str:
    """How the hot path runs: "compiled (mypyc)" or "pure Python (why)"."""
    return _status
