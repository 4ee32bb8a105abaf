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
