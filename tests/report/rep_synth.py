"""A small report directory on disk for the page, replay and browser tests.

The run record is a synthetic passive crawl (:func:`bench.perf.video.synthetic_record`); the CAN
log holds HMI commands, controller states at 50 Hz and, nearest ``FAIL_T_S``, one
``Hmi_SessionCommand`` whose CRC byte was flipped on the wire; the result has a failing check
(YAML line 31, a requirement id, ``t_s`` at the failure) and a passing one, and a name with
markup in it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import can
import numpy as np

from bench.perf.video import synthetic_record
from bench.report import CheckResult, ScenarioResult
from bench.report.html import codec

NAME = 'evil<script>alert("x")</script>&name'
PATH = "scenarios/evil.yaml"
FAIL_T_S = 2.0
SECONDS = 4.0
REQ = "REQ-TRACK-1"
STATE_HZ = 50.0


def result(t_s: float | None = FAIL_T_S, name: str = NAME) -> ScenarioResult:
    return ScenarioResult(
        name=name,
        checks=(
            CheckResult("final_state", None, None, "", True, "final_state: ready", line=20),
            CheckResult(
                "tracking",
                11.6,
                1.0,
                "deg",
                False,
                "tracking.left: <elbow> off by 11.6 deg",
                line=31,
                requirements=(REQ,),
                t_s=t_s,
            ),
        ),
        sim_time_s=SECONDS,
        wall_time_s=1.5,
        frames=321,
        bus_load_pct=12.5,
        seed=3,
        path=PATH,
        line=7,
    )


def write_log(path: Path, bad_crc_at_s: float | None = FAIL_T_S) -> None:
    """HMI Setup at 0.1 s and Start at 1.0 s (each repeated at 10 Hz), Controller_State frames,
    and the command frame nearest ``bad_crc_at_s`` with its CRC byte flipped."""
    c = codec()
    counters: dict[str, int] = {}

    def frame(name: str, t: float, values: dict[str, Any], rx: bool) -> can.Message:
        k = counters.get(name, -1) + 1
        counters[name] = k
        data = c.encode(name, values, counter=k)
        return can.Message(
            timestamp=t,
            arbitration_id=c.spec(name).frame_id,
            is_extended_id=False,
            data=data,
            is_rx=rx,
            channel="can0",
        )

    msgs = []
    for t in np.arange(0.1, SECONDS, 0.1):
        cmd = 1 if t < 1.0 else 2
        values = {"Command": cmd, "Mode": 1 if cmd == 2 else 0, "SpeedPercent": 100}
        msgs.append(frame("Hmi_SessionCommand", float(t) + 0.001, values, False))
    for t in np.arange(0.0, SECONDS, 1.0 / STATE_HZ):
        state = 3 if t < 1.0 else 4
        values = {"State": state, "Mode": 0 if state == 3 else 1}
        msgs.append(frame("Controller_State", float(t) + 0.0005, values, True))
    if bad_crc_at_s is not None:  # corrupt the command frame nearest that time on the wire
        hmi = c.spec("Hmi_SessionCommand")
        m = min(
            (m for m in msgs if m.arbitration_id == hmi.frame_id),
            key=lambda m: abs(m.timestamp - bad_crc_at_s),
        )
        data = bytearray(m.data)
        data[hmi.crc_byte] ^= 0xFF
        m.data = data
    msgs.sort(key=lambda m: m.timestamp)
    with can.Logger(str(path)) as log:
        for m in msgs:
            log.on_message_received(m)


def report_dir(tmp: Path, *, video: str = "none", **record_kw: Any) -> tuple[Path, Any]:
    """A report directory with one failed scenario, written by the ReportWriter."""
    from bench.report import ReportWriter

    rec = synthetic_record(SECONDS, error_rad=np.radians(5.0), **record_kw)
    r = result()
    base = r.file_stem
    rec.save(tmp / base)
    write_log(tmp / f"{base}.log")
    from bench.report.video import VideoOptions

    opts = VideoOptions(width=96, height=64, fps=4.0, before_s=0.5, after_s=0.5)
    with ReportWriter(tmp, meta={"firmware": "faulty:<x>"}, video=video, video_options=opts) as w:
        w.add(r, rec.timeseries(), record=rec)
    return tmp, rec
