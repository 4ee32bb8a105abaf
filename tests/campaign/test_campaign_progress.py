"""Progress: bars against each item's expected simulated time on a terminal; a line per
finished item and a heartbeat elsewhere; nothing with -q."""

from __future__ import annotations

import io
import time

from bench.campaign import Item, Progress


def _items() -> list[Item]:
    return [
        Item(0, "passive_sync", "scenarios/passive_sync.yaml", 1, 120.0, expected_sim_s=55.0),
        Item(1, "lateral_bend", "scenarios/lateral_bend.yaml", 1, 90.0),
    ]


def test_a_bar_measures_against_the_expected_sim_time_not_the_timeout() -> None:
    s = io.StringIO()
    p = Progress(_items(), tty=True, stream=s)
    p.update(0, 27.5)
    bar = p.bar(0)
    assert "[" + "#" * 12 + " " * 12 + "]" in bar and "27.5/55 s sim" in bar
    p.update(0, 55.0)
    assert "#" * 24 in p.bar(0)
    # no earlier run: the timeout, said to be an upper bound
    p.update(1, 45.0)
    assert "45.0/<=90 s sim" in p.bar(1) and "#" * 12 in p.bar(1)
    p.finished(0, "PASS", 3.2, 55.0)
    assert 0 not in p.sim and 1 in p.sim
    assert "\x1b[F" in s.getvalue()  # bars are redrawn in place


def test_without_a_terminal_a_line_per_finished_item_and_a_heartbeat() -> None:
    s = io.StringIO()
    with Progress(_items(), tty=False, stream=s, heartbeat_s=0.05) as p:
        p.update(1, 12.0)
        p.finished(0, "FAIL", 3.25, 54.9)
        time.sleep(0.2)
    text = s.getvalue()
    assert "[1/2] FAIL passive_sync  (54.9 s sim, 3.2 s wall)" in text
    beat = [x for x in text.splitlines() if x.startswith("...")]
    assert beat and "1/2 finished" in beat[-1] and "lateral_bend 12/90 s sim" in beat[-1]
    assert "#" not in text and "\x1b" not in text


def test_quiet_prints_nothing_but_the_verdict_lines() -> None:
    s, out = io.StringIO(), io.StringIO()
    with Progress(_items(), tty=False, enabled=False, stream=s, heartbeat_s=0.01) as p:
        p.update(0, 10.0)
        p.finished(0, "PASS", 1.0, 55.0)
        p.above("PASS passive_sync", out)
        time.sleep(0.05)
    assert s.getvalue() == "" and out.getvalue() == "PASS passive_sync\n"
