"""The codec's fast path (precompiled layouts) against cantools, for every message of the DBC.

Same payload bytes for random in-range values, same values (and types) for random payloads,
same exceptions (type and text) for everything either rejects.
"""

from __future__ import annotations

import math
import random
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from bench.canbus import Codec, default_codec, e2e_crc
from bench.canbus.codec import MessageSpec, SignalSpec

CODEC = default_codec()
MESSAGES = [m.name for m in CODEC.messages]


def _outcome(fn: Callable[..., Any], *args: Any) -> Any:
    """The result of ``fn(*args)``, or the exception's type and text."""
    try:
        out = fn(*args)
    except Exception as exc:
        return ("raised", type(exc), str(exc))
    if hasattr(out, "values"):  # Decoded: compare values with their order and types
        items = [(k, type(v), v) for k, v in out.values.items()]
        return ("decoded", out.name, out.counter, items)
    return ("ok", out)


def _in_range(rng: random.Random, sig: SignalSpec) -> float:
    r = rng.random()
    if r < 0.1:
        return sig.minimum
    if r < 0.2:
        return sig.maximum
    if r < 0.3 and sig.minimum <= 0.0 <= sig.maximum:
        return 0.0
    if r < 0.6:  # on the signal's grid
        k = rng.randint(0, round((sig.maximum - sig.minimum) / sig.scale))
        return min(sig.maximum, max(sig.minimum, sig.minimum + k * sig.scale))
    return rng.uniform(sig.minimum, sig.maximum)  # between grid points: rounding matters


def _payload(spec: MessageSpec) -> list[SignalSpec]:
    return [s for n, s in spec.signals.items() if n not in (spec.counter, spec.crc)]


def test_every_message_of_the_shipped_dbc_has_a_fast_path() -> None:
    assert [m.name for m in CODEC.messages if m.layout is None] == []


@pytest.mark.parametrize("name", MESSAGES)
def test_encode_matches_cantools_on_random_in_range_values(name: str) -> None:
    spec = CODEC.spec(name)
    rng = random.Random(name)
    for _ in range(400):
        sigs = _payload(spec)
        chosen = rng.sample(sigs, rng.randint(0, len(sigs)))  # missing ones take the default
        values: dict[str, Any] = {s.name: _in_range(rng, s) for s in chosen}
        if rng.random() < 0.2:  # ints and bools are numbers too
            values = {k: int(v) if float(v).is_integer() else v for k, v in values.items()}
        if spec.counter is not None and rng.random() < 0.2:
            values[spec.counter] = 3  # ignored
        counter = rng.choice([None, 0, 5, 15, 16, 37, -1])
        fast = _outcome(CODEC.encode, name, values, counter)
        slow = _outcome(CODEC.encode_cantools, name, values, counter)
        assert fast == slow, (name, values, counter)
        assert fast[0] == "ok"


@pytest.mark.parametrize("name", MESSAGES)
def test_encode_rejects_like_cantools(name: str) -> None:
    spec = CODEC.spec(name)
    rng = random.Random("bad" + name)
    for _ in range(200):
        sigs = _payload(spec)
        values: dict[str, Any] = {s.name: _in_range(rng, s) for s in sigs}
        bad = rng.choice(sigs)
        span = bad.maximum - bad.minimum or 1.0
        values[bad.name] = rng.choice(
            [
                bad.maximum + rng.uniform(1e-9, span),
                bad.minimum - rng.uniform(1e-9, span),
                math.nan,
                math.inf,
                -math.inf,
            ]
        )
        if rng.random() < 0.2:
            values["NoSuchSignal"] = 1.0
        items = list(values.items())
        rng.shuffle(items)  # the first bad value in the caller's order is the one named
        given = dict(items)
        fast = _outcome(CODEC.encode, name, given)
        slow = _outcome(CODEC.encode_cantools, name, given)
        assert fast == slow
        assert fast[0] == "raised"


def _fix_crc(spec: MessageSpec, data: bytearray) -> bytearray:
    if spec.crc_byte is not None:
        data[spec.crc_byte] = e2e_crc(spec.frame_id, data, spec.crc_byte)
    return data


@pytest.mark.parametrize("name", MESSAGES)
def test_decode_matches_cantools_on_random_payloads(name: str) -> None:
    spec = CODEC.spec(name)
    rng = random.Random("rx" + name)
    kinds = set()
    for i in range(600):
        data = bytearray(rng.randbytes(spec.dlc))
        if i % 4:  # mostly a good CRC, so the range checks are reached
            data = _fix_crc(spec, data)
        if i % 50 == 7:
            data = data + b"\x00" if rng.random() < 0.5 else data[:-1]
        ident: int | str = name if i % 2 else spec.frame_id
        fast = _outcome(CODEC.decode, ident, data)
        slow = _outcome(CODEC.decode_cantools, ident, data)
        assert fast == slow, (name, data.hex())
        kinds.add(fast[0] if fast[0] == "decoded" else fast[1].__name__)
    assert "DlcError" in kinds
    if not _fields_within_ranges(spec):
        assert "RangeError" in kinds  # a field holds more than the range: garbage is caught


def _fields_within_ranges(spec: MessageSpec) -> bool:
    assert spec.layout is not None
    for sl in spec.layout.signals:
        sig = spec.signals[sl.name]
        tol = 0.5 * abs(sig.scale)
        lo, hi = sl.raw_min * sig.scale, sl.raw_max * sig.scale  # offsets are 0 in this DBC
        if lo < sig.minimum - tol or hi > sig.maximum + tol:
            return False
    return True


@pytest.mark.parametrize("name", MESSAGES)
def test_round_trip_of_what_the_fast_path_encodes(name: str) -> None:
    spec = CODEC.spec(name)
    rng = random.Random("rt" + name)
    for _ in range(100):
        values = {s.name: _in_range(rng, s) for s in _payload(spec)}
        data = CODEC.encode(name, values, 9)
        assert _outcome(CODEC.decode, name, data) == _outcome(CODEC.decode_cantools, name, data)


DBC_ODD = """VERSION "1.0.0"

NS_ :

BS_:

BU_: A B

BO_ 256 Mixed: 8 A
 SG_ Big : 7|16@0+ (0.5,0) [0|1000] "" B
 SG_ Little : 24|8@1- (1,0) [-100|100] "" B

BO_ 257 Floaty: 8 A
 SG_ F : 0|32@1- (1,0) [-1000|1000] "" B

BO_ 258 Wide: 2 A
 SG_ W : 0|8@1+ (2,10) [10|1000] "" B
 SG_ L : 8|8@1+ (0.25,-5) [-5|100] "" B

SIG_VALTYPE_ 257 F : 1;
"""


def test_messages_without_a_layout_use_cantools(tmp_path: Path) -> None:
    dbc = tmp_path / "odd.dbc"
    dbc.write_text(DBC_ODD)
    codec = Codec(dbc)
    assert codec.spec("Mixed").layout is None  # a big-endian signal
    assert codec.spec("Floaty").layout is None  # an IEEE float signal
    assert codec.spec("Wide").layout is not None  # integer scale and offset, little-endian
    rng = random.Random(7)
    for name in ("Mixed", "Floaty", "Wide"):
        spec = codec.spec(name)
        for _ in range(300):
            values = {n: rng.uniform(s.minimum - 50, s.maximum + 50)
                      for n, s in spec.signals.items()}  # fmt: skip
            assert _outcome(codec.encode, name, values) == _outcome(
                codec.encode_cantools, name, values)  # fmt: skip
            data = rng.randbytes(spec.dlc)
            assert _outcome(codec.decode, name, data) == _outcome(
                codec.decode_cantools, name, data)  # fmt: skip


def test_a_raw_value_outside_its_field_goes_to_cantools(tmp_path: Path) -> None:
    """W's range [10, 1000] needs raw values up to 495 in an 8-bit field: cantools decides."""
    dbc = tmp_path / "odd.dbc"
    dbc.write_text(DBC_ODD)
    codec = Codec(dbc)
    for v in (10.0, 11.0, 520.0, 520.9, 521.0, 999.0, 1000.0):
        fast = _outcome(codec.encode, "Wide", {"W": v})
        assert fast == _outcome(codec.encode_cantools, "Wide", {"W": v})


def _e2e_crc_by_definition(frame_id: int, payload: bytes, crc_byte: int) -> int:
    from bench.canbus.crc import TABLE

    crc = TABLE[0xFF ^ (frame_id & 0xFF)]
    crc = TABLE[crc ^ ((frame_id >> 8) & 0xFF)]
    for i, b in enumerate(payload):
        if i != crc_byte:
            crc = TABLE[crc ^ b]
    return crc ^ 0xFF


def test_e2e_crc_skips_exactly_the_crc_byte() -> None:
    rng = random.Random(5)
    for _ in range(5000):
        data = rng.randbytes(rng.randint(0, 9))
        crc_byte, frame_id = rng.randint(-2, 10), rng.randint(0, 0x7FF)
        want = _e2e_crc_by_definition(frame_id, data, crc_byte)
        assert e2e_crc(frame_id, data, crc_byte) == want
        assert e2e_crc(frame_id, bytearray(data), crc_byte) == want
