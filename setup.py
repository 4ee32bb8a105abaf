"""Packages and the compiled hot path for setuptools (other metadata: pyproject.toml).

- bench/ plus the top-level assets/ folder, shipped as ``bench._assets``.
- The modules listed in ``bench/_compiled.py`` compiled with mypyc into one extension, when mypyc
  and a C compiler are there and ``BENCH_PURE`` is not set; otherwise they install as plain
  Python, which runs the same, about half as fast. The build writes the SHA-256 of each compiled
  source to ``bench/_compiled.json``, which ``import bench`` checks (see bench/_compiled.py).
"""

import json
import os
import runpy
import shutil
import sys
import sysconfig
from pathlib import Path

from setuptools import find_packages, setup
from setuptools.command.build_ext import build_ext
from setuptools.errors import CCompilerError, CompileError, ExecError, LinkError, PlatformError

HERE = Path(__file__).resolve().parent
compiled = runpy.run_path(str(HERE / "bench" / "_compiled.py"))
#: digests of the sources as mypyc read them (taken just before it does)
SOURCE_DIGESTS: dict[str, str] = {}


GROUP = compiled["GROUP"]  # the mypyc group: its shared library is <GROUP>__mypyc.<suffix>


def _clear(root: Path, keep: frozenset[str] | set[str]) -> None:
    """Remove from ``root`` (a source tree or a build folder) the digest file and every compiled
    bench module not in ``keep``; with nothing kept, the group's shared library too."""
    (root / "bench" / compiled["DIGEST_FILE"]).unlink(missing_ok=True)
    for module, path in compiled["extension_modules"](root).items():
        if module not in keep:
            path.unlink()
    if not keep:
        for path in root.glob(f"{GROUP}__mypyc.*"):
            path.unlink()


def _build_folders() -> list[Path]:
    return [p for p in (HERE / "build").glob("lib*") if p.is_dir()]


class BuildCompiled(build_ext):
    """build_ext that clears what earlier builds left, and writes the digests of the sources it
    compiled beside the package it built (and in the source tree for in-place builds)."""

    def run(self) -> None:
        keep = set(compiled["COMPILED"])
        in_tree = bool(self.inplace or getattr(self, "editable_mode", False))
        build_lib = Path(self.build_lib) if self.build_lib else None
        if build_lib is not None:
            _clear(build_lib, keep)
        if in_tree:
            _clear(HERE, keep)  # until this build finishes, nothing here counts as compiled
        try:
            super().run()
        except (CCompilerError, CompileError, LinkError, ExecError, PlatformError) as exc:
            # the C build failed: the sources install all the same, without half a build
            SOURCE_DIGESTS.clear()
            for root in (build_lib, HERE if in_tree else None):
                if root is not None:
                    _clear(root, set())
            print(f"bench: compiling the hot path failed ({exc}): it stays plain Python",
                  file=sys.stderr)  # fmt: skip
            return
        if not SOURCE_DIGESTS:
            return  # nothing compiled
        text = json.dumps(SOURCE_DIGESTS, indent=1, sort_keys=True) + "\n"
        for root in (build_lib, HERE if in_tree else None):
            if root is not None and (root / "bench").is_dir():
                (root / "bench" / compiled["DIGEST_FILE"]).write_text(text, encoding="utf-8")

    def get_outputs(self) -> list[str]:
        out = list(super().get_outputs())
        if self.build_lib and SOURCE_DIGESTS:
            out.append(str(Path(self.build_lib) / "bench" / compiled["DIGEST_FILE"]))
        return out


#: the setup.py commands that build code; the others (egg_info, dist_info, sdist: what pip runs
#: to read the metadata) need no compilation, and mypyc's type check is most of a build's time
BUILDS = {"build", "build_ext", "bdist_wheel", "editable_wheel", "install", "develop", "bdist_egg"}


def _plain(why: str) -> list:
    """No compiled hot path in this build: say why, and remove what earlier builds left where
    this one installs from (the build folder; the source tree for an in-place build)."""
    print(f"bench: {why}: the hot path stays plain Python", file=sys.stderr)
    in_tree = {"editable_wheel", "develop", "--inplace", "-i"}.intersection(sys.argv[1:])
    for root in [*_build_folders(), *([HERE] if in_tree else [])]:
        _clear(root, set())
    return []


def compiled_extensions() -> list:
    if not BUILDS.intersection(sys.argv[1:]):
        return []
    if os.environ.get(compiled["PURE_ENV"], "") not in ("", "0"):
        return _plain("BENCH_PURE is set")
    cc = (sysconfig.get_config_var("CC") or "cc").split()[0]
    if shutil.which(cc) is None:
        return _plain(f"no C compiler ({cc})")
    try:
        from mypyc.build import mypycify
    except ImportError:
        return _plain("mypyc is not installed")
    paths = [str(compiled["source_path"](m, HERE).relative_to(HERE)) for m in compiled["COMPILED"]]
    SOURCE_DIGESTS.update(compiled["digests"](HERE))
    # the build environment may lack the type stubs of the test extra: an ignore comment that is
    # needed with them must not stop the build without them
    flags = ["--no-warn-unused-ignores"]
    try:
        return mypycify([*flags, *paths], opt_level="3", group_name=GROUP)
    except (SystemExit, Exception) as exc:  # mypyc exits on a type error (a newer mypy, say)
        SOURCE_DIGESTS.clear()
        return _plain(f"mypyc could not compile it ({exc!r})")


setup(
    packages=[*find_packages(include=["bench", "bench.*"]), "bench._assets"],
    package_dir={"bench._assets": "assets"},
    ext_modules=compiled_extensions(),
    cmdclass={"build_ext": BuildCompiled},
)
