"""Fault injection between the emulated nodes and the bus.

A fault is plain data, :class:`FaultSpec`, so scenario steps can build one from YAML::

    FaultSpec("drop", "LeftHandleX_Status", start_s=1.0, end_s=1.2)
    FaultSpec.from_dict({"kind": "silence", "node": "SafetyNode", "start_s": 2.0})

Kinds:

``drop``            the frame is not sent
``delay``           the frame is held back ``delay_s`` of bench time (order kept)
``duplicate``       the frame is sent ``1 + copies`` times
``corrupt``         payload byte ``byte`` (default: the last byte that is not the CRC) is XORed
                    with ``xor`` after the CRC was computed, so the receiver's CRC check fires
``freeze_counter``  the rolling counter stays at the first value seen in the window; the CRC is
                    recomputed, so only the counter check can catch it
``bad_crc``         the CRC byte is XORed with ``xor`` (default 0xFF)
``silence``         every frame sent by ``node`` (a DBC node name), or of ``message``, vanishes

``message`` None matches every message; ``every`` applies the fault to every n-th matching frame
only. ``direction`` "tx" acts on frames the bench's nodes send, "rx" on frames on their way to
the nodes (e.g. to drop the controller's setpoints).
"""

from __future__ import annotations

import heapq
import itertools
import logging
import math
from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, fields
from typing import Any

import can

from bench.canbus.codec import Codec
from bench.canbus.crc import e2e_crc
from bench.errors import InputError

log = logging.getLogger(__name__)

KINDS = ("drop", "delay", "duplicate", "corrupt", "freeze_counter", "bad_crc", "silence")
DIRECTIONS = ("tx", "rx")


@dataclass(frozen=True)
class FaultSpec:
    kind: str
    message: str | None = None
    start_s: float = 0.0
    end_s: float = math.inf
    node: str | None = None
    direction: str = "tx"
    delay_s: float = 0.0
    copies: int = 1
    byte: int | None = None
    xor: int | None = None
    every: int = 1

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise InputError(f"unknown fault kind '{self.kind}' (kinds: {', '.join(KINDS)})")
        if self.direction not in DIRECTIONS:
            raise InputError(f"fault direction must be 'tx' or 'rx', got '{self.direction}'")
        if self.end_s < self.start_s:
            raise InputError(f"fault {self.kind}: end_s {self.end_s} < start_s {self.start_s}")
        if self.kind == "silence" and self.node is None and self.message is None:
            raise InputError("fault silence: give the node (or a message) to silence")
        if self.kind == "delay" and self.delay_s <= 0:
            raise InputError("fault delay: delay_s must be > 0")
        if self.every < 1 or self.copies < 1:
            raise InputError(f"fault {self.kind}: every and copies must be >= 1")

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> FaultSpec:
        """From plain data (a scenario step); unknown keys are an error."""
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - names)
        if unknown:
            raise InputError(f"unknown fault key '{unknown[0]}' (keys: {', '.join(sorted(names))})")
        return cls(**dict(data))

    def active(self, t_s: float) -> bool:
        return self.start_s <= t_s < self.end_s


class FaultInjector:
    """Applies the active faults to frames; holds delayed frames until they are due."""

    def __init__(self, codec: Codec, faults: Iterable[FaultSpec] = ()) -> None:
        self.codec = codec
        self.faults: list[FaultSpec] = []
        self.applied: Counter[str] = Counter()
        self._matched: Counter[int] = Counter()
        self._frozen: dict[tuple[int, int], bytes] = {}
        self._delayed: dict[str, list[tuple[float, int, can.Message]]] = {"tx": [], "rx": []}
        self._seq = itertools.count()
        for f in faults:
            self.add(f)

    def add(self, fault: FaultSpec) -> FaultSpec:
        if fault.message is not None:
            self.codec.spec(fault.message)  # unknown message -> error naming it
        if fault.node is not None:
            nodes = {s for m in self.codec.messages for s in m.senders}
            if fault.node not in nodes:
                raise InputError(
                    f"fault {fault.kind}: unknown node '{fault.node}' "
                    f"(nodes: {', '.join(sorted(nodes))})"
                )
        self.faults.append(fault)
        return fault

    def remove(self, fault: FaultSpec) -> None:
        self.faults.remove(fault)

    def clear(self) -> None:
        self.faults.clear()
        self._frozen.clear()

    def _matches(self, f: FaultSpec, msg: can.Message, direction: str, t_s: float) -> bool:
        if f.direction != direction or not f.active(t_s):
            return False
        spec = self.codec.by_id(msg.arbitration_id)
        if f.message is not None and (spec is None or spec.name != f.message):
            return False
        return not (f.node is not None and (spec is None or f.node not in spec.senders))

    def process(self, msg: can.Message, t_s: float, direction: str = "tx") -> list[can.Message]:
        """The frames to pass on now in place of ``msg`` (none, one or several)."""
        if not self.faults:
            return [msg]
        out = [msg]
        for i, f in enumerate(self.faults):
            if not self._matches(f, msg, direction, t_s):
                continue
            self._matched[i] += 1
            if (self._matched[i] - 1) % f.every:
                continue
            self.applied[f.kind] += 1
            kind = f.kind
            if kind in ("drop", "silence"):
                return []
            if kind == "delay":
                heapq.heappush(self._delayed[direction], (t_s + f.delay_s, next(self._seq), msg))
                return []
            if kind == "duplicate":
                out = out + [_copy(out[0]) for _ in range(f.copies)]
            elif kind == "corrupt":
                out = [self._corrupt(m, f) for m in out]
            elif kind == "bad_crc":
                out = [self._bad_crc(m, f) for m in out]
            elif kind == "freeze_counter":
                out = [self._freeze(m, i) for m in out]
        return out

    def due(self, t_s: float, direction: str = "tx") -> list[can.Message]:
        """Delayed frames whose time has come, in the order they were held."""
        q = self._delayed[direction]
        out = []
        while q and q[0][0] <= t_s:
            out.append(heapq.heappop(q)[2])
        return out

    @property
    def pending(self) -> int:
        d = self._delayed
        return len(d["tx"]) + len(d["rx"])

    # -- payload surgery -----------------------------------------------------------------
    def _corrupt(self, msg: can.Message, f: FaultSpec) -> can.Message:
        data = bytearray(msg.data)
        if not data:
            return msg
        spec = self.codec.by_id(msg.arbitration_id)
        crc_byte = spec.crc_byte if spec is not None else None
        idx = f.byte
        if idx is None:
            idx = len(data) - 1
            if idx == crc_byte and idx > 0:
                idx -= 1
        idx %= len(data)
        data[idx] ^= f.xor if f.xor is not None else 0x01
        return _copy(msg, data)

    def _bad_crc(self, msg: can.Message, f: FaultSpec) -> can.Message:
        spec = self.codec.by_id(msg.arbitration_id)
        if spec is None or spec.crc_byte is None:
            return msg
        data = bytearray(msg.data)
        data[spec.crc_byte] ^= f.xor if f.xor is not None else 0xFF
        return _copy(msg, data)

    def _freeze(self, msg: can.Message, fault_index: int) -> can.Message:
        spec = self.codec.by_id(msg.arbitration_id)
        if spec is None or spec.counter is None:
            return msg
        sig = spec.dbc.get_signal_by_name(spec.counter)
        key = (fault_index, msg.arbitration_id)
        data = bytearray(msg.data)
        if key not in self._frozen:
            self._frozen[key] = bytes(data)
            return msg
        frozen_value = _get_bits(self._frozen[key], sig.start, sig.length)
        _set_bits(data, sig.start, sig.length, frozen_value)
        if spec.crc_byte is not None:
            data[spec.crc_byte] = e2e_crc(msg.arbitration_id, data, spec.crc_byte)
        return _copy(msg, data)


def _copy(msg: can.Message, data: bytes | bytearray | None = None) -> can.Message:
    return can.Message(
        timestamp=msg.timestamp,
        arbitration_id=msg.arbitration_id,
        is_extended_id=msg.is_extended_id,
        is_remote_frame=msg.is_remote_frame,
        is_error_frame=msg.is_error_frame,
        dlc=msg.dlc,
        data=bytes(msg.data if data is None else data),
        check=False,
    )


def _get_bits(data: bytes | bytearray, start: int, length: int) -> int:
    """Little-endian (Intel) bit field."""
    return (int.from_bytes(data, "little") >> start) & ((1 << length) - 1)


def _set_bits(data: bytearray, start: int, length: int, value: int) -> None:
    word = int.from_bytes(data, "little")
    mask = ((1 << length) - 1) << start
    word = (word & ~mask) | ((value << start) & mask)
    data[:] = word.to_bytes(len(data), "little")
