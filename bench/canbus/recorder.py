"""Record every frame, timestamped in bench time, to a python-can log file.

The format follows the suffix, as in python-can's :class:`can.Logger`: ``.blf`` (Vector binary
logging), ``.asc`` (Vector ASCII), ``.log`` (candump -L). Files are flushed at every
:meth:`Recorder.flush` (the port calls it after every poll, the node host after every step),
so a crash loses nothing already received: python-can's readers read a BLF file up to its last
complete container even when its header was never finalised.

The ``.log`` format is written by :class:`CandumpWriter`, which gives the bytes python-can's
``CanutilsLogWriter`` writes, without a message copy and a text-file write per frame: lines are
kept until the next :meth:`Recorder.flush` and handed to the operating system in one write.
:attr:`Recorder.busy_s` counts the wall time spent writing (``bench perf scenario`` shows it).
"""

from __future__ import annotations

import logging
import time
from pathlib import Path
from types import TracebackType
from typing import Any

import can
from can.io.generic import MessageWriter

from bench.errors import BusError

log = logging.getLogger(__name__)

SUFFIXES = (".blf", ".asc", ".log")
#: python-can's CAN_ERR_FLAG | CAN_ERR_BUSERROR: the id candump writes for an error frame
ERROR_FRAME_ID = 0x20000000 | 0x00000080
#: python-can's CANFD_BRS and CANFD_ESI flags of a CAN FD frame
CANFD_BRS, CANFD_ESI = 0x01, 0x02


class CandumpWriter:
    """``candump -L`` lines, byte for byte as python-can's ``CanutilsLogWriter`` writes them
    (its timestamp rule included: a frame stamped before the first one gets the first one's)."""

    def __init__(self, path: Path, channel: str | int = 0) -> None:
        self.file = open(path, "wb", buffering=0)  # noqa: SIM115 (closed by stop())
        ch = str(channel)
        self.channel = f"can{ch}" if ch.isdigit() else ch
        self.first_s: float | None = None
        self._lines: list[str] = []

    def write(self, msg: can.Message, t_s: float, is_rx: bool) -> None:
        first = self.first_s
        if first is None:
            first = self.first_s = t_s or 0.0
        t = t_s if t_s >= first else first
        eol = " R\n" if is_rx else " T\n"
        if msg.is_error_frame:
            head = f"({t:f}) {self.channel} {ERROR_FRAME_ID:08X}#"
            eol = "\n"
        elif msg.is_extended_id:
            head = f"({t:f}) {self.channel} {msg.arbitration_id:08X}#"
        else:
            head = f"({t:f}) {self.channel} {msg.arbitration_id:03X}#"
        if msg.is_remote_frame:
            self._lines.append(f"{head}R{eol}")
            return
        if msg.is_fd:
            flags = (CANFD_BRS if msg.bitrate_switch else 0) | (
                CANFD_ESI if msg.error_state_indicator else 0
            )
            head = f"{head}#{flags:X}"
        self._lines.append(f"{head}{msg.data.hex().upper()}{eol}")

    def flush(self) -> None:
        if self._lines:
            data = "".join(self._lines).encode("ascii")
            self._lines = []
            self.file.write(data)

    def stop(self) -> None:
        try:
            self.flush()
        finally:
            self.file.close()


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
        self.busy_s = 0.0  # wall time spent writing the log
        self._dirty = False
        self._candump: CandumpWriter | None = None
        self._writer: MessageWriter | None = None
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            if self.path.suffix.lower() == ".log":
                self._candump = CandumpWriter(self.path, channel)
                return
            kwargs: dict[str, Any] = {}
            if self.path.suffix.lower() == ".blf":
                kwargs["compression_level"] = 1
            self._writer = can.Logger(self.path, **kwargs)
        except OSError as exc:
            raise BusError(f"{self.path}: cannot open log file: {exc}") from exc

    def record(self, msg: can.Message, t_s: float, is_rx: bool = True) -> None:
        """Write ``msg`` with timestamp ``t_s`` (bench time); ``msg`` itself is not modified."""
        t0 = time.perf_counter()
        cd = self._candump
        if cd is not None:
            cd.write(msg, t_s, is_rx)
            self.frames += 1
            self._dirty = True
            self.busy_s += time.perf_counter() - t0
            return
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
        finally:
            self.busy_s += time.perf_counter() - t0
        self.frames += 1
        self._dirty = True

    def _error(self, exc: Exception) -> None:
        self.errors += 1
        if self.errors <= 3:
            log.error("%s: cannot write the log: %s", self.path, exc)

    def flush(self) -> None:
        """Push everything recorded so far to the operating system."""
        if not self._dirty:
            return
        t0 = time.perf_counter()
        try:
            self._flush()
        finally:
            self.busy_s += time.perf_counter() - t0

    def _flush(self) -> None:
        cd = self._candump
        if cd is not None:
            try:
                cd.flush()
            except (OSError, ValueError) as exc:
                self._error(exc)
            self._dirty = False
            return
        w = self._writer
        if w is None:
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
        cd, self._candump = self._candump, None
        w, self._writer = self._writer, None
        try:
            if cd is not None:
                cd.stop()
        except (OSError, ValueError) as exc:
            self._error(exc)
        if w is not None:
            w.stop()
        if cd is not None or w is not None:
            log.debug("recorded %d frames to %s", self.frames, self.path)

    def __enter__(self) -> Recorder:
        return self

    def __exit__(
        self, et: type[BaseException] | None, ev: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
