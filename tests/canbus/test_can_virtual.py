"""FastVirtualBus: python-can's virtual interface, same frames, cheaper copies, same channels."""

from __future__ import annotations

import threading
import time
from typing import Any

import can
import pytest
from can.interfaces.virtual import VirtualBus

from bench.canbus import open_bus
from bench.canbus.virtual import FastVirtualBus, copy_message

FIELDS = sorted(set(can.Message.__slots__) - {"__weakref__"})


def _fields(msg: can.Message) -> dict[str, Any]:
    return {f: getattr(msg, f) for f in FIELDS}


def _frames() -> list[can.Message]:
    return [
        can.Message(arbitration_id=0x123, data=b"\x01\x02", is_extended_id=False, timestamp=1.5),
        can.Message(arbitration_id=0x1ABCDEF0, data=bytes(range(8)), timestamp=2.25),
        can.Message(arbitration_id=0x10, is_remote_frame=True, dlc=4, is_extended_id=False),
        can.Message(is_error_frame=True, timestamp=3.0),
        can.Message(arbitration_id=0x7FF, data=bytes(range(64)), is_fd=True, bitrate_switch=True,
                    error_state_indicator=True, is_extended_id=False, channel="x"),
    ]  # fmt: skip


def test_the_virtual_spec_opens_a_python_can_virtual_bus(channel: str) -> None:
    with open_bus(f"virtual:{channel}") as bus, open_bus("virtual") as default:
        assert isinstance(bus, FastVirtualBus) and isinstance(bus, VirtualBus)
        assert bus.channel_id == channel
        assert default.channel_id == "crawl-bench"
        assert bus.preserve_timestamps


@pytest.mark.parametrize("fast_sender", [True, False])
def test_frames_cross_to_and_from_plain_python_can_peers(channel: str, fast_sender: bool) -> None:
    """A fast and a plain bus receive the same fields from either kind of sender."""
    kw = {"channel": channel, "preserve_timestamps": True}
    with FastVirtualBus(**kw) as fast, VirtualBus(**kw) as plain, VirtualBus(**kw) as sender_p, \
            FastVirtualBus(**kw) as sender_f:  # fmt: skip
        sender = sender_f if fast_sender else sender_p
        for msg in _frames():
            before = _fields(msg)
            sender.send(msg)
            got_fast, got_plain = fast.recv(timeout=0), plain.recv(timeout=0)
            other = (sender_p if fast_sender else sender_f).recv(timeout=0)
            assert got_fast is not None and got_plain is not None and other is not None
            assert _fields(got_fast) == _fields(got_plain) == _fields(other)
            assert got_fast.channel == channel and got_fast.is_rx
            assert got_fast.timestamp == msg.timestamp
            assert _fields(msg) == before  # the sender's frame is untouched
            assert sender.recv(timeout=0) is None  # no own frames by default


def test_copy_matches_what_python_can_puts_in_a_queue(channel: str) -> None:
    kw = {"channel": channel, "preserve_timestamps": True}
    with VirtualBus(**kw) as plain_tx, VirtualBus(**kw) as rx:
        for msg in _frames():
            plain_tx.send(msg)
            ref = rx.recv(timeout=0)
            assert ref is not None
            mine = copy_message(msg, msg.timestamp, channel, True)
            assert _fields(mine) == _fields(ref)
            assert type(mine.data) is bytearray and mine.data is not msg.data


def test_receivers_get_independent_payloads(channel: str) -> None:
    with FastVirtualBus(channel) as tx, FastVirtualBus(channel) as a, FastVirtualBus(channel) as b:
        msg = can.Message(arbitration_id=0x20, data=b"\x01\x02\x03", is_extended_id=False)
        tx.send(msg)
        ra, rb = a.recv(timeout=0), b.recv(timeout=0)
        assert ra is not None and rb is not None
        ra.data[0] = 0xFF
        assert rb.data[0] == 0x01 and msg.data[0] == 0x01


def test_own_messages_filters_and_wall_timestamps(channel: str) -> None:
    with FastVirtualBus(channel, receive_own_messages=True) as own, \
            FastVirtualBus(channel) as rx:  # fmt: skip
        t0 = time.time()
        own.send(can.Message(arbitration_id=0x55, data=b"\x00", timestamp=1.0))
        echo = own.recv(timeout=0)
        assert echo is not None and not echo.is_rx and echo.timestamp >= t0  # not preserved
        assert rx.recv(timeout=0) is not None
        rx.set_filters([{"can_id": 0x100, "can_mask": 0x7FF, "extended": False}])
        own.send(can.Message(arbitration_id=0x55, is_extended_id=False))
        own.send(can.Message(arbitration_id=0x100, is_extended_id=False))
        # as in python-can, a filtered frame ends a non-blocking receive: ask again
        got = [rx.recv(timeout=0) for _ in range(3)]
        assert [m.arbitration_id for m in got if m is not None] == [0x100]


def test_blocking_receive_still_waits(channel: str) -> None:
    with FastVirtualBus(channel) as tx, FastVirtualBus(channel) as rx:
        t0 = time.monotonic()
        assert rx.recv(timeout=0.05) is None
        assert time.monotonic() - t0 >= 0.04
        timer = threading.Timer(0.05, lambda: tx.send(can.Message(arbitration_id=1)))
        timer.start()
        try:
            got = rx.recv(timeout=2.0)
        finally:
            timer.join()
        assert got is not None and got.arbitration_id == 1


def test_a_closed_bus_refuses_to_send_and_receive(channel: str) -> None:
    bus = FastVirtualBus(channel)
    bus.shutdown()
    bus.shutdown()  # idempotent
    with pytest.raises(can.CanOperationError):
        bus.send(can.Message(arbitration_id=1))
    with pytest.raises(can.CanOperationError):
        bus.recv(timeout=0)


def test_new_message_is_the_constructor_with_its_defaults() -> None:
    from bench.canbus.virtual import new_message

    for frame_id, data, ts in ((0x20, bytes(8), 1.25), (0x7FF, b"", 0.0), (0x1, b"\x01\x02", 9.0)):
        ref = can.Message(arbitration_id=frame_id, data=data, is_extended_id=False, timestamp=ts)
        mine = new_message(frame_id, data, ts)
        assert _fields(mine) == _fields(ref) and type(mine.data) is bytearray


def test_message_bits_table_matches_the_formula() -> None:
    from bench.canbus.load import frame_bits, message_bits

    for ext in (False, True):
        for n in range(9):
            msg = can.Message(arbitration_id=1, data=bytes(n), is_extended_id=ext)
            assert message_bits(msg) == frame_bits(n, ext)
        remote = can.Message(arbitration_id=1, is_remote_frame=True, dlc=5, is_extended_id=ext)
        assert message_bits(remote) == frame_bits(0, ext)
    assert message_bits(can.Message(is_error_frame=True)) == 25
    assert message_bits(can.Message(data=bytes(64), is_fd=True)) == frame_bits(64, True)
