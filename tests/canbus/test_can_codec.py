"""Codec: round trips of every message, strict ranges, and the E2E checks on receive."""

from __future__ import annotations

import random

import pytest

from bench.canbus import (
    CodecError,
    CounterError,
    CrcError,
    DlcError,
    E2EState,
    RangeError,
    UnknownFrameError,
    crc8_j1850,
    default_codec,
    e2e_crc,
)
from bench.canbus.codec import MessageSpec, SignalSpec

CODEC = default_codec()
MESSAGES = [m.name for m in CODEC.messages]


def _random_value(rng: random.Random, sig: SignalSpec) -> float:
    if sig.choices:
        return float(rng.choice(sorted(sig.choices)))
    steps = round((sig.maximum - sig.minimum) / sig.scale)
    if sig.scale == 1 and float(sig.minimum).is_integer():
        return float(rng.randint(int(sig.minimum), int(sig.maximum)))
    # a value on the signal's grid, so the round trip is exact to rounding
    k = rng.randint(0, steps)
    return min(sig.maximum, max(sig.minimum, sig.minimum + k * sig.scale))


def _payload_signals(spec: MessageSpec) -> list[SignalSpec]:
    return [s for n, s in spec.signals.items() if n not in (spec.counter, spec.crc)]


def test_check_value_of_crc8_sae_j1850() -> None:
    assert crc8_j1850(b"123456789") == 0x4B  # the catalogued check value of CRC-8/SAE-J1850
    assert crc8_j1850(b"") == 0x00  # init 0xFF, xorout 0xFF


def test_e2e_crc_covers_the_frame_id() -> None:
    data = bytes([0, 1, 2, 3, 4, 5, 6, 7])
    assert e2e_crc(0x020, data, 0) != e2e_crc(0x021, data, 0)
    assert e2e_crc(0x020, data, 0) != e2e_crc(0x120, data, 0)  # high id byte counts too
    # the CRC byte itself does not enter the CRC
    assert e2e_crc(0x020, data, 0) == e2e_crc(0x020, bytes([0xAA]) + data[1:], 0)
    # id low byte, id high byte, then payload bytes 1..7 in order
    assert e2e_crc(0x123, data, 0) == crc8_j1850(bytes([0x23, 0x01]) + data[1:])


@pytest.mark.parametrize("name", MESSAGES)
def test_round_trip_with_random_in_range_values(name: str) -> None:
    spec = CODEC.spec(name)
    rng = random.Random(name)
    for i in range(40):
        values = {s.name: _random_value(rng, s) for s in _payload_signals(spec)}
        counter = i % 16 if spec.counter else None
        data = CODEC.encode(name, values, counter)
        assert len(data) == spec.dlc
        dec = CODEC.decode(spec.frame_id, data)
        assert dec.name == name
        assert CODEC.decode(name, data) == dec  # by name too
        if spec.counter:
            assert dec.counter == counter
        for k, v in values.items():
            assert dec.values[k] == pytest.approx(v, abs=spec.signals[k].scale / 2 + 1e-12), k


@pytest.mark.parametrize("name", MESSAGES)
def test_out_of_range_value_names_message_and_signal(name: str) -> None:
    spec = CODEC.spec(name)
    sig = _payload_signals(spec)[-1]
    for bad in (
        sig.maximum + max(sig.scale, 1e-3) * 10,
        sig.minimum - max(sig.scale, 1e-3) * 10,
        float("nan"),
    ):
        with pytest.raises(RangeError) as err:
            CODEC.encode(name, {sig.name: bad}, 0)
        assert err.value.message == name and err.value.signal == sig.name
        assert f"{name}.{sig.name}" in str(err.value)


def test_unknown_message_and_signal_are_named() -> None:
    with pytest.raises(CodecError, match="Setpont.*did you mean 'LeftHandleX_Setpoint'"):
        CODEC.encode("LeftHandleX_Setpont", {})
    with pytest.raises(CodecError, match=r"LeftHandleX_Setpoint\.Positon: no such signal"):
        CODEC.encode("LeftHandleX_Setpoint", {"Positon": 1.0})


def test_counter_and_crc_are_filled_by_the_codec() -> None:
    spec = CODEC.spec("LeftHandleX_Setpoint")
    a = CODEC.encode(spec.name, {"Position": 1.0, "CRC": 0, "Counter": 9}, counter=3)
    dec = CODEC.decode(spec.frame_id, a)
    assert dec.counter == 3
    assert a[0] == e2e_crc(spec.frame_id, a, 0)


def _frame(counter: int = 0) -> tuple[int, bytes]:
    spec = CODEC.spec("LeftHandleX_Setpoint")
    return spec.frame_id, CODEC.encode(spec.name, {"Command": 3, "Position": 1.25}, counter)


def test_corrupted_payload_is_detected() -> None:
    fid, data = _frame()
    bad = bytearray(data)
    bad[4] ^= 0x10  # one bit of the position
    with pytest.raises(CrcError, match="LeftHandleX_Setpoint.CRC"):
        CODEC.decode(fid, bytes(bad))


def test_wrong_crc_is_detected() -> None:
    fid, data = _frame()
    bad = bytes([data[0] ^ 0xFF]) + data[1:]
    with pytest.raises(CrcError) as err:
        CODEC.decode(fid, bad)
    assert err.value.kind == "crc"


def test_frame_under_another_id_fails_the_crc() -> None:
    _, data = _frame()
    with pytest.raises(CrcError):
        CODEC.decode(CODEC.spec("RightHandleX_Setpoint").frame_id, data)


def test_repeated_counter_is_detected() -> None:
    e2e = E2EState()
    name = "LeftHandleX_Setpoint"
    for c in (0, 1, 2):
        e2e.check_rx(name, CODEC.decode(*_frame(c)).counter)
    with pytest.raises(CounterError) as err:
        e2e.check_rx(name, CODEC.decode(*_frame(2)).counter)
    assert err.value.kind == "counter_repeated"
    assert "LeftHandleX_Setpoint" in str(err.value)
    e2e.check_rx(name, 3)  # the stream goes on


def test_skipped_counter_is_detected() -> None:
    e2e = E2EState()
    name = "LeftHandleX_Setpoint"
    e2e.check_rx(name, 14)
    e2e.check_rx(name, 15)
    e2e.check_rx(name, 0)  # wraps modulo 16
    with pytest.raises(CounterError) as err:
        e2e.check_rx(name, 2)
    assert err.value.kind == "counter_skipped"
    e2e.check_rx(name, 3)  # resynchronised on the value seen


def test_wrong_dlc_and_unknown_id() -> None:
    fid, data = _frame()
    with pytest.raises(DlcError, match="LeftHandleX_Setpoint"):
        CODEC.decode(fid, data[:6])
    with pytest.raises(UnknownFrameError, match="0x5AB"):
        CODEC.decode(0x5AB, data)


def test_out_of_range_raw_value_is_rejected_on_receive() -> None:
    spec = CODEC.spec("LeftHandleX_Setpoint")
    raw = bytearray(CODEC.encode(spec.name, {"Position": 1.0}, 0))
    raw[1] = (raw[1] & 0x0F) | (0xF << 4)  # Command = 15, beyond the table's 6
    raw[0] = e2e_crc(spec.frame_id, raw, 0)
    with pytest.raises(RangeError, match=r"LeftHandleX_Setpoint\.Command"):
        CODEC.decode(spec.frame_id, bytes(raw))


def test_clip_saturates_measurements() -> None:
    out = CODEC.clip("LeftHandleX_Status", {"Torque": 99.0, "Velocity": float("nan")})
    assert out["Torque"] == CODEC.spec("LeftHandleX_Status").signals["Torque"].maximum
    assert out["Velocity"] == 0.0


def test_protocol_version() -> None:
    assert CODEC.protocol_version == (1, 0, 0)
