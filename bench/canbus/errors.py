"""Errors of the CAN layer, all under :class:`bench.errors.BusError`.

A frame that fails a check raises a :class:`FrameError` subclass whose ``kind`` is the counter
name the receiving side files it under (``crc``, ``counter_repeated``, ...); every message names
the CAN message and, where there is one, the signal at fault.
"""

from __future__ import annotations

from bench.errors import BusError


class CodecError(BusError):
    """A value could not be encoded, or a frame could not be decoded."""

    kind = "codec"

    def __init__(self, text: str, message: str | None = None, signal: str | None = None) -> None:
        self.message = message
        self.signal = signal
        where = message or ""
        if signal:
            where += f".{signal}"
        super().__init__(f"{where}: {text}" if where else text)


class RangeError(CodecError):
    """A signal value lies outside the DBC's [min, max] (or is not finite)."""

    kind = "range"


class UnknownSignalError(CodecError):
    kind = "unknown_signal"


class FrameError(CodecError):
    """A received frame failed a check; ``kind`` names the check."""

    kind = "frame"


class UnknownFrameError(FrameError):
    kind = "unknown_id"


class DlcError(FrameError):
    kind = "dlc"


class CrcError(FrameError):
    kind = "crc"


class CounterError(FrameError):
    """Rolling counter repeated (stale frame) or skipped (frames lost)."""

    def __init__(self, text: str, message: str, kind: str) -> None:
        super().__init__(text, message, "counter")
        self.kind = kind  # "counter_repeated" or "counter_skipped"
