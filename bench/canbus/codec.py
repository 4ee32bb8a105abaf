"""Encode and decode the trainer's frames by message name, over a cantools database.

The codec is stateless and can be shared: it knows the DBC, which messages carry a rolling
counter and a CRC (the end-to-end, "E2E", signals), and checks every value against the DBC's
[min, max]. The per-endpoint state (the next counter to send, the last counter seen) lives in
:class:`E2EState`, owned by whoever sends or receives (a :class:`~bench.canbus.port.CanPort`).

E2E signals are found by name (``Counter`` and ``CRC`` by default) or named per message by a
protocol binding; the CRC must be one whole byte (see :mod:`bench.canbus.crc`).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

import can
import cantools
from cantools.database.can import Database
from cantools.database.can import Message as DbcMessage

from bench.canbus.bitlayout import IDENTITY, LINEAR, MessageLayout, layout_of
from bench.canbus.crc import e2e_crc
from bench.canbus.errors import (
    CodecError,
    CounterError,
    CrcError,
    DlcError,
    RangeError,
    UnknownFrameError,
    UnknownSignalError,
)
from bench.canbus.virtual import new_message
from bench.errors import BusError

log = logging.getLogger(__name__)

DEFAULT_COUNTER = "Counter"
DEFAULT_CRC = "CRC"
COUNTER_MODULO = 16


def default_dbc_path() -> Path:
    """The shipped protocol: the checkout's ``assets/trainer.dbc`` or the installed copy."""
    here = Path(__file__).resolve().parents[2] / "assets" / "trainer.dbc"
    if here.is_file():
        return here
    from importlib import resources

    return Path(str(resources.files("bench._assets").joinpath("trainer.dbc")))


@dataclass(frozen=True)
class E2ESignals:
    """Names of a message's rolling counter and CRC signals (None: the message has none)."""

    counter: str | None = DEFAULT_COUNTER
    crc: str | None = DEFAULT_CRC


@dataclass(frozen=True)
class SignalSpec:
    name: str
    minimum: float
    maximum: float
    scale: float
    unit: str
    choices: Mapping[int, str] | None

    def default(self) -> float:
        """The value sent for a signal nobody set: 0 clipped into [min, max]."""
        return min(max(0.0, self.minimum), self.maximum)

    def clip(self, value: float) -> float:
        return min(max(value, self.minimum), self.maximum)


@dataclass(frozen=True)
class TxSignal:
    """What :meth:`Codec.encode` needs of one signal with a fast-path layout."""

    lo: float  # the DBC's [minimum, maximum]
    hi: float
    start: int  # bit position, field mask, and the word with the field cleared
    mask: int
    keep: int
    raw_min: int
    raw_max: int
    kind: int  # IDENTITY, LINEAR or LINEAR_INT (bench.canbus.bitlayout)
    scale: float
    offset: float
    to_raw: Any  # the conversion's numeric_scaled_to_raw (LINEAR_INT)


@dataclass(frozen=True)
class MessageSpec:
    """What the bench needs to know about one DBC message."""

    name: str
    frame_id: int
    dlc: int
    cycle_s: float | None  # GenMsgCycleTime, None for event-only messages
    senders: tuple[str, ...]
    receivers: tuple[str, ...]
    signals: Mapping[str, SignalSpec]
    counter: str | None
    crc: str | None
    crc_byte: int | None
    comment: str
    dbc: DbcMessage
    #: the fast path (None: cantools encodes and decodes this message)
    layout: MessageLayout | None = None
    #: (signal, lowest, highest) accepted on receive, in DBC order (half a step of tolerance)
    rx_bounds: tuple[tuple[str, float, float], ...] = ()
    #: with a layout: signal -> what encode needs of it (None for the counter and the CRC)
    tx_table: dict[str, TxSignal | None] = field(default_factory=dict)
    #: signal -> (minimum, maximum, default), for clip
    clip_table: Mapping[str, tuple[float, float, float]] = field(default_factory=dict)

    @property
    def protected(self) -> bool:
        return self.crc is not None


@dataclass(frozen=True)
class Decoded:
    name: str
    values: dict[str, float]
    counter: int | None


class Codec:
    """The DBC as the bench uses it: encode/decode by name, E2E signals, strict ranges."""

    def __init__(
        self,
        dbc: str | Path | None = None,
        e2e: Mapping[str, E2ESignals] | None = None,
    ) -> None:
        self.path = str(dbc) if dbc is not None else str(default_dbc_path())
        self.db: Database = _load_db(self.path)
        overrides = dict(e2e or {})
        for name in overrides:
            if name not in {m.name for m in self.db.messages}:
                raise CodecError("unknown message in E2E configuration", name)
        self._by_name: dict[str, MessageSpec] = {}
        self._by_id: dict[int, MessageSpec] = {}
        for m in self.db.messages:
            spec = _spec(m, overrides.get(m.name))
            self._by_name[m.name] = spec
            self._by_id[m.frame_id] = spec

    # -- lookup ---------------------------------------------------------------------------
    @property
    def messages(self) -> list[MessageSpec]:
        return list(self._by_name.values())

    def spec(self, name: str) -> MessageSpec:
        try:
            return self._by_name[name]
        except KeyError:
            import difflib

            hint = difflib.get_close_matches(name, list(self._by_name), n=1)
            sugg = f"; did you mean '{hint[0]}'?" if hint else ""
            raise CodecError(f"no such message in {self.path}{sugg}", name) from None

    def by_id(self, frame_id: int) -> MessageSpec | None:
        return self._by_id.get(frame_id)

    @property
    def protocol_version(self) -> tuple[int, int, int]:
        """The DBC's ``ProtocolVersion`` attribute as (major, minor, patch)."""
        attrs = self.db.dbc.attributes if self.db.dbc is not None else {}
        text = attrs["ProtocolVersion"].value if "ProtocolVersion" in attrs else self.db.version
        parts = [int(p) for p in str(text or "0.0.0").split(".")[:3]]
        while len(parts) < 3:
            parts.append(0)
        return parts[0], parts[1], parts[2]

    # -- encode ---------------------------------------------------------------------------
    def encode(self, name: str, values: Mapping[str, Any], counter: int | None = None) -> bytes:
        """Payload of ``name``: values checked against the DBC, counter set, CRC computed.

        Signals not given are sent as 0 clipped into their range; a counter or CRC value in
        ``values`` is ignored (the counter comes from ``counter``, the CRC is computed).
        """
        spec = self._by_name.get(name) or self.spec(name)
        lay = spec.layout
        if lay is None:
            return self.encode_cantools(name, values, counter)
        word = lay.default_word
        if spec.counter is not None:
            sl = lay.by_name[spec.counter]
            raw = sl.raw((counter or 0) % COUNTER_MODULO)
            if not sl.raw_min <= raw <= sl.raw_max:
                return self.encode_cantools(name, values, counter)
            word = (word & ~(sl.mask << sl.start)) | ((raw & sl.mask) << sl.start)
        table = spec.tx_table
        for sig_name, value in values.items():
            if sig_name not in table:
                raise UnknownSignalError(
                    f"no such signal (signals: {', '.join(spec.signals)})", name, sig_name
                )
            entry = table[sig_name]
            if entry is None:  # the counter or the CRC: not the caller's to set
                continue
            v = float(value)
            if not math.isfinite(v) or not (entry.lo <= v <= entry.hi):
                sig = spec.signals[sig_name]
                raise RangeError(
                    f"value {value!r} out of range [{sig.minimum}, {sig.maximum}]"
                    f"{' ' + sig.unit if sig.unit else ''}",
                    name,
                    sig_name,
                )
            # the conversions of bench.canbus.bitlayout.SignalLayout.raw, inlined
            kind = entry.kind
            if kind == IDENTITY:
                raw = round(v)
            elif kind == LINEAR:
                raw = round((v - entry.offset) / entry.scale)
            else:
                raw = int(entry.to_raw(v))
            if not entry.raw_min <= raw <= entry.raw_max:  # cantools decides what happens to it
                return self.encode_cantools(name, values, counter)
            word = (word & entry.keep) | ((raw & entry.mask) << entry.start)
        payload = bytearray(word.to_bytes(lay.length, "little"))
        if spec.crc_byte is not None:
            payload[spec.crc_byte] = e2e_crc(spec.frame_id, payload, spec.crc_byte)
        return bytes(payload)

    def encode_cantools(
        self, name: str, values: Mapping[str, Any], counter: int | None = None
    ) -> bytes:
        """:meth:`encode` through cantools (the slow path, and the reference for the fast one)."""
        spec = self.spec(name)
        data: dict[str, float] = {}
        for sig_name, sig in spec.signals.items():
            if sig_name == spec.crc:
                data[sig_name] = 0
                continue
            if sig_name == spec.counter:
                data[sig_name] = (counter or 0) % COUNTER_MODULO
                continue
            data[sig_name] = sig.default()
        for sig_name, value in values.items():
            given = spec.signals.get(sig_name)
            if given is None:
                raise UnknownSignalError(
                    f"no such signal (signals: {', '.join(spec.signals)})", name, sig_name
                )
            sig = given
            if sig_name in (spec.crc, spec.counter):
                continue
            v = float(value)
            if not math.isfinite(v) or not (sig.minimum <= v <= sig.maximum):
                raise RangeError(
                    f"value {value!r} out of range [{sig.minimum}, {sig.maximum}]"
                    f"{' ' + sig.unit if sig.unit else ''}",
                    name,
                    sig_name,
                )
            data[sig_name] = v
        try:
            payload = bytearray(spec.dbc.encode(data, scaling=True, padding=False, strict=False))
        except Exception as exc:  # cantools raises several types; name the message
            raise CodecError(f"cannot encode: {exc}", name) from exc
        if spec.crc_byte is not None:
            payload[spec.crc_byte] = e2e_crc(spec.frame_id, payload, spec.crc_byte)
        return bytes(payload)

    def frame(
        self,
        name: str,
        values: Mapping[str, Any],
        counter: int | None = None,
        timestamp: float = 0.0,
    ) -> can.Message:
        """A ready-to-send :class:`can.Message` of ``name``."""
        spec = self._by_name.get(name) or self.spec(name)
        return new_message(spec.frame_id, self.encode(name, values, counter), timestamp)

    def clip(self, name: str, values: Mapping[str, Any]) -> dict[str, float]:
        """``values`` saturated into the DBC ranges (for a node reporting a measurement)."""
        spec = self._by_name.get(name) or self.spec(name)
        table = spec.clip_table
        out: dict[str, float] = {}
        for k, v in values.items():
            entry = table.get(k)
            if entry is None:
                raise UnknownSignalError("no such signal", name, k)
            fv = float(v)
            lo, hi, default = entry  # SignalSpec.clip and SignalSpec.default, inlined
            out[k] = min(max(fv, lo), hi) if math.isfinite(fv) else default
        return out

    # -- decode ---------------------------------------------------------------------------
    def decode(self, frame: int | str, data: bytes | bytearray) -> Decoded:
        """Check DLC, CRC and ranges of a received payload and return its physical values.

        ``frame`` is the frame id or the message name. The rolling counter is returned, not
        checked: that takes receiver state (:class:`E2EState`).
        """
        return self._decode(frame, data, fast=True)

    def decode_cantools(self, frame: int | str, data: bytes | bytearray) -> Decoded:
        """:meth:`decode` through cantools (the slow path, and the reference for the fast one)."""
        return self._decode(frame, data, fast=False)

    def _decode(self, frame: int | str, data: bytes | bytearray, fast: bool) -> Decoded:
        frame_id = self.spec(frame).frame_id if isinstance(frame, str) else frame
        spec = self._by_id.get(frame_id)
        if spec is None:
            raise UnknownFrameError(f"unknown frame id 0x{frame_id:03X}")
        if len(data) != spec.dlc:
            raise DlcError(f"DLC {len(data)} but the DBC says {spec.dlc}", spec.name)
        if spec.crc_byte is not None:
            want = e2e_crc(frame_id, data, spec.crc_byte)
            got = data[spec.crc_byte]
            if want != got:
                raise CrcError(f"CRC 0x{got:02X}, expected 0x{want:02X}", spec.name, spec.crc)
        lay = spec.layout
        if fast and lay is not None:
            values = lay.unpack(data)
        else:
            try:
                decoded: Any = spec.dbc.decode(bytes(data), decode_choices=False, scaling=True)
                values = decoded
            except Exception as exc:
                raise CodecError(f"cannot decode: {exc}", spec.name) from exc
        for sig_name, lo, hi in spec.rx_bounds:
            v = values[sig_name]
            if not (lo <= v <= hi):
                sig = spec.signals[sig_name]
                raise RangeError(
                    f"received value {v!r} out of range [{sig.minimum}, {sig.maximum}]",
                    spec.name,
                    sig_name,
                )
        counter = int(values[spec.counter]) if spec.counter is not None else None
        return Decoded(spec.name, values, counter)


class E2EState:
    """One endpoint's rolling counters: the next to send and the last accepted, per message."""

    def __init__(self) -> None:
        self._tx: dict[str, int] = {}
        self._rx: dict[str, int] = {}

    def next_tx(self, name: str) -> int:
        c = self._tx.get(name, -1) + 1
        c %= COUNTER_MODULO
        self._tx[name] = c
        return c

    def check_rx(self, name: str, counter: int | None) -> None:
        """Accept ``counter`` if it is the last one + 1 (or the first seen); else raise.

        A repeated value is a stale frame; a jump means frames were lost. Either way the
        receiver resynchronises on the value seen, so one bad frame costs one rejection.
        """
        if counter is None:
            return
        last = self._rx.get(name)
        self._rx[name] = counter
        if last is None:
            return
        if counter == last:
            raise CounterError(
                f"counter {counter} repeated (stale frame)", name, "counter_repeated"
            )
        want = (last + 1) % COUNTER_MODULO
        if counter != want:
            raise CounterError(
                f"counter {counter} skipped, expected {want}", name, "counter_skipped"
            )

    def seen_bad(self, name: str) -> None:
        """A frame of ``name`` arrived but failed another check (CRC, range, DLC).

        It used one counter value, so the expectation moves on by one: one corrupted frame is
        one rejection, not two (the next good frame would otherwise look like a skip).
        """
        last = self._rx.get(name)
        if last is not None:
            self._rx[name] = (last + 1) % COUNTER_MODULO

    def resync(self, name: str | None = None) -> None:
        """Forget the last counter seen (after a timeout: the next frame is accepted)."""
        if name is None:
            self._rx.clear()
        else:
            self._rx.pop(name, None)


@cache
def _load_db(path: str) -> Database:
    try:
        db = cantools.database.load_file(path, database_format="dbc", strict=True)
    except FileNotFoundError:
        raise BusError(f"{path}: DBC file not found") from None
    except Exception as exc:
        raise BusError(f"{path}: cannot load DBC: {exc}") from exc
    assert isinstance(db, Database)
    return db


def _spec(m: DbcMessage, e2e: E2ESignals | None) -> MessageSpec:
    names = {s.name for s in m.signals}
    if e2e is None:
        counter = DEFAULT_COUNTER if DEFAULT_COUNTER in names else None
        crc = DEFAULT_CRC if DEFAULT_CRC in names else None
    else:
        counter, crc = e2e.counter, e2e.crc
        for role, sig_name in (("counter", counter), ("CRC", crc)):
            if sig_name is not None and sig_name not in names:
                raise CodecError(f"E2E {role} signal not in the message", m.name, sig_name)
    signals: dict[str, SignalSpec] = {}
    for s in m.signals:
        lo = s.minimum if s.minimum is not None else _raw_limit(s, low=True)
        hi = s.maximum if s.maximum is not None else _raw_limit(s, low=False)
        signals[s.name] = SignalSpec(
            s.name,
            float(lo),
            float(hi),
            float(s.scale),
            s.unit or "",
            {int(k): str(v) for k, v in s.choices.items()} if s.choices else None,
        )
    crc_byte = None
    if crc is not None:
        sig = next(s for s in m.signals if s.name == crc)
        if sig.length != 8 or sig.start % 8 != 0 or sig.byte_order != "little_endian":
            raise CodecError("CRC signal must be one whole byte", m.name, crc)
        crc_byte = sig.start // 8
    if counter is not None:
        sig = next(s for s in m.signals if s.name == counter)
        if sig.length != 4 or sig.is_signed:
            raise CodecError("counter signal must be 4 bits unsigned", m.name, counter)
    cycle = m.cycle_time
    defaults: dict[str, float] = {n: sig.default() for n, sig in signals.items()}
    for n in (crc, counter):
        if n is not None:
            defaults[n] = 0
    bounds = tuple(
        (n, sig.minimum - 0.5 * abs(sig.scale), sig.maximum + 0.5 * abs(sig.scale))
        for n, sig in signals.items()
    )
    layout = layout_of(m, defaults)
    table: dict[str, TxSignal | None] = {}
    if layout is not None:
        for sl in layout.signals:
            spec_of = signals[sl.name]
            table[sl.name] = None if sl.name in (crc, counter) else TxSignal(
                spec_of.minimum, spec_of.maximum, sl.start, sl.mask, ~(sl.mask << sl.start),
                sl.raw_min, sl.raw_max, sl.kind, float(sl.scale), float(sl.offset), sl.to_raw,
            )  # fmt: skip
    return MessageSpec(
        name=m.name,
        frame_id=m.frame_id,
        dlc=m.length,
        cycle_s=cycle / 1000.0 if cycle else None,
        senders=tuple(m.senders),
        receivers=tuple(sorted({r for s in m.signals for r in s.receivers})),
        signals=signals,
        counter=counter,
        crc=crc,
        crc_byte=crc_byte,
        comment=str(m.comment or ""),
        dbc=m,
        layout=layout,
        rx_bounds=bounds,
        tx_table=table,
        clip_table={n: (sig.minimum, sig.maximum, sig.default()) for n, sig in signals.items()},
    )


def _raw_limit(s: Any, low: bool) -> float:
    if s.is_signed:
        raw = -(1 << (s.length - 1)) if low else (1 << (s.length - 1)) - 1
    else:
        raw = 0 if low else (1 << s.length) - 1
    return float(raw * s.scale + s.offset)


@cache
def default_codec() -> Codec:
    """The shipped protocol, loaded once."""
    return Codec()
