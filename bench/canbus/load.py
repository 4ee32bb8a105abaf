"""Frame lengths on the wire and a bus-load meter, both with worst-case bit stuffing.

A classic CAN data frame with ``n`` data bytes has ``g + 8n + 13`` bits before stuffing, of which
the ``g + 8n`` bits from SOF to the CRC are subject to stuffing (``g`` = 34 for 11-bit ids, 54 for
29-bit ids); the 13 others are CRC delimiter, ACK, EOF and the 3-bit intermission. Worst case one
stuff bit per 4 bits after the first: ``floor((g + 8n - 1) / 4)`` (Davis et al., "Controller Area
Network (CAN) schedulability analysis: refuted, revisited and revised", Real-Time Systems, 2007).
8 data bytes, 11-bit id: 135 bits, 135 us at 1 Mbit/s.
"""

from __future__ import annotations

from collections import deque

import can

DEFAULT_BITRATE = 1_000_000


def frame_bits(dlc: int, extended: bool = False) -> int:
    """Worst-case length on the wire in bits, including stuffing and intermission."""
    n = max(0, min(dlc, 8))
    g = 54 if extended else 34
    return g + 8 * n + 13 + (g + 8 * n - 1) // 4


#: frame_bits for 0-8 data bytes, [11-bit ids, 29-bit ids]
_BITS = tuple(tuple(frame_bits(n, ext) for n in range(9)) for ext in (False, True))


def message_bits(msg: can.Message) -> int:
    if msg.is_error_frame:
        return 14 + 8 + 3  # error flag (6-12 bits, superposed) + delimiter + intermission
    dlc = 0 if msg.is_remote_frame else len(msg.data)
    if 0 <= dlc <= 8:
        return _BITS[bool(msg.is_extended_id)][dlc]
    return frame_bits(dlc, msg.is_extended_id)


class BusLoadMeter:
    """Bus utilisation over a sliding window of bench time (worst-case stuffing)."""

    def __init__(self, bitrate: int = DEFAULT_BITRATE, window_s: float = 1.0) -> None:
        self.bitrate = bitrate
        self.window_s = window_s
        self._events: deque[tuple[float, int]] = deque()
        self._bits_in_window = 0
        self.total_bits = 0
        self.total_frames = 0
        self.first_s: float | None = None
        self.last_s: float | None = None

    def add(self, msg: can.Message, t_s: float) -> None:
        bits = message_bits(msg)
        self.total_bits += bits
        self.total_frames += 1
        if self.first_s is None:
            self.first_s = t_s
        self.last_s = t_s
        self._events.append((t_s, bits))
        self._bits_in_window += bits
        self._expire(t_s)

    def _expire(self, now_s: float) -> None:
        edge = now_s - self.window_s
        ev = self._events
        while ev and ev[0][0] <= edge:
            self._bits_in_window -= ev.popleft()[1]

    def load(self, now_s: float | None = None) -> float:
        """Fraction of the bitrate used over the last ``window_s`` (0.0 .. 1.0+)."""
        if now_s is not None:
            self._expire(now_s)
        return self._bits_in_window / (self.bitrate * self.window_s)

    def mean_load(self, duration_s: float) -> float:
        """Fraction of the bitrate used over a whole run of ``duration_s``."""
        return self.total_bits / (self.bitrate * duration_s) if duration_s > 0 else 0.0
