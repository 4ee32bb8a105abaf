"""Files the bench writes from a single source (enums from the DBC, the scenario schema from the
step and check kinds, the safety matrix from its template): one command line for all of them.

    python -m MODULE           # rewrite the files
    python -m MODULE --check   # exit 1 when a file differs from its source (a test runs this)
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path


def main(
    argv: list[str] | None,
    prog: str,
    doc: str | None,
    files: Callable[[], dict[Path, str]],
    source: str,
    directory: Path | None = None,
) -> int:
    """Write or check ``files()``; with ``directory``, a file there that is not one of them is
    reported as stale."""
    ap = argparse.ArgumentParser(prog=prog, description=doc,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    ap.add_argument("--check", action="store_true", help="only compare; exit 1 when they differ")
    args = ap.parse_args(argv)
    want = files()
    if args.check:
        bad = [p for p, text in want.items()
               if not p.is_file() or p.read_text(encoding="utf-8") != text]  # fmt: skip
        stale = sorted(p for p in directory.glob("*.yaml") if p not in want) if directory else []
        for p in bad:
            print(f"{p.name}: differs from {source} (python -m {prog.split()[-1]})")
        for p in stale:
            print(f"{p.name}: not written from {source}")
        if not bad and not stale:
            print(f"{len(want)} file(s) match {source}")
        return 1 if bad or stale else 0
    for p, text in want.items():
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text, encoding="utf-8")
    print(f"wrote {len(want)} file(s) from {source}")
    return 0
