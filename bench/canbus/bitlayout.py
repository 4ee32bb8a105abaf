"""Precompiled bit layouts of DBC messages: the codec's fast path, built from cantools' signals.

cantools stays the source of truth: a :class:`MessageLayout` is derived from a cantools message
(start bit, length, sign, conversion of every signal) and packs or unpacks a payload with one
``int.from_bytes`` and shifts and masks, giving bit-identical payloads and identical decoded
values (same formulas, same ``int``/``float`` types). Messages it cannot express exactly
(multiplexed, container, big-endian or floating-point signals) get no layout and the codec
uses cantools for them; a raw value that does not fit its field also goes back to cantools, so
whatever cantools does with it (an error) is what the bench does.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from cantools.database.can import Message as DbcMessage
from cantools.database.conversion import (
    BaseConversion,
    IdentityConversion,
    LinearConversion,
    LinearIntegerConversion,
    NamedSignalConversion,
)

#: how a signal's physical value becomes its raw value (and back), as cantools computes it
IDENTITY = 0  # IdentityConversion: raw = round(v); v = raw
LINEAR = 1  # LinearConversion: raw = round((v - offset) / scale); v = raw * scale + offset
LINEAR_INT = 2  # LinearIntegerConversion: raw = its own numeric_scaled_to_raw(v); v as LINEAR


@dataclass(frozen=True)
class SignalLayout:
    name: str
    start: int
    mask: int  # (1 << length) - 1, not shifted
    sign_bit: int  # 1 << (length - 1) for a signed signal, else 0
    raw_min: int
    raw_max: int
    kind: int
    scale: Any  # the conversion's own scale and offset (int or float, as cantools keeps them)
    offset: Any
    to_raw: Any  # the conversion's numeric_scaled_to_raw (kind LINEAR_INT)

    def raw(self, value: float) -> int:
        """The raw value cantools would pack for the physical ``value``."""
        if self.kind == IDENTITY:
            return round(value)
        if self.kind == LINEAR:
            return round((value - self.offset) / self.scale)
        return int(self.to_raw(value))


@dataclass(frozen=True)
class RxField:
    """What :meth:`MessageLayout.unpack` needs of one signal (typed for the compiled path)."""

    name: str
    start: int
    mask: int
    sign_bit: int
    full: int  # sign_bit << 1
    kind: int
    scale_f: float  # scale and offset as floats, for LINEAR (whose values are floats anyway)
    offset_f: float
    scale: Any  # as cantools keeps them, for LINEAR_INT (whose values stay ints)
    offset: Any


class MessageLayout:
    """Pack and unpack one message's signals (all little-endian integers, no multiplexing)."""

    def __init__(self, message: DbcMessage, defaults: dict[str, float]) -> None:
        self.name = message.name
        self.length = message.length
        sigs = [_signal_layout(s) for s in message.signals]
        self.signals: tuple[SignalLayout, ...] = tuple(sigs)
        self.by_name: dict[str, SignalLayout] = {s.name: s for s in sigs}
        #: per signal, what decode needs
        self.unpack_table: tuple[RxField, ...] = tuple(
            RxField(
                s.name,
                s.start,
                s.mask,
                s.sign_bit,
                s.sign_bit << 1,
                s.kind,
                float(s.scale),
                float(s.offset),
                s.scale,
                s.offset,
            )  # fmt: skip
            for s in sigs
        )
        #: the payload of ``defaults`` (every signal given) as a little-endian integer
        word = 0
        for sl in sigs:
            raw = sl.raw(defaults[sl.name])
            if not sl.raw_min <= raw <= sl.raw_max:
                raise ValueError(f"{self.name}.{sl.name}: default does not fit its field")
            word |= (raw & sl.mask) << sl.start
        self.default_word = word

    def put(self, word: int, sig: SignalLayout, value: float) -> int | None:
        """``word`` with ``sig`` set to ``value``; None when the raw value does not fit."""
        raw = sig.raw(value)
        if not sig.raw_min <= raw <= sig.raw_max:
            return None
        return (word & ~(sig.mask << sig.start)) | ((raw & sig.mask) << sig.start)

    def unpack(self, data: bytes | bytearray) -> dict[str, float]:
        """Physical values of every signal, in DBC order, as cantools decodes them."""
        word = int.from_bytes(data, "little")
        out: dict[str, Any] = {}
        for f in self.unpack_table:
            raw = (word >> f.start) & f.mask
            if raw & f.sign_bit:
                raw -= f.full
            kind = f.kind
            if kind == IDENTITY:
                out[f.name] = raw
            elif kind == LINEAR:
                out[f.name] = raw * f.scale_f + f.offset_f
            else:
                out[f.name] = raw * f.scale + f.offset
        return out


def layout_of(message: DbcMessage, defaults: dict[str, float]) -> MessageLayout | None:
    """A layout for ``message``, or None when only cantools can encode it exactly."""
    if message.is_multiplexed() or message.is_container:
        return None
    for s in message.signals:
        if s.byte_order != "little_endian" or s.conversion.is_float or s.is_float:
            return None
        if s.start + s.length > 8 * message.length:
            return None
    try:
        layout = MessageLayout(message, defaults)
        # the defaults must come out as cantools packs them, or the message is not understood
        packed = message.encode(defaults, scaling=True, padding=False, strict=False)
    except Exception:  # a conversion or a value this layout does not know: cantools only
        return None
    return layout if int.from_bytes(packed, "little") == layout.default_word else None


def _signal_layout(s: Any) -> SignalLayout:
    """Raises ValueError for a conversion whose formulas this module does not repeat."""
    conv = s.conversion
    if isinstance(conv, NamedSignalConversion):
        # with decode_choices=False and a numeric value cantools uses the plain conversion
        conv = BaseConversion.factory(conv.scale, conv.offset, None, conv.is_float)
    if type(conv) is IdentityConversion:
        kind = IDENTITY
    elif type(conv) is LinearConversion:
        kind = LINEAR
    elif type(conv) is LinearIntegerConversion:
        kind = LINEAR_INT
    else:
        raise ValueError(f"{s.name}: conversion {type(conv).__name__} has no fast path")
    n = s.length
    if s.is_signed:
        raw_min, raw_max, sign_bit = -(1 << (n - 1)), (1 << (n - 1)) - 1, 1 << (n - 1)
    else:
        raw_min, raw_max, sign_bit = 0, (1 << n) - 1, 0
    return SignalLayout(
        name=s.name,
        start=s.start,
        mask=(1 << n) - 1,
        sign_bit=sign_bit,
        raw_min=raw_min,
        raw_max=raw_max,
        kind=kind,
        scale=conv.scale,
        offset=conv.offset,
        to_raw=conv.numeric_scaled_to_raw,
    )
