"""``bench perf video``: wall time per second of replay video (the report's GIFs).

Renders a replay of a run record (``--record PATH``, or a synthetic passive crawl from the real
kinematics) at the report's default view size and frame rate, GIF encoding included, and
prints seconds of wall time per second of video.
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np


def synthetic_record(
    seconds: float = 8.0,
    *,
    alternating: bool = False,
    start_s: float = 1.0,
    dt_s: float = 0.005,
    error_rad: float = 0.0,
    force_N: float = 10.0,
    bend_rad: float = 0.0,
    lost_steps: float = 0.0,
    active: bool = False,
) -> Any:
    """A run record of a passive crawl from ``start_s`` (the plan as prediction, the measured arm
    ``error_rad`` off the plan on the elbow), a controller timeline, and a tail that bends to
    ``bend_rad`` and reports ``lost_steps`` full steps fewer than it moved.

    Built with :class:`bench.scenario.record.RecordBuilder` and :mod:`bench.kinematics`, for the
    benchmark and the report tests; ``active`` marks the timeline as the active mode.
    """
    from bench.device import load_device
    from bench.kinematics import fk
    from bench.kinematics.session import CrawlPlan
    from bench.protocol import Mode, State
    from bench.scenario.record import Limits, RecordBuilder, SideSample, TailSample

    dev = load_device()
    plan = CrawlPlan(dev.arm, dev.trajectory, alternating=alternating, repetitions=1)
    limits = Limits.from_device(
        dev, joint_velocity_limit_rad_s=math.radians(60.0), force_cap_N=200.0
    )
    b = RecordBuilder(dev.arm, scenario="synthetic", dt_s=dt_s, limits=limits)
    t = np.arange(0.0, seconds, dt_s)
    tp = np.clip(t - start_s, 0.0, None)
    bend = bend_rad * np.clip(t / max(seconds, 1e-9) * 2.0, 0.0, 1.0)
    spr = limits.tail_steps_per_rad
    reported = bend - np.where(t > seconds / 2, lost_steps / spr, 0.0)
    sides = []
    for i in (0, 1):
        q = plan.joints(tp, i)[0].copy()
        q[:, 1] += error_rad * np.clip((t - start_s) / 2.0, 0.0, 1.0)
        sides.append((q, fk(dev.arm, q)))
    for k, tk in enumerate(t):
        b.sample(
            float(tk),
            left=SideSample(sides[0][0][k], sides[0][1][k], force_N),
            right=SideSample(sides[1][0][k], sides[1][1][k], force_N),
            tail=TailSample(float(bend[k]), float(reported[k]), bend_rad),
        )
    b.predict(plan, start_s)
    mode = Mode.ACTIVE if active else Mode.PASSIVE_ALTERNATING if alternating else Mode.PASSIVE_SYNC
    for ts in np.arange(0.0, seconds, 0.02):
        state, m = (State.READY, Mode.NONE) if ts < start_s else (State.RUNNING, mode)
        b.controller_state(float(ts), int(state), int(m), 0, 0, 0.0)
    return b.finalise()


def main(argv: list[str]) -> int:
    from bench.report.video import Replay, VideoOptions, write_gif

    parser = argparse.ArgumentParser(prog="bench perf video", description=__doc__)
    parser.add_argument("--record", default=None, help="a run record (SLUG.npz or SLUG.json)")
    parser.add_argument("--seconds", type=float, default=5.0, help="seconds of video to render")
    parser.add_argument("--repeats", type=int, default=3, help="renders; the best one counts")
    d = VideoOptions()
    parser.add_argument("--width", type=int, default=d.width, help="one view's width (px)")
    parser.add_argument("--height", type=int, default=d.height, help="one view's height (px)")
    parser.add_argument("--fps", type=float, default=d.fps, help="frames per second")
    args = parser.parse_args(argv)
    if args.seconds <= 0 or args.repeats < 1 or args.fps <= 0:
        parser.error("--seconds and --fps must be > 0, --repeats >= 1")
    if args.record:
        from bench.scenario.record import RunRecord

        record = RunRecord.load(args.record)
    else:
        record = synthetic_record(args.seconds + 2.0)
    t0 = float(record.t_s[0])
    t1 = min(float(record.t_s[-1]), t0 + args.seconds)
    seconds = t1 - t0
    opt = VideoOptions(width=args.width, height=args.height, fps=args.fps)
    best = math.inf
    size = 0
    with tempfile.TemporaryDirectory() as tmp, Replay(record, options=opt) as replay:
        for _ in range(args.repeats):
            start = time.perf_counter()
            out = write_gif(Path(tmp) / "clip.gif", replay.frames(t0, t1, title="perf"), opt.fps)
            best = min(best, time.perf_counter() - start)
            size = out.stat().st_size
    frames = int(math.floor(seconds * opt.fps)) + 1
    print(
        f"video: {best / seconds:.2f} s wall per s of video ({2 * opt.width}x{opt.height} px, "
        f"{opt.fps:g} fps, {frames} frames in {best:.2f} s, GIF {size / 1e3 / seconds:.0f} kB "
        f"per s; best of {args.repeats})"
    )
    return 0
