"""Replays: clip windows by video mode, frames rendered headless from a short synthetic record
with the predicted path as a ghost, GIFs embedded next to the failed check."""

from __future__ import annotations

from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest
import rep_synth

from bench.perf.video import synthetic_record
from bench.report import CheckResult, ScenarioResult
from bench.report.html import INDEX_HTML, find_videos
from bench.report.video import (
    NOW_RGB,
    Replay,
    VideoOptions,
    clip_name,
    clip_windows,
    parse_clip_name,
    render_clips,
)

SMALL = VideoOptions(width=96, height=64, fps=4.0, before_s=0.5, after_s=0.5)


@pytest.fixture(scope="module")
def record() -> object:
    return synthetic_record(3.0)


def _result(*checks: CheckResult) -> ScenarioResult:
    return ScenarioResult("s", checks=checks)


def test_failed_mode_clips_round_each_failed_check_and_merges_equal_windows(record: object) -> None:
    r = _result(
        CheckResult("a", 1, 2, "", True, t_s=1.0),
        CheckResult("b", 3, 2, "", False, t_s=1.2),
        CheckResult("c", 3, 2, "", False),  # no time: the end of the run
        CheckResult("d", 3, 2, "", False),
    )
    windows = clip_windows(r, record, "failed", SMALL)
    assert windows == [
        ((1,), pytest.approx(0.7), pytest.approx(1.7)),
        ((2, 3), pytest.approx(2.495), pytest.approx(2.995)),
    ]
    assert clip_windows(r, record, "all", SMALL) == [((), 0.0, pytest.approx(2.995))]
    assert clip_windows(r, record, "none", SMALL) == []
    assert clip_windows(_result(CheckResult("a", 1, 2, "", True)), record, "failed") == []
    with pytest.raises(ValueError, match="video mode 'some'"):
        clip_windows(r, record, "some")


def test_clip_names_round_trip() -> None:
    name = clip_name("a_b=1", (1, 3), 12.5, 18.5)
    assert name == "a_b=1_replay_c1-3_12.50-18.50s.gif"
    clip = parse_clip_name("a_b=1", name)
    assert clip is not None and clip.checks == (1, 3) and (clip.t0_s, clip.t1_s) == (12.5, 18.5)
    whole = parse_clip_name("a", clip_name("a", (), 0.0, 3.0))
    assert whole is not None and whole.checks == ()
    assert parse_clip_name("a", "a_joints.png") is None
    assert parse_clip_name("a", "ab_replay_all_0.00-1.00s.gif") is None


def test_frames_render_headless_with_the_ghost_and_the_overlay(record: object) -> None:
    with Replay(record, options=SMALL) as replay:
        frames = list(replay.frames(1.0, 2.0, title="tracking FAILED at 1.50 s", marks=[1.5]))
        assert len(frames) == 5  # 1 s at 4 fps, both ends
        for f in frames:
            assert f.shape == (64, 192, 3) and f.dtype == np.uint8
        assert not np.array_equal(frames[0], frames[-1])  # the machine moved
        # the current predicted handle is drawn where the camera projects it
        rec = replay.record
        i = int(np.searchsorted(rec.t_s, 1.5))
        origin = replay.pose(i)
        hp = replay._ghost["left"][i]
        y = replay._link_pos("left_grip")[1]
        u, v = replay.project(0, np.array([[origin[0] + hp[0], y, origin[2] - hp[1]]]))[0]
        frame = frames[2]
        patch = frame[int(v) - 1 : int(v) + 2, int(u) - 1 : int(u) + 2].reshape(-1, 3)
        assert np.abs(patch.astype(float) - NOW_RGB).max(axis=1).min() < 40
        # the failure frame is framed in red, the others are not
        assert tuple(frame[32, -2]) == (200, 0, 0)
        assert tuple(frames[0][32, -2]) != (200, 0, 0)
        # text drawn at the top left: dark pixels on the white text box
        assert (frames[0][2:12, 2:60] < 80).any()


def test_the_writer_renders_the_failed_clip_and_the_page_embeds_it(tmp_path: Path) -> None:
    d, _ = rep_synth.report_dir(tmp_path, video="failed")
    r = rep_synth.result()
    clips = find_videos(d, r)
    assert [(c.checks, c.t0_s, c.t1_s) for c in clips] == [((1,), 1.5, 2.5)]
    gif = iio.imread(d / clips[0].file, index=None)
    assert gif.shape[0] == 5 and gif.shape[1:3] == (64, 192)
    text = (d / INDEX_HTML).read_text(encoding="utf-8")
    fail_row = text.index("<td>tracking</td>")
    replay = text.index("<tr class='replay'>")
    assert fail_row < replay < text.index("<td>final_state</td>")
    assert 'src="data:image/gif;base64,' in text[replay:]


def test_render_clips_none_mode_writes_nothing(tmp_path: Path, record: object) -> None:
    r = _result(CheckResult("b", 3, 2, "", False, t_s=1.2))
    assert render_clips(tmp_path, r, record, "none", options=SMALL) == []
    assert list(tmp_path.iterdir()) == []
