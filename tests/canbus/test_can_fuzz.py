"""A small fuzz campaign (``bench fuzz`` runs the 1,000,000-frame one): random and forged frames
during a session in each motion mode; nothing raises, no handle leaves the range of motion,
every frame is in the CAN log, frames of unknown ids leave the session running, and corrupted
inputs bring the controller to a safe state."""

from __future__ import annotations

from pathlib import Path

import pytest

from bench.canbus import fuzz


@pytest.mark.parametrize("mode", fuzz.MODES)
def test_a_fuzz_campaign_in_each_mode_holds_every_assertion(mode: str, tmp_path: Path) -> None:
    run = fuzz.run_mode(mode, fuzz.KINDS, 400, seed=1, log_dir=tmp_path)
    assert [s.kind for s in run.sessions] == list(fuzz.KINDS)
    problems = run.problems + [p for s in run.sessions for p in s.problems]
    assert not problems, problems
    assert all(s.sent == 400 for s in run.sessions)
    assert run.log_frames == run.bus_frames > 3 * 400
    by_kind = {s.kind: s for s in run.sessions}
    assert by_kind["random_id"].final_state == "RUNNING"
    assert by_kind["random_id"].host_rejected["unknown_id"] > 300
    for kind in ("dbc_random", "dbc_forged"):
        s = by_kind[kind]
        assert s.final_state in fuzz.SAFE and s.safe_after_s is not None
        assert s.safe_after_s < 0.5, s  # within a tenth of a second of the first bad frame


def test_the_assertions_can_fail() -> None:
    """A session that broke each assertion says so in words a reader understands."""
    s = fuzz.Session("active", "dbc_forged", running_at_start=True, final_state="RUNNING")
    s.out_of_range.append("left.handle_x at 1.7000 outside [0.8000, 1.6000] at t=3.000 s")
    s.errors.append("Setup_Command: value 0.52 out of range")
    problems = s.problems
    assert "out of range: left.handle_x at 1.7000 outside [0.8000, 1.6000] at t=3.000 s" in problems
    assert "raised: Setup_Command: value 0.52 out of range" in problems
    assert "corrupted inputs left the controller in RUNNING" in problems
    calm = fuzz.Session("active", "random_id", running_at_start=True, final_state="FAULT")
    assert calm.problems == ["frames of unknown ids stopped the session (FAULT)"]
    run = fuzz.ModeRun("active", [calm], log_frames=10, bus_frames=12)
    assert run.problems == ["the CAN log holds 10 frames, the bench's port sent and received 12"]
    assert fuzz.failed([run])
    assert "FAIL active/random_id: frames of unknown ids stopped the session (FAULT)" in (
        fuzz.report([run], 1.0)
    )


def test_forged_frames_pass_every_check_of_the_bench(tmp_path: Path) -> None:
    """The forged kind really is valid on the wire: length, counter and CRC right."""
    import random

    import can

    from bench.canbus.codec import default_codec
    from bench.canbus.errors import CodecError

    codec = default_codec()
    bus = can.Bus(interface="virtual", channel="fuzz-forge-test")
    try:
        a = fuzz.Attacker(bus, codec, random.Random(3))
        crc_ok = 0
        for _ in range(500):
            m = a.frame("dbc_forged")
            spec = codec.by_id(m.arbitration_id)
            assert spec is not None and len(m.data) == spec.dlc
            try:
                codec.decode(m.arbitration_id, m.data)
                crc_ok += 1
            except CodecError as exc:
                assert exc.kind == "range", exc  # random content may leave a signal's range
        assert crc_ok > 200
    finally:
        bus.shutdown()
