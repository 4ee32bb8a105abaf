"""The machine in motion: a GIF replayed from a saved run record, rendered offscreen.

A render-only PyBullet world (``DIRECT``, TinyRenderer: no display, no physics step) loads the
bench's URDF (``assets/trainer.urdf``) and, for every video frame, sets its joints by name from
the record: the handle carriages from the grip pose (``handle_pose``, chain frame P) and the
setup pose, the grip rotation from ``phi``, the patient's wrist and elbow from ``q_meas_rad``
(the shoulder is where the loop closes), the tail stage from ``tail.true_rad`` and the knee pads
from their belt to the handles. The record holds no setup-axis positions: they come from the
``Setup_Status`` frames of the CAN log when it is given, else the device's defaults.

Side and top views are drawn side by side; the predicted handle path is projected into each
view with the camera matrices and drawn as a ghost, and the time, the controller state and the
failed check are written on each frame with matplotlib's Agg canvas.
"""

from __future__ import annotations

import contextlib
import logging
import math
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from bench.device.axes import SIDES
from bench.report.results import ScenarioResult

log = logging.getLogger(__name__)

VIDEO_MODES = ("none", "failed", "all")
DEFAULT_VIDEO = "failed"
GHOST_RGB = np.array([0, 200, 255], dtype=np.float64)
NOW_RGB = np.array([255, 0, 160], dtype=np.float64)
SETUP_JOINTS = ("bed_lift", "support_height", "support_fore_aft")
TRUNK_LINK = "patient_trunk"

Image = NDArray[np.uint8]


@dataclass(frozen=True)
class VideoOptions:
    """Size of one view (the frame is two views wide), frame rate and the window round a failure."""

    width: int = 384
    height: int = 216
    fps: float = 10.0
    before_s: float = 3.0
    after_s: float = 3.0


@dataclass(frozen=True)
class Clip:
    """A replay file: around the checks ``checks`` (indices), or the whole run (empty)."""

    file: str
    checks: tuple[int, ...]
    t0_s: float
    t1_s: float


_NAME = re.compile(r"_replay_(all|c[0-9]+(?:-[0-9]+)*)_(-?[0-9.]+)-(-?[0-9.]+)s\.gif$")


def clip_name(base: str, checks: Sequence[int], t0_s: float, t1_s: float) -> str:
    """``SLUG_replay_c1-3_12.50-18.50s.gif`` (checks 1 and 3), ``SLUG_replay_all_...``."""
    which = "c" + "-".join(str(c) for c in checks) if checks else "all"
    return f"{base}_replay_{which}_{t0_s:.2f}-{t1_s:.2f}s.gif"


def parse_clip_name(base: str, name: str) -> Clip | None:
    """The :class:`Clip` a file name written by :func:`clip_name` stands for (None: not one)."""
    if not name.startswith(f"{base}_replay_"):
        return None
    m = _NAME.search(name[len(base) :])
    if m is None or m.start() != 0:
        return None
    which = m.group(1)
    checks = () if which == "all" else tuple(int(c) for c in which[1:].split("-"))
    return Clip(name, checks, float(m.group(2)), float(m.group(3)))


def clip_windows(
    result: ScenarioResult, record: Any, mode: str, options: VideoOptions | None = None
) -> list[tuple[tuple[int, ...], float, float]]:
    """What to render: ``(checks, t0, t1)``; ``failed``: a few seconds round each failed check's
    ``t_s`` (the end of the run when it has none), one clip for checks with the same window."""
    if mode not in VIDEO_MODES:
        raise ValueError(f"video mode '{mode}': expected one of {', '.join(VIDEO_MODES)}")
    if mode == "none" or record is None or len(record.t_s) < 2:
        return []
    opt = options or VideoOptions()
    start, end = float(record.t_s[0]), float(record.t_s[-1])
    if mode == "all":
        return [((), start, end)]
    windows: dict[tuple[float, float], tuple[float, float, list[int]]] = {}
    for i, c in enumerate(result.checks):
        if c.passed:
            continue
        t = end if c.t_s is None or not math.isfinite(c.t_s) else min(max(c.t_s, start), end)
        t0, t1 = max(start, t - opt.before_s), min(end, t + opt.after_s)
        windows.setdefault((round(t0, 2), round(t1, 2)), (t0, t1, []))[2].append(i)
    if not windows and not result.passed:  # an error or an interruption: the end of the run
        windows[(0.0, 0.0)] = (max(start, end - opt.before_s), end, [])
    return [(tuple(c), t0, t1) for t0, t1, c in windows.values()]


@dataclass
class SetupTrack:
    """Setup-axis positions over time (bed lift, support height, support fore-aft; m)."""

    t_s: NDArray[np.float64]
    m: NDArray[np.float64]  # (n, 3)

    def at(self, t_s: float) -> tuple[float, float, float] | None:
        i = int(np.searchsorted(self.t_s, t_s, side="right")) - 1
        if i < 0:
            return None
        row = self.m[i]
        return float(row[0]), float(row[1]), float(row[2])


class Replay:
    """A render-only world of the URDF; :meth:`frame` draws the record at one sample."""

    def __init__(
        self,
        record: Any,
        *,
        urdf: str | Path | None = None,
        device: Any = None,
        setup: SetupTrack | None = None,
        options: VideoOptions | None = None,
        state_name: Any = None,
    ) -> None:
        from bench.device import assets_dir, load_device
        from bench.plant._pybullet import pb

        self.pb = pb
        self.record = record
        self.opt = options or VideoOptions()
        self.device = device or load_device()
        self.setup = setup
        self.state_name = state_name or (lambda state, mode, fault: f"state {state}")
        path = Path(urdf) if urdf is not None else assets_dir() / "trainer.urdf"
        with _quiet_fds():  # the importer narrates links and warnings on the C streams
            self.client = pb.connect(pb.DIRECT)
        try:
            with _quiet_fds():
                self.body = pb.loadURDF(str(path), useFixedBase=True, physicsClientId=self.client)
        except pb.error as exc:
            pb.disconnect(self.client)
            raise RuntimeError(f"{path}: PyBullet cannot load the URDF: {exc}") from None
        self.joint: dict[str, int] = {}
        self.link: dict[str, int] = {}
        for i in range(pb.getNumJoints(self.body, physicsClientId=self.client)):
            info = pb.getJointInfo(self.body, i, physicsClientId=self.client)
            self.joint[info[1].decode()] = i
            self.link[info[12].decode()] = i
        need = [*SETUP_JOINTS, "tail_bend"] + [
            f"{s}_{j}"
            for s in SIDES
            for j in ("handle_x", "handle_z", "handle_phi", "wrist", "elbow")
        ]
        missing = [j for j in need if j not in self.joint]
        if missing or TRUNK_LINK not in self.link:
            self.close()
            raise RuntimeError(f"{path}: no joint(s) {', '.join(missing) or TRUNK_LINK}")
        m = self.device.machine
        self._setup_default = (
            m.bed.lift_default_m,
            m.abdominal_support.height_default_m,
            m.abdominal_support.fore_aft_default_m,
        )
        # the grip's world position when its carriages are at zero: handle joint = target - this
        self._grip0: dict[str, tuple[float, float, float]] = {}
        for s in SIDES:
            self._set(f"{s}_handle_x", 0.0)
            self._set(f"{s}_handle_z", 0.0)
            self._grip0[s] = self._link_pos(f"{s}_grip")
        self._ghost = self._predicted()
        self._lengths_note = self._check_lengths(path)
        self._views = self._cameras()
        self._overlay = _Overlay(2 * self.opt.width, self.opt.height)

    # -- the pose -----------------------------------------------------------------------
    def _set(self, joint: str, value: float) -> None:
        if math.isfinite(value):
            self.pb.resetJointState(
                self.body, self.joint[joint], value, 0.0, physicsClientId=self.client
            )

    def _link_pos(self, link: str) -> tuple[float, float, float]:
        st = self.pb.getLinkState(
            self.body, self.link[link], computeForwardKinematics=True, physicsClientId=self.client
        )
        p = st[4]
        return float(p[0]), float(p[1]), float(p[2])

    def _predicted(self) -> dict[str, NDArray[np.float64]]:
        """The predicted handle (px, py) per side and sample, NaN where there is none."""
        try:
            series = self.record.timeseries()
        except Exception as exc:  # a record without predictions: no ghost
            log.debug("no predicted handle path: %s", exc)
            return {}
        out = {}
        for s, side in series.sides.items():
            if side.handle_predicted_m is not None:
                out[s] = np.asarray(side.handle_predicted_m, dtype=np.float64)
        return out

    def _check_lengths(self, path: Path) -> str:
        """A note when the record's arm is not the arm the URDF draws (another patient): the
        forearm and hand lengths are the elbow's and the wrist's joint origins."""
        import xml.etree.ElementTree as ET

        arm = self.record.arm
        try:
            root = ET.parse(path).getroot()
            have = []
            for j in ("left_elbow", "left_wrist"):
                el = root.find(f"joint[@name='{j}']/origin")
                xyz = (el.get("xyz") if el is not None else None) or "nan"
                have.append(abs(float(xyz.split()[0])))
        except (ET.ParseError, OSError, ValueError) as exc:
            return f"cannot compare the arm with {path.name}: {exc}"
        if any(abs(a - b) > 1e-3 for a, b in zip((arm.l3, arm.l4), have, strict=True)):
            log.info("%s draws another patient's arm than the record's", path.name)
            return "arm drawn from the default patient"
        return ""

    def pose(self, i: int) -> tuple[float, float, float]:
        """Set every joint to sample ``i``; returns the chain origin P (world, m)."""
        r = self.record
        t = float(r.t_s[i])
        setup = (self.setup.at(t) if self.setup is not None else None) or self._setup_default
        for name, v in zip(SETUP_JOINTS, setup, strict=True):
            self._set(name, v)
        tail = float(r.tail.true_rad[i]) if len(r.tail.true_rad) > i else math.nan
        self._set("tail_bend", tail if math.isfinite(tail) else 0.0)
        origin = self._link_pos(TRUNK_LINK)
        hx: dict[str, float] = {}
        for s in SIDES:
            sd = r.sides.get(s)
            if sd is None:
                continue
            px, py, phi = (float(v) for v in sd.handle_pose[i])
            q = sd.q_meas_rad[i]
            if not all(math.isfinite(v) for v in (px, py, phi)):
                continue
            g = self._grip0[s]
            hx[s] = origin[0] + px - g[0]
            self._set(f"{s}_handle_x", hx[s])
            self._set(f"{s}_handle_z", origin[2] - py - g[2])
            self._set(f"{s}_handle_phi", phi)
            self._set(f"{s}_wrist", float(q[2]))
            self._set(f"{s}_elbow", float(q[1]))
        kp = self.device.machine.knee_pad
        for s in SIDES:
            other = "right" if s == "left" else "left"
            h = hx.get(other if kp.coupling == "contralateral" else s)
            if h is not None and f"{s}_knee_pad" in self.joint:
                self._set(f"{s}_knee_pad", kp.home_x_m + kp.belt_ratio * (h - kp.handle_home_x_m))
        return origin

    # -- the cameras --------------------------------------------------------------------
    def _cameras(self) -> list[tuple[list[float], list[float], NDArray[np.float64]]]:
        """Side (from the right, looking at +y) and top views fitted to the scene's bounds."""
        pb = self.pb
        mid = len(self.record.t_s) // 2
        self.pose(mid)
        lo, hi = self._bounds()
        centre = (lo + hi) / 2.0
        w, h = self.opt.width, self.opt.height
        fov = 40.0
        half = math.tan(math.radians(fov / 2.0))
        aspect = w / h
        proj = pb.computeProjectionMatrixFOV(fov, aspect, 0.05, 20.0)
        views = []
        ext = hi - lo
        # side: x across, z up; top: x across, y up
        for across, up_ext, depth_axis, up in (
            (ext[0], ext[2], 1, (0, 0, 1)),
            (ext[0], ext[1], 2, (0, 1, 0)),
        ):
            dist = (
                1.04 * max(across / (2 * half * aspect), up_ext / (2 * half)) + ext[depth_axis] / 2
            )
            eye = centre.copy()
            if depth_axis == 1:
                eye[1] -= dist
            else:
                eye[2] += dist
            view = pb.computeViewMatrix(eye.tolist(), centre.tolist(), list(up))
            m = (
                np.array(proj, dtype=np.float64).reshape(4, 4).T
                @ np.array(view, dtype=np.float64).reshape(4, 4).T
            )
            views.append((list(view), list(proj), m))
        return views

    def _bounds(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """World bounds of the visual shapes (the URDF has no collision shapes, so no AABB)."""
        pb, c = self.pb, self.client
        lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
        for v in pb.getVisualShapeData(self.body, physicsClientId=c):
            link, geom, dims = v[1], v[2], np.asarray(v[3], dtype=np.float64)
            if link == -1:
                pos, orn = pb.getBasePositionAndOrientation(self.body, physicsClientId=c)
            else:
                st = pb.getLinkState(
                    self.body, link, computeForwardKinematics=True, physicsClientId=c
                )
                pos, orn = st[4], st[5]  # visual frames are given in the URDF link frame
            centre_t, orn_w = pb.multiplyTransforms(pos, orn, v[5], v[6])
            centre = np.asarray(centre_t)
            if geom == pb.GEOM_BOX:  # full extents along the shape's axes
                rot = np.abs(np.asarray(pb.getMatrixFromQuaternion(orn_w)).reshape(3, 3))
                half = rot @ (dims[:3] / 2.0)
            elif geom == pb.GEOM_CYLINDER:  # length, radius
                half = np.full(3, max(dims[0] / 2.0, dims[1]))
            else:  # a sphere: its radius
                half = np.full(3, dims[0])
            lo, hi = np.minimum(lo, centre - half), np.maximum(hi, centre + half)
        if not np.isfinite(lo).all():
            lo, hi = np.array([-0.5, -0.5, 0.0]), np.array([2.0, 0.5, 1.5])
        return lo, hi

    def project(self, view: int, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """World points (n, 3) -> pixel (u, v) in view ``view`` (NaN behind the camera)."""
        m = self._views[view][2]
        hom = np.c_[points, np.ones(len(points))] @ m.T
        w = hom[:, 3]
        with np.errstate(invalid="ignore", divide="ignore"):
            ndc = hom[:, :2] / w[:, None]
        uv = np.empty((len(points), 2))
        uv[:, 0] = (ndc[:, 0] + 1.0) / 2.0 * self.opt.width
        uv[:, 1] = (1.0 - ndc[:, 1]) / 2.0 * self.opt.height
        uv[w <= 0] = np.nan
        return uv

    # -- a frame ------------------------------------------------------------------------
    def frame(
        self, i: int, lines: Sequence[str], window: tuple[int, int], alert: bool = False
    ) -> Image:
        """Sample ``i`` as an (H, 2W, 3) image; ghost of the predicted path over ``window``."""
        pb = self.pb
        origin = self.pose(i)
        w, h = self.opt.width, self.opt.height
        views = []
        for k, (view, proj, _) in enumerate(self._views):
            img = pb.getCameraImage(
                w,
                h,
                view,
                proj,
                renderer=pb.ER_TINY_RENDERER,
                flags=pb.ER_NO_SEGMENTATION_MASK,
                physicsClientId=self.client,
            )
            rgb = np.asarray(img[2], dtype=np.uint8).reshape(h, w, 4)[:, :, :3].copy()
            self._draw_ghost(rgb, k, origin, i, window)
            views.append(rgb)
        out = np.concatenate(views, axis=1)
        if alert:
            out[:4, :] = out[-4:, :] = (200, 0, 0)
            out[:, :4] = out[:, -4:] = (200, 0, 0)
        return self._overlay.draw(out, lines)

    def _draw_ghost(
        self,
        img: Image,
        view: int,
        origin: tuple[float, float, float],
        i: int,
        window: tuple[int, int],
    ) -> None:
        a, b = window
        for s, hp in self._ghost.items():
            seg = hp[a:b]
            have = np.isfinite(seg).all(axis=1)
            if not have.any():
                continue
            y = self._link_pos(f"{s}_grip")[1]
            pts = np.c_[origin[0] + seg[have, 0], np.full(have.sum(), y), origin[2] - seg[have, 1]]
            _dots(img, self.project(view, pts), GHOST_RGB, 1, 0.6)
            if a <= i < b and np.isfinite(hp[i]).all():
                now = np.array([[origin[0] + hp[i, 0], y, origin[2] - hp[i, 1]]])
                _dots(img, self.project(view, now), NOW_RGB, 3, 0.9)

    def close(self) -> None:
        if self.client is not None:
            with contextlib.suppress(Exception):  # already gone
                self.pb.disconnect(self.client)
            self.client = None

    def __enter__(self) -> Replay:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- a clip -------------------------------------------------------------------------
    def frames(
        self, t0_s: float, t1_s: float, *, title: str = "", marks: Sequence[float] = ()
    ) -> Iterator[Image]:
        """The frames of ``[t0_s, t1_s]`` at the frame rate; ``marks``: failure times."""
        r = self.record
        t = np.asarray(r.t_s)
        n_frames = max(1, int(math.floor((t1_s - t0_s) * self.opt.fps)) + 1)
        times = t0_s + np.arange(n_frames) / self.opt.fps
        window = (int(np.searchsorted(t, t0_s)), int(np.searchsorted(t, t1_s, side="right")))
        half = 0.5 / self.opt.fps
        for tf in times:
            i = min(int(np.searchsorted(t, tf)), len(t) - 1)
            state = self._state(float(t[i]))
            alert = any(abs(float(t[i]) - m) <= half for m in marks)
            lines = [f"t = {t[i]:7.2f} s   {state}"]
            if title:
                lines.append(title)
            if self._lengths_note:
                lines.append(self._lengths_note)
            yield self.frame(i, lines, window, alert)

    def _state(self, t_s: float) -> str:
        tl = self.record.timeline
        k = tl.index_at(t_s)
        if k < 0:
            return "no controller state yet"
        return str(self.state_name(int(tl.state[k]), int(tl.mode[k]), int(tl.fault[k])))


class _Overlay:
    """Text over the frames, drawn by matplotlib's Agg canvas on a small transparent strip
    (no display, no pyplot) and blended in with numpy; the view labels are drawn once."""

    LINE_PX = 12

    def __init__(self, width: int, height: int) -> None:
        self.width, self.height = width, height
        self._strips: dict[int, Any] = {}
        half = width // 2
        self.labels = [
            (self._render(["side view"], half, 7), height - 14, 0),
            (self._render(["top view"], half, 7), height - 14, half),
        ]

    def _strip(self, n_lines: int) -> Any:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        if n_lines not in self._strips:
            h = self.LINE_PX * n_lines + 6
            fig = Figure(figsize=(self.width / 100, h / 100), dpi=100)
            fig.patch.set_alpha(0.0)
            canvas = FigureCanvasAgg(fig)
            text = fig.text(
                4 / self.width,
                1.0 - 3 / h,
                "",
                va="top",
                ha="left",
                fontsize=8,
                family="monospace",
                bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "none", "pad": 1.5},
            )
            self._strips[n_lines] = (fig, canvas, text)
        return self._strips[n_lines]

    def _render(self, lines: Sequence[str], width: int | None = None, size: int = 8) -> Any:
        fig, canvas, text = self._strip(len(lines))
        text.set_text("\n".join(lines))
        text.set_fontsize(size)
        canvas.draw()
        rgba = np.asarray(canvas.buffer_rgba(), dtype=np.float64)
        if width is not None:
            rgba = rgba[:, :width].copy()
        return rgba

    @staticmethod
    def _blend(img: Image, rgba: Any, top: int, left: int) -> None:
        h = min(rgba.shape[0], img.shape[0] - top)
        w = min(rgba.shape[1], img.shape[1] - left)
        if h <= 0 or w <= 0:
            return
        a = rgba[:h, :w, 3:4] / 255.0
        region = img[top : top + h, left : left + w].astype(np.float64)
        out = region * (1.0 - a) + rgba[:h, :w, :3] * a
        img[top : top + h, left : left + w] = np.clip(out, 0, 255).astype(np.uint8)

    def draw(self, img: Image, lines: Sequence[str]) -> Image:
        out = np.ascontiguousarray(img)
        for rgba, top, left in self.labels:
            self._blend(out, rgba, top, left)
        if lines:
            self._blend(out, self._render(lines), 0, 0)
        return out


def _dots(
    img: Image, uv: NDArray[np.float64], rgb: NDArray[np.float64], r: int, alpha: float
) -> None:
    """Blend squares of half-size ``r`` px centred on ``uv`` into ``img``."""
    ok = np.isfinite(uv).all(axis=1)
    if not ok.any():
        return
    c = np.rint(uv[ok]).astype(np.int64)
    off = np.arange(-r, r + 1)
    du, dv = np.meshgrid(off, off)
    u = (c[:, 0, None] + du.ravel()[None, :]).ravel()
    v = (c[:, 1, None] + dv.ravel()[None, :]).ravel()
    h, w = img.shape[:2]
    inside = (u >= 0) & (u < w) & (v >= 0) & (v < h)
    u, v = u[inside], v[inside]
    px = img[v, u].astype(np.float64)
    img[v, u] = np.clip((1.0 - alpha) * px + alpha * rgb, 0, 255).astype(np.uint8)


@contextlib.contextmanager
def _quiet_fds() -> Iterator[None]:
    """File descriptors 1 and 2 to /dev/null for a C call (Python's streams flushed first)."""
    import os
    import sys

    try:
        sys.stdout.flush()
        sys.stderr.flush()
        saved = [os.dup(1), os.dup(2)]
    except (OSError, ValueError):  # no real descriptors (an embedded interpreter): say it all
        yield
        return
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        os.dup2(null, 2)
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, null):
            os.close(fd)


def write_gif(path: str | Path, frames: Sequence[Image] | Iterator[Image], fps: float) -> Path:
    """Frames as a looping GIF (imageio with Pillow)."""
    import imageio.v3 as iio

    stack = np.stack(list(frames))
    p = Path(path)
    tmp = p.with_name(f".{p.name}.tmp.gif")
    iio.imwrite(tmp, stack, extension=".gif", duration=int(round(1000.0 / fps)), loop=0)
    tmp.replace(p)
    return p


def render_clips(
    directory: str | Path,
    result: ScenarioResult,
    record: Any,
    mode: str = DEFAULT_VIDEO,
    *,
    base: str | None = None,
    setup: SetupTrack | None = None,
    options: VideoOptions | None = None,
    state_name: Any = None,
) -> list[Clip]:
    """Render the clips ``mode`` asks for into ``directory``; returns what was written."""
    opt = options or VideoOptions()
    windows = clip_windows(result, record, mode, opt)
    if not windows:
        return []
    d = Path(directory)
    base = base or result.file_stem
    clips: list[Clip] = []
    with Replay(record, setup=setup, options=opt, state_name=state_name) as replay:
        for checks, t0, t1 in windows:
            failed = [result.checks[i] for i in checks]
            title = "; ".join(
                f"{c.name} FAILED"
                + (f" at {c.t_s:.2f} s" if c.t_s is not None else " (no time given)")
                for c in failed
            )
            marks = [c.t_s for c in failed if c.t_s is not None]
            name = clip_name(base, checks, t0, t1)
            write_gif(d / name, replay.frames(t0, t1, title=title, marks=marks), opt.fps)
            clips.append(Clip(name, checks, t0, t1))
    return clips
