"""The bus-frame rows of the bad-input table (tests/cli/bad_inputs.py): a bench port rejects
each bad frame with the kind and message its row says, and never raises."""

from __future__ import annotations

import can
import pytest
from bad_inputs import FRAMES, ROWS, BadFrame

from bench.canbus.codec import default_codec
from bench.canbus.port import CanPort


def test_the_table_with_its_frames_is_about_two_hundred_rows() -> None:
    assert len(ROWS) + len(FRAMES) >= 190
    assert len({f.id for f in FRAMES}) == len(FRAMES)


@pytest.mark.parametrize("row", FRAMES, ids=[f.id for f in FRAMES])
def test_a_bad_frame_is_rejected_by_kind(row: BadFrame) -> None:
    channel = f"bad-frames-{row.id}"
    tx = can.Bus(interface="virtual", channel=channel)
    rx = CanPort(can.Bus(interface="virtual", channel=channel), default_codec(), name="bench")
    try:
        got = []
        for fid, data, flags in row.frames:
            msg = can.Message(
                arbitration_id=fid,
                data=data,
                is_extended_id="x" in flags,
                is_remote_frame="r" in flags,
                is_error_frame="e" in flags,
                check=False,
            )
            tx.send(msg)
            got.extend(rx.poll())
        assert len(got) == len(row.frames)
        last = got[-1]
        assert last.kind == row.kind, (last.kind, last.error)
        assert row.fragment in str(last.error or ""), last.error
        assert rx.stats.rejected_total == sum(f.kind != "ok" for f in got)
    finally:
        rx.close()
        tx.shutdown()


def test_forged_state_frames_that_fail_e2e_never_reach_the_console() -> None:
    """A Controller_State claiming 99 cycles, with a wrong CRC or a stale counter, from a second
    connection: the console's view (what ``wait: cycles >= N`` reads) never shows it."""
    from bench.canbus import open_bus
    from bench.canbus.crc import e2e_crc
    from bench.protocol import State
    from bench.rig import BenchRig, unique_virtual_channel

    codec = default_codec()
    with BenchRig(bus=unique_virtual_channel("forge")) as rig:
        forger = open_bus(rig.bus_spec)
        try:
            rig.run_until(lambda: rig.controller.state is not State.BOOT, 5.0, "boot")
            rig.run_for(0.1)
            seen: list[int] = []
            for i in range(200):
                data = bytearray(
                    codec.encode("Controller_State", {"State": 4, "CycleCount": 99}, i)
                )
                if i % 2:
                    data[0] ^= 0xFF  # a wrong CRC
                else:  # a valid CRC over a counter the receivers have just seen (stale)
                    data[1] = (data[1] & 0xF0) | (rig.controller.port.e2e._tx.get(
                        "Controller_State", 0) & 0x0F)  # fmt: skip
                    data[0] = e2e_crc(24, data, 0)
                forger.send(can.Message(arbitration_id=24, data=bytes(data), is_extended_id=False))
                rig.run_for(0.001)
                seen.append(rig.console.view.cycle_count)
            assert max(seen) < 99
            assert rig.host.port.stats.rejected["crc"] >= 100
            rejected = rig.host.port.stats.rejected
            assert rejected["counter_repeated"] + rejected["counter_skipped"] >= 50
        finally:
            forger.shutdown()
