"""The ``bench perf can`` benchmark runs, loses nothing and prints its figures."""

from __future__ import annotations

import pytest

from bench.perf.can import main, run


def test_perf_can_loses_no_frame(capsys: pytest.CaptureFixture[str]) -> None:
    r = run(duration_s=0.5)
    assert r["lost"] == 0 and r["rejected"] == 0 and r["node_errors"] == 0
    assert r["drives_enabled"] == 6
    assert r["frames"] > 1500
    rc = main(["--duration", "0.3", "--target", "0"])
    out = capsys.readouterr().out
    assert rc == 0
    assert "frames/s" in out and "lost 0" in out
