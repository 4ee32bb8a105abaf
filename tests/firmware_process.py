"""`bench firmware` in a subprocess, for the cross-process tests."""

from __future__ import annotations

import subprocess
import sys
from types import TracebackType


class FirmwareProcess:
    """The reference controller standalone on ``bus``; always terminated on exit.

    The drive status deadline is 0.5 s instead of 50 ms: two processes and a bus server share
    this host with the rest of the test suite (the deadlines are tested on the virtual clock).
    """

    def __init__(self, bus: str, duration_s: float = 120.0) -> None:
        self.args = [sys.executable, "-m", "bench.cli", "firmware", "--bus", bus,
                     "--duration", str(duration_s), "--status-timeout-ms", "500"]  # fmt: skip
        self.output = ""
        self._proc: subprocess.Popen[str] | None = None

    def __enter__(self) -> FirmwareProcess:
        self._proc = subprocess.Popen(
            self.args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
        )
        return self

    def __exit__(
        self, et: type[BaseException] | None, ev: BaseException | None, tb: TracebackType | None
    ) -> None:
        if self._proc is None:
            return
        self._proc.terminate()
        try:
            self.output, _ = self._proc.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            self._proc.kill()
            self.output, _ = self._proc.communicate()
