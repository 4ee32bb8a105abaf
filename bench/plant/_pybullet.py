"""PyBullet, imported with its build-time banner silenced.

PyBullet's C module prints ``pybullet build time: ...`` on the process's stdout or stderr when
it is imported; a bench run's output is its verdicts, so the plant and the replay import
PyBullet from here (``from bench.plant._pybullet import pb``), with file descriptors 1 and 2
sent to /dev/null for the import only.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator


@contextlib.contextmanager
def quiet_fds(*fds: int) -> Iterator[None]:
    """Send what C code writes to ``fds`` to /dev/null while inside (Python's streams are
    flushed first so nothing of theirs is lost)."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(Exception):
            stream.flush()
    saved: list[tuple[int, int]] = []
    try:
        with open(os.devnull, "w") as null:
            for fd in fds:
                try:
                    saved.append((fd, os.dup(fd)))
                except OSError:
                    continue  # no such descriptor: nothing to silence
                os.dup2(null.fileno(), fd)
            yield
    finally:
        for fd, copy in saved:
            os.dup2(copy, fd)
            os.close(copy)


with quiet_fds(1, 2):
    import pybullet

pb = pybullet

__all__ = ["pb", "quiet_fds"]
