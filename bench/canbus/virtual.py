"""python-can's in-process virtual bus with a cheaper copy per receiver.

:class:`VirtualBus` of python-can deep-copies every frame once per receiver (``copy.deepcopy``
through ``Message.__deepcopy__``): most of the cost of a frame on the in-process bus.
:class:`FastVirtualBus` is that same interface, on the same channel registry and queues, so it
talks to plain python-can ``virtual`` buses on the channel both ways; it only copies a frame
field by field (the payload into a new ``bytearray``, as deepcopy does) and reads its queue
without waiting when the caller does not want to wait.
"""

from __future__ import annotations

import queue
import time
from typing import Any

import can
from can.bus import LOG as _LOG
from can.interfaces.virtual import VirtualBus

#: the fields of a can.Message this module copies; any other python-can version: deepcopy
_FIELDS = frozenset({
    "timestamp", "arbitration_id", "is_extended_id", "is_remote_frame", "is_error_frame",
    "channel", "dlc", "data", "is_fd", "is_rx", "bitrate_switch", "error_state_indicator",
})  # fmt: skip
_FIELD_COPY = set(can.Message.__slots__) - {"__weakref__"} == _FIELDS


def copy_message(msg: can.Message, timestamp: float, channel: Any, is_rx: bool) -> can.Message:
    """What VirtualBus.send puts in a receiver's queue: a deep copy with the bus's fields set."""
    if not _FIELD_COPY:  # pragma: no cover - a python-can with other message fields
        from copy import deepcopy

        out = deepcopy(msg)
        out.timestamp, out.channel, out.is_rx = timestamp, channel, is_rx
        return out
    out = can.Message.__new__(can.Message)
    out.timestamp = timestamp
    out.arbitration_id = msg.arbitration_id
    out.is_extended_id = msg.is_extended_id
    out.is_remote_frame = msg.is_remote_frame
    out.is_error_frame = msg.is_error_frame
    out.channel = channel
    out.dlc = msg.dlc
    out.data = bytearray(msg.data)
    out.is_fd = msg.is_fd
    out.is_rx = is_rx
    out.bitrate_switch = msg.bitrate_switch
    out.error_state_indicator = msg.error_state_indicator
    return out


def new_message(frame_id: int, data: bytes, timestamp: float) -> can.Message:
    """``can.Message(arbitration_id=frame_id, data=data, is_extended_id=False,
    timestamp=timestamp)``, every other field at the constructor's default."""
    if not _FIELD_COPY:  # pragma: no cover - a python-can with other message fields
        return can.Message(
            arbitration_id=frame_id, data=data, is_extended_id=False, timestamp=timestamp
        )
    out = can.Message.__new__(can.Message)
    out.timestamp = timestamp
    out.arbitration_id = frame_id
    out.is_extended_id = False
    out.is_remote_frame = False
    out.is_error_frame = False
    out.channel = None
    out.data = bytearray(data)
    out.dlc = len(out.data)
    out.is_fd = False
    out.is_rx = True
    out.bitrate_switch = False
    out.error_state_indicator = False
    return out


class FastVirtualBus(VirtualBus):
    """python-can's ``virtual`` interface, one cheap copy per receiver (see the module doc)."""

    def send(self, msg: can.Message, timeout: float | None = None) -> None:
        self._check_if_open()
        timestamp = msg.timestamp if self.preserve_timestamps else time.time()
        own = self.queue
        channel = self.channel_id
        all_sent = True
        for bus_queue in self.channel:
            if bus_queue is own and not self.receive_own_messages:
                continue
            msg_copy = copy_message(msg, timestamp, channel, bus_queue is not own)
            if type(bus_queue) is queue.Queue and bus_queue.maxsize <= 0:
                with bus_queue.not_full:  # Queue.put of an unbounded queue, without its calls
                    bus_queue.queue.append(msg_copy)
                    bus_queue.unfinished_tasks += 1
                    bus_queue.not_empty.notify()
                continue
            try:
                bus_queue.put(msg_copy, block=True, timeout=timeout)
            except queue.Full:
                all_sent = False
        if not all_sent:
            raise can.CanOperationError("Could not send message to one or more recipients")

    def drain(self, limit: int) -> list[can.Message] | None:
        """Up to ``limit`` waiting frames at once, oldest first: what ``recv(timeout=0)`` until
        None would return, under one lock. None when that would not be the same (the bus has
        filters, or logs each frame received): then call recv."""
        if self._filters is not None or _LOG.isEnabledFor(self.RECV_LOGGING_LEVEL):
            return None
        self._check_if_open()
        q = self.queue
        if not q.queue:
            return []
        with q.mutex:
            items = q.queue
            n = min(len(items), limit)
            out = [items.popleft() for _ in range(n)]
            q.not_full.notify(n)
        return out

    def recv(self, timeout: float | None = None) -> can.Message | None:
        """As :meth:`can.BusABC.recv`; a non-blocking call on an unfiltered bus goes straight
        to the queue (no clock reads)."""
        if timeout == 0 and self._filters is None:
            msg, _ = self._recv_internal(0)
            if msg is not None and _LOG.isEnabledFor(self.RECV_LOGGING_LEVEL):
                _LOG.log(self.RECV_LOGGING_LEVEL, "Received: %s", msg)
            return msg
        return super().recv(timeout)

    def _recv_internal(self, timeout: float | None) -> tuple[can.Message | None, bool]:
        if timeout == 0:  # (a negative timeout goes on to the queue, which refuses it)
            self._check_if_open()
            q = self.queue
            if not q.queue:  # the queue's own deque: an empty one needs no lock
                return None, False
            try:
                return q.get_nowait(), False
            except queue.Empty:  # another thread was quicker
                return None, False
        return super()._recv_internal(timeout)
