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


class BuildCompiled(build_ext):
    """build_ext that writes the digests of the sources it compiled beside the package."""

    def run(self) -> None:
        if self.build_lib:  # an earlier build's compiled modules that are no longer in the set
            for module, path in compiled["extension_modules"](Path(self.build_lib)).items():
                if module not in compiled["COMPILED"]:
                    path.unlink()
        try:
            super().run()
        except (CCompilerError, CompileError, LinkError, ExecError, PlatformError) as exc:
            # the C build failed: the sources are installed all the same, and without a digest
            # file the guard refuses whatever compiled modules may be lying about
            SOURCE_DIGESTS.clear()
            print(f"bench: compiling the hot path failed ({exc}): it stays plain Python",
                  file=sys.stderr)  # fmt: skip
            return
        if not SOURCE_DIGESTS:
            return  # nothing compiled
        text = json.dumps(SOURCE_DIGESTS, indent=1, sort_keys=True) + "\n"
        targets = {HERE / "bench"}  # editable and in-place builds use the source tree
        if self.build_lib:
            targets.add(Path(self.build_lib) / "bench")
        for folder in targets:
            if folder.is_dir():
                (folder / compiled["DIGEST_FILE"]).write_text(text, encoding="utf-8")

    def get_outputs(self) -> list[str]:
        out = list(super().get_outputs())
        if self.build_lib:
            out.append(str(Path(self.build_lib) / "bench" / compiled["DIGEST_FILE"]))
        return out


#: the setup.py commands that build code; the others (egg_info, dist_info, sdist: what pip runs
#: to read the metadata) need no compilation, and mypyc's type check is most of a build's time
BUILDS = {"build", "build_ext", "bdist_wheel", "editable_wheel", "install", "develop", "bdist_egg"}


def compiled_extensions() -> list:
    if not BUILDS.intersection(sys.argv[1:]):
        return []
    if os.environ.get(compiled["PURE_ENV"], "") not in ("", "0"):
        print("bench: BENCH_PURE is set: the hot path stays plain Python", file=sys.stderr)
        return []
    cc = (sysconfig.get_config_var("CC") or "cc").split()[0]
    if shutil.which(cc) is None:
        print(f"bench: no C compiler ({cc}): the hot path stays plain Python", file=sys.stderr)
        return []
    try:
        from mypyc.build import mypycify
    except ImportError:
        print("bench: mypyc is not installed: the hot path stays plain Python", file=sys.stderr)
        return []
    # drop what an earlier build left: its digests (until this build finishes, nothing counts
    # as compiled) and compiled modules that are no longer in the set (they would shadow their
    # sources)
    (HERE / "bench" / compiled["DIGEST_FILE"]).unlink(missing_ok=True)
    for module, path in compiled["extension_modules"](HERE).items():
        if module not in compiled["COMPILED"]:
            path.unlink()
    paths = [str(compiled["source_path"](m, HERE).relative_to(HERE)) for m in compiled["COMPILED"]]
    SOURCE_DIGESTS.update(compiled["digests"](HERE))
    # the build environment may lack the type stubs of the test extra: an ignore comment that is
    # needed with them must not stop the build without them
    flags = ["--no-warn-unused-ignores"]
    try:
        return mypycify([*flags, *paths], opt_level="3", group_name="bench_hotpath")
    except (SystemExit, Exception) as exc:  # mypyc exits on a type error (a newer mypy, say)
        SOURCE_DIGESTS.clear()
        print(f"bench: mypyc could not compile the hot path ({exc!r}): it stays plain Python",
              file=sys.stderr)  # fmt: skip
        return []


setup(
    packages=[*find_packages(include=["bench", "bench.*"]), "bench._assets"],
    package_dir={"bench._assets": "assets"},
    ext_modules=compiled_extensions(),
    cmdclass={"build_ext": BuildCompiled},
)
