"""Record every frame, timestamped in bench time, to a python-can log file.

The format follows the suffix, as in python-can's :class:`can.Logger`: ``.blf`` (Vector binary
logging), ``.asc`` (Vector ASCII), ``.log`` (candump -L). Files are flushed at every
:meth:`Recorder.flush` (the port calls it after every poll, the node host after every step),
so a crash loses nothing already received: python-can's readers read a BLF file up to its last
complete container even when its header was never finalised.
"""

from __future__ import annotations

import logging
from pathlib import Path
from types import TracebackType
from typing import Any

import can
from can.io.generic import MessageWriter

from bench.errors import BusError

log = logging.getLogger(__name__)

SUFFIXES = (".blf", ".asc", ".log")


class Recorder:
    """A context manager writing frames; ``close()`` is idempotent."""

    def __init__(self, path: str | Path, channel: str | int = 0) -> None:
        self.path = Path(path)
        if self.path.suffix.lower() not in SUFFIXES:
            raise BusError(
                f"{self.path}: unsupported log format (use one of {', '.join(SUFFIXES)})"
            )
        self.channel = channel
        self.frames = 0
        self.errors = 0  # writes that failed (disk full...): logged, never raised into a node loop
        self._dirty = False
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            kwargs: dict[str, Any] = {}
            if self.path.suffix.lower() == ".blf":
                kwargs["compression_level"] = 1
            self._writer: MessageWriter | None = can.Logger(self.path, **kwargs)
        except OSError as exc:
            raise BusError(f"{self.path}: cannot open log file: {exc}") from exc

    def record(self, msg: can.Message, t_s: float, is_rx: bool = True) -> None:
        """Write ``msg`` with timestamp ``t_s`` (bench time); ``msg`` itself is not modified."""
        w = self._writer
        if w is None:
            return
        copy = can.Message(
            timestamp=t_s,
            arbitration_id=msg.arbitration_id,
            is_extended_id=msg.is_extended_id,
            is_remote_frame=msg.is_remote_frame,
            is_error_frame=msg.is_error_frame,
            dlc=msg.dlc,
            data=msg.data,
            is_rx=is_rx,
            channel=self.channel,
            check=False,
        )
        try:
            w.on_message_received(copy)
        except (OSError, ValueError) as exc:
            self._error(exc)
            return
        self.frames += 1
        self._dirty = True

    def _error(self, exc: Exception) -> None:
        self.errors += 1
        if self.errors <= 3:
            log.error("%s: cannot write the log: %s", self.path, exc)

    def flush(self) -> None:
        """Push everything recorded so far to the operating system."""
        w = self._writer
        if w is None or not self._dirty:
            return
        # BLFWriter keeps a container in memory until it is full; python-can has no public flush.
        try:
            flush_container = getattr(w, "_flush", None)
            if callable(flush_container):
                flush_container()
            f = getattr(w, "file", None)
            if f is not None and not f.closed:
                f.flush()
        except (OSError, ValueError) as exc:
            self._error(exc)
        self._dirty = False

    def close(self) -> None:
        w, self._writer = self._writer, None
        if w is not None:
            w.stop()
            log.debug("recorded %d frames to %s", self.frames, self.path)

    def __enter__(self) -> Recorder:
        return self

    def __exit__(
        self, et: type[BaseException] | None, ev: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
