"""The mutation build of a C firmware: preprocess, instrument every site, build once.

Each source is preprocessed (``cc -E`` with ``--cflags`` and the bench include directory),
its sites made switchable (:mod:`bench.mutate.c_ops`) and written under the same file name to a
source directory; the first file also gets the active-id variable, set from
``$BENCH_MUTANT_ID`` when the library is loaded (a constructor, so before ``bench_fw_init``; the
``sil:`` loader's child process inherits the worker's environment), and
``bench_mutation_set_active(id)`` for a host that loads the library itself. The user's build
command then builds the library from that directory: ``{src}`` is replaced by the source
directory, ``{out}`` by the output directory and ``{include}`` by the bench include directory.
"""

from __future__ import annotations

import os
import shlex
import shutil
import subprocess
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from bench.errors import InputError
from bench.mutate.c_ops import display_names, extern_decl, find_sites, instrument, runtime
from bench.mutate.model import Mutant, unique_ids
from bench.mutate.worker import C_ENV


@dataclass
class CBuild:
    root: Path  # the temporary directory holding src/ and out/
    library: Path
    mutants: list[Mutant]
    sources: dict[str, Path] = field(default_factory=dict)  # name -> instrumented file

    def cleanup(self) -> None:
        shutil.rmtree(self.root, ignore_errors=True)


def _compiler() -> list[str]:
    return shlex.split(os.environ.get("CC", "cc")) or ["cc"]


def preprocess(source: Path, cflags: str = "") -> bytes:
    """``cc -E`` of one source (line markers kept); InputError with the compiler's message."""
    from bench.firmware.sil import include_dir

    cmd = [*_compiler(), "-E", *shlex.split(cflags), f"-I{include_dir()}", str(source.resolve())]
    try:
        proc = subprocess.run(cmd, capture_output=True, check=False)
    except FileNotFoundError:
        raise InputError(f"no C compiler '{cmd[0]}' (set CC)", path=str(source)) from None
    if proc.returncode != 0:
        err = proc.stderr.decode("utf-8", "replace").strip().splitlines()
        raise InputError(f"cc -E failed: {err[0] if err else proc.returncode}", path=str(source))
    return proc.stdout


def build_mutation(
    sources: Sequence[Path],
    build_cmd: str,
    library_name: str,
    cflags: str = "",
    operators: frozenset[str] | None = None,
    workdir: Path | None = None,
    run: Callable[..., subprocess.CompletedProcess[bytes]] = subprocess.run,
) -> CBuild:
    """Preprocess, instrument and build; the library is ``{out}/library_name``."""
    paths = [Path(s) for s in sources]
    for p in paths:
        if not p.is_file():
            raise InputError("no such C source", path=str(p))
    names = display_names(paths)
    if len(set(names.values())) != len(names):
        raise InputError(
            "--c-sources: two sources share a file name: " + ", ".join(str(p) for p in paths)
        )
    root = Path(tempfile.mkdtemp(prefix="bench-mutate-", dir=workdir))
    src_dir, out_dir = root / "src", root / "out"
    src_dir.mkdir()
    out_dir.mkdir()
    try:
        units = []
        for p in paths:
            text = preprocess(p, cflags)
            sites, tree = find_sites(
                text, lambda f: names.get(str(Path(f).resolve()) if f else ""), operators
            )
            units.append((p, text, sites, tree))
        # number the sites across all files: the active id is one global
        all_sites = [s for _, _, sites, _ in units for s in sites]
        ids = unique_ids(s.mutant for s in all_sites)
        mutants = [m.numbered(i) for i, m in enumerate(ids, start=1)]
        written: dict[str, Path] = {}
        first = 1
        for k, (p, text, sites, tree) in enumerate(units):
            body = instrument(text, sites, tree, first)
            first += len(sites)
            head = runtime(len(mutants), C_ENV) if k == 0 else extern_decl()
            out = src_dir / p.name
            out.write_text(head + body, encoding="utf-8")
            written[p.name] = out
        _build(build_cmd, src_dir, out_dir, run)
        library = out_dir / library_name
        if not library.is_file():
            made = ", ".join(sorted(x.name for x in out_dir.iterdir())) or "nothing"
            raise InputError(f"--build made no {{out}}/{library_name} (it made: {made})")
        return CBuild(root, library, mutants, written)
    except BaseException:
        shutil.rmtree(root, ignore_errors=True)
        raise


def _build(
    cmd: str, src: Path, out: Path, run: Callable[..., subprocess.CompletedProcess[bytes]]
) -> None:
    from bench.firmware.sil import include_dir

    if "{src}" not in cmd or "{out}" not in cmd:
        raise InputError(
            f"--build {cmd!r}: write {{src}} and {{out}} where the mutated sources "
            "and the output directory go"
        )
    line = (
        cmd.replace("{src}", shlex.quote(str(src)))
        .replace("{out}", shlex.quote(str(out)))
        .replace("{include}", shlex.quote(str(include_dir())))
    )
    proc = run(line, shell=True, capture_output=True, check=False)
    if proc.returncode != 0:
        err = (proc.stderr or b"").decode("utf-8", "replace").strip().splitlines()
        tail = "; ".join(err[-3:]) if err else f"exit code {proc.returncode}"
        raise InputError(f"the mutation build failed: {line}: {tail}")
