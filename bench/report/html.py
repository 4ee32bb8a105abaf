"""``index.html``: one offline page per report directory, for a firmware engineer at a glance.

The page holds the summary table, then per scenario: the checks (failed first, with their YAML
line and requirement ids, and the replay of the machine next to a failed check), the plots, a
timeline of controller states, HMI commands, injected events and failures, the CAN frames around
the first failure decoded by the DBC with their E2E verdict, and links to the log and the record;
at the end the traceability table (requirement -> checks -> verdict).

Everything is inline (images as data URIs up to :data:`INLINE_MAX_BYTES`, the rest beside the
page with relative links), no script or style is fetched, and every text from a scenario is
escaped. :class:`bench.report.ReportWriter` rewrites the page after every scenario;
:func:`write_index` builds it again from a directory (``bench show DIR --html``).
"""

from __future__ import annotations

import base64
import functools
import html
import logging
import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bench.report.files import atomic_write_text
from bench.report.results import CheckResult, Ending, ScenarioResult
from bench.report.video import Clip, SetupTrack, parse_clip_name

log = logging.getLogger(__name__)

INDEX_HTML = "index.html"
LOG_SUFFIX = ".log"
#: an image larger than this is linked beside the page instead of inlined
INLINE_MAX_BYTES = 3_000_000
#: the CAN frame window around the first failure
WINDOW_HALF_S = 0.5
WINDOW_MAX_ROWS = 300
#: frames before the window that only prime the rolling-counter check
WARMUP_S = 0.5
REQUIREMENTS_FILE = "requirements.yaml"

#: the roles the page reads (the binding names their DBC messages and signals)
SETUP_ROLES = (
    "setup.status.bed_lift",
    "setup.status.support_height",
    "setup.status.support_fore_aft",
)

_MIME = {".png": "image/png", ".gif": "image/gif", ".jpg": "image/jpeg", ".mp4": "video/mp4"}


def esc(value: Any) -> str:
    """Text for HTML element content and attribute values (quotes escaped too)."""
    return html.escape(str(value), quote=True)


# -- the protocol -------------------------------------------------------------------------------


@functools.lru_cache(maxsize=1)
def binding() -> Any:
    """The shipped binding (:func:`bench.canbus.binding.load_binding`): its roles name the DBC
    messages and signals the page reads, its codec decodes them."""
    from bench.canbus.binding import load_binding

    return load_binding()


def codec() -> Any:
    """The binding's DBC as the bench uses it."""
    return binding().codec


def where(role: str) -> tuple[str, str]:
    """The (message, signal) a role is bound to (``controller.state.state``)."""
    msg, sig = binding().where(role)
    return str(msg), str(sig)


def choice_name(role: str, value: float | int) -> str:
    """The DBC's name of an enum value of a role (``controller.state.state`` 4 -> ``Running``)."""
    try:
        msg, sig = where(role)
        choices = codec().spec(msg).dbc.get_signal_by_name(sig).choices or {}
        name = choices.get(int(value))
    except Exception:  # no such role, message or signal in this binding: show the number
        name = None
    return str(name) if name is not None else str(value)


# -- the CAN log --------------------------------------------------------------------------------


@dataclass(frozen=True)
class HmiCommand:
    """An edge of the ``hmi.session.command`` role: a new command the HMI sent."""

    t_s: float
    command: str
    detail: str


@dataclass(frozen=True)
class Frame:
    """One logged frame, decoded by the DBC, with its E2E verdict (``ok`` or a reject kind)."""

    t_s: float
    rx: bool
    frame_id: int
    data: bytes
    name: str
    signals: Mapping[str, str]
    e2e: str  # "ok", or the port's reject kind: crc, counter_skipped, dlc, range, ...
    detail: str = ""
    protection: str = ""  # "counter+CRC", "counter", "CRC" or "" (none)

    @property
    def ok(self) -> bool:
        return self.e2e == "ok"


@dataclass
class FrameWindow:
    """The frames of ``[t_lo, t_hi]``; ``frames`` is at most the cap, nearest the centre."""

    t_center_s: float
    t_lo_s: float
    t_hi_s: float
    frames: list[Frame] = field(default_factory=list)
    total: int = 0
    bad: int = 0


@dataclass
class LogScan:
    """What the page and the replay need from one CAN log, read in one pass."""

    path: Path
    commands: list[HmiCommand] = field(default_factory=list)
    setup_t_s: list[float] = field(default_factory=list)
    setup_m: list[tuple[float, float, float]] = field(default_factory=list)  # bed, height, fore
    window: FrameWindow | None = None
    frames: int = 0
    error: str = ""


def check_frames(messages: Iterable[Any], warmup: Iterable[Any] = ()) -> list[Frame]:
    """Decode ``messages`` (python-can) and check them as :class:`bench.canbus.CanPort` does.

    The DBC decode checks DLC, CRC and ranges (:meth:`Codec.decode`) and one
    :class:`~bench.canbus.codec.E2EState` checks the rolling counters in log order; a frame that
    fails another check still takes its counter slot (``seen_bad``), as in the port. ``warmup``
    frames only prime the counters.
    """
    from bench.canbus.codec import E2EState
    from bench.canbus.errors import CodecError, CounterError

    c = codec()
    e2e = E2EState()
    for msg in warmup:
        _check_one(c, e2e, msg, CodecError, CounterError)
    return [_check_one(c, e2e, msg, CodecError, CounterError) for msg in messages]


def _check_one(c: Any, e2e: Any, msg: Any, codec_error: Any, counter_error: Any) -> Frame:
    t = float(msg.timestamp)
    data = bytes(msg.data)
    rx = bool(getattr(msg, "is_rx", True))
    fid = int(msg.arbitration_id)
    if msg.is_error_frame:
        return Frame(t, rx, fid, data, "(error frame)", {}, "error_frame")
    if msg.is_remote_frame:
        return Frame(t, rx, fid, data, "(remote frame)", {}, "remote_frame")
    spec = None if msg.is_extended_id else c.by_id(fid)
    if spec is None:
        return Frame(t, rx, fid, data, f"0x{fid:03X}", {}, "unknown_id", "not in the DBC")
    protection = "+".join(
        p for p, have in (("counter", spec.counter), ("CRC", spec.crc)) if have is not None
    )
    signals = _signals(spec, data)
    try:
        dec = c.decode(fid, data)
        e2e.check_rx(dec.name, dec.counter)
    except codec_error as exc:
        if not isinstance(exc, counter_error):
            e2e.seen_bad(spec.name)
        return Frame(t, rx, fid, data, spec.name, signals, exc.kind, str(exc), protection)
    return Frame(t, rx, fid, data, spec.name, signals, "ok", "", protection)


def _signals(spec: Any, data: bytes) -> dict[str, str]:
    """Every signal by cantools (choices by name), even of a frame whose CRC is wrong."""
    try:
        values = spec.dbc.decode(data, decode_choices=True, scaling=True)
    except Exception:  # a wrong DLC: nothing to show
        return {}
    out = {}
    for k, v in values.items():
        out[str(k)] = f"{v:.6g}" if isinstance(v, float) else str(v)
    return out


def scan_log(path: str | Path, window_at_s: float | None = None) -> LogScan:
    """One pass over a CAN log: HMI command edges, setup positions, the frame window."""
    import can

    p = Path(path)
    scan = LogScan(p)
    c = codec()
    try:
        hmi_id = c.spec(where("hmi.session.command")[0]).frame_id
        setup_id = c.spec(where(SETUP_ROLES[0])[0]).frame_id
    except Exception as exc:
        scan.error = f"the binding or its DBC lacks the HMI session command or setup status: {exc}"
        return scan
    lo = hi = math.nan
    if window_at_s is not None:
        lo, hi = window_at_s - WINDOW_HALF_S, window_at_s + WINDOW_HALF_S
    inside: list[Any] = []
    warm: list[Any] = []
    last_cmd: int | None = None
    wanted = (hmi_id, setup_id)
    try:
        frames = (
            _candump_frames(p, wanted, (lo - WARMUP_S, hi) if window_at_s is not None else None)
            if p.suffix.lower() == ".log"
            else can.LogReader(str(p))
        )
        for msg in frames:
            scan.frames += 1
            if msg is None:
                continue  # a frame the scan does not look at (candump logs only)
            t = float(msg.timestamp)
            fid = msg.arbitration_id
            if window_at_s is not None:
                if lo <= t <= hi:
                    inside.append(msg)
                elif lo - WARMUP_S <= t < lo:
                    warm.append(msg)
            if msg.is_extended_id or msg.is_error_frame or msg.is_remote_frame:
                continue
            if fid == hmi_id:
                last_cmd = _hmi_edge(scan, msg, last_cmd)
            elif fid == setup_id:
                _setup_sample(scan, msg)
    except Exception as exc:  # a truncated or foreign log: keep what was read
        scan.error = f"{p.name}: stopped reading after {scan.frames} frames: {exc}"
        log.warning("%s", scan.error)
    if window_at_s is not None:
        scan.window = _window(window_at_s, lo, hi, check_frames(inside, warm))
    return scan


def _candump_frames(
    path: Path, wanted: tuple[int, ...], window: tuple[float, float] | None
) -> Iterator[Any]:
    """The frames of a candump log as python-can reads them, parsed only when the scan needs
    them (one of ``wanted``'s standard ids, or a time inside ``window``); None for each other
    frame: most of a long log is only counted."""
    import io

    from can.io.canutils import CanutilsLogReader

    ids = {f"{i:03X}" for i in wanted}
    with open(path, encoding="ascii", errors="replace") as f:
        for line in f:
            if not line.strip():
                continue
            close = line.find(") ")
            head, _, rest = line[close + 2 :].partition(" ")
            fid = rest.partition("#")[0]
            inside = window is not None and window[0] <= float(line[1:close]) <= window[1]
            if fid in ids or inside:
                yield next(iter(CanutilsLogReader(io.StringIO(line))))
            else:
                if close < 1 or not head or not fid:
                    raise ValueError(f"not a candump line: {line.strip()!r}")
                yield None


def _hmi_edge(scan: LogScan, msg: Any, last: int | None) -> int | None:
    msg_name, cmd_sig = where("hmi.session.command")
    try:
        v = codec().spec(msg_name).dbc.decode(bytes(msg.data), decode_choices=False)
    except Exception:  # a corrupted command frame: not an edge
        return last
    cmd = int(v.get(cmd_sig, 0))
    if cmd != last and cmd != 0:
        name = choice_name("hmi.session.command", cmd)
        detail = ""
        if name == "Start":
            mode = choice_name("hmi.session.mode", int(v.get(where("hmi.session.mode")[1], 0)))
            speed = v.get(where("hmi.session.speed_percent")[1], 0)
            detail = f"mode {mode}, speed {speed:g} %"
            reps = where("hmi.session.repetitions")[1]
            if reps in v:
                detail += f", {int(v[reps])} repetitions"
        scan.commands.append(HmiCommand(float(msg.timestamp), name, detail))
    return cmd


def _setup_sample(scan: LogScan, msg: Any) -> None:
    try:
        (m, lift), (_, height), (_, fore_aft) = (where(r) for r in SETUP_ROLES)
        v = codec().spec(m).dbc.decode(bytes(msg.data), decode_choices=False)
        sample = (float(v[lift]), float(v[height]), float(v[fore_aft]))
    except Exception:  # corrupted: the previous sample holds
        return
    scan.setup_t_s.append(float(msg.timestamp))
    scan.setup_m.append(sample)


def _window(center: float, lo: float, hi: float, frames: list[Frame]) -> FrameWindow:
    """At most :data:`WINDOW_MAX_ROWS` frames: every E2E failure first, then the nearest."""
    w = FrameWindow(center, lo, hi, total=len(frames), bad=sum(not f.ok for f in frames))
    if len(frames) <= WINDOW_MAX_ROWS:
        w.frames = frames
        return w
    bad = [i for i, f in enumerate(frames) if not f.ok][: WINDOW_MAX_ROWS // 2]
    rest = sorted(
        (i for i, f in enumerate(frames) if f.ok), key=lambda i: abs(frames[i].t_s - center)
    )
    keep = sorted(set(bad) | set(rest[: WINDOW_MAX_ROWS - len(bad)]))
    w.frames = [frames[i] for i in keep]
    return w


# -- what a scenario section shows --------------------------------------------------------------


def load_record(directory: Path, base: str) -> tuple[Any, str]:
    """The run record ``base.npz`` + ``base.json`` (None and the reason when it cannot be read)."""
    npz, js = directory / f"{base}.npz", directory / f"{base}.json"
    if not (npz.is_file() and js.is_file()):
        return None, ""
    try:
        from bench.scenario.record import RunRecord

        return RunRecord.load(directory / base), ""
    except Exception as exc:  # an older or damaged record: the page says so
        log.warning("%s: cannot read the run record: %s", npz, exc)
        return None, f"cannot read the run record {npz.name}: {type(exc).__name__}: {exc}"


def failure_time(result: ScenarioResult, record: Any = None) -> float | None:
    """Where the first failure is: the earliest failed check's ``t_s``, else the end of the run
    (a failure or an error with no time), else None (it passed)."""
    times = [c.t_s for c in result.failed_checks if c.t_s is not None and math.isfinite(c.t_s)]
    if times:
        return float(min(times))
    if result.passed:
        return None
    if record is not None and len(record.t_s):
        return float(record.t_s[-1])
    return float(result.sim_time_s)


def ordered_checks(result: ScenarioResult) -> list[tuple[int, CheckResult]]:
    """The checks with their indices, failed first, each group in scenario order."""
    indexed = list(enumerate(result.checks))
    return [x for x in indexed if not x[1].passed] + [x for x in indexed if x[1].passed]


def status(r: ScenarioResult) -> str:
    from bench.report.show import status_word

    return status_word(r)


def _fmt(v: Any, spec: str = ".6g") -> str:
    if v is None:
        return "-"
    try:
        f = float(v)
    except (TypeError, ValueError):
        return str(v)
    return format(f, spec) if math.isfinite(f) else "-"


def _where(r: ScenarioResult, line: int | None) -> str:
    if line is None:
        return r.path or "-"
    return f"{r.path}:{line}" if r.path else f"line {line}"


def _img(directory: Path, name: str, alt: str, cls: str = "plot") -> str:
    """An ``<img>`` of a file beside the page: inline when small, a relative link otherwise."""
    p = directory / name
    try:
        data = p.read_bytes()
    except OSError:
        return f'<p class="missing">missing image {esc(name)}</p>'
    if len(data) <= INLINE_MAX_BYTES:
        mime = _MIME.get(p.suffix.lower(), "application/octet-stream")
        src = f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"
    else:
        src = esc(_href(name))
    return f'<img class="{cls}" src="{src}" alt="{esc(alt)}" title="{esc(name)}">'


def _href(name: str) -> str:
    from urllib.parse import quote

    return quote(name)


def scenario_section(
    index: int,
    result: ScenarioResult,
    directory: str | Path,
    *,
    plots: Sequence[str] = (),
    videos: Sequence[Clip] = (),
    record: Any = None,
    record_error: str = "",
    scan: LogScan | None = None,
) -> str:
    """The HTML section of one scenario (record and log read from the directory when not
    given)."""
    d = Path(directory)
    base = result.file_stem
    if record is None and not record_error:
        record, record_error = load_record(d, base)
    if scan is None:
        scan = scenario_log(d, base, result, record)
    st = status(result)
    out = [
        f'<section class="scenario" id="s{index}">',
        f'<h2><span class="badge {st.lower()}">{st}</span> {esc(result.name)}</h2>',
    ]
    if result.description:
        out.append(f'<p class="desc">{esc(result.description)}</p>')
    out.append(
        f'<p class="where">{esc(_where(result, result.line))} &middot; seed {result.seed}'
        f" &middot; {_fmt(result.sim_time_s, '.2f')} s simulated</p>"
    )
    if result.ended is not Ending.COMPLETED:
        out.append(
            f'<p class="error">run {esc(result.ended.value)}: {esc(result.error or "-")}</p>'
        )
    out.append(_checks_table(index, result, d, videos))
    whole = [v for v in videos if not v.checks]
    for v in whole:
        out.append(f"<h3>The machine in motion, {_fmt(v.t0_s, '.1f')}-{_fmt(v.t1_s, '.1f')} s</h3>")
        out.append(_img(d, v.file, f"replay of {result.name}", "video"))
    if plots:
        out.append("<h3>Plots</h3><div class='plots'>")
        out += [_img(d, p, f"{result.name}: {p}") for p in plots]
        out.append("</div>")
    out.append(_timeline(result, record, scan, record_error))
    if scan is not None:
        out.append(_frames(scan))
    out.append(_files(d, base, plots, videos))
    out.append("</section>")
    return "\n".join(out)


def _checks_table(index: int, result: ScenarioResult, d: Path, videos: Sequence[Clip]) -> str:
    if not result.checks:
        return "<p>no checks</p>"
    by_check: dict[int, Clip] = {}
    for v in videos:
        if v.checks:
            by_check.setdefault(min(v.checks), v)
    rows = [
        "<table class='checks'><thead><tr><th>check</th><th>verdict</th><th>value</th>"
        "<th>limit</th><th>unit</th><th>at (s)</th><th>YAML</th><th>requirements</th>"
        "<th title='the patient the check compares against: entered (told to the firmware) "
        "or true (in the plant)'>patient</th><th>message</th></tr></thead><tbody>"
    ]
    for i, c in ordered_checks(result):
        verdict = "PASS" if c.passed else "FAIL"
        reqs = " ".join(f"<span class='req'>{esc(r)}</span>" for r in c.requirements) or "-"
        rows.append(
            f"<tr class='{verdict.lower()}' id='s{index}c{i}'><td>{esc(c.name)}</td>"
            f"<td>{verdict}</td><td class='num'>{_fmt(c.value)}</td>"
            f"<td class='num'>{_fmt(c.limit)}</td><td>{esc(c.unit)}</td>"
            f"<td class='num'>{_fmt(c.t_s, '.3f')}</td>"
            f"<td class='yaml'>{esc(_where(result, c.line))}</td><td>{reqs}</td>"
            f"<td>{esc(c.basis or '-')}</td><td class='msg'>{esc(c.message)}</td></tr>"
        )
        clip = by_check.get(i)
        if clip is not None:
            v = clip
            others = [result.checks[k].name for k in v.checks if k != i]
            also = f" (also for {esc(', '.join(others))})" if others else ""
            rows.append(
                f"<tr class='replay'><td colspan='10'>replay {_fmt(v.t0_s, '.1f')}-"
                f"{_fmt(v.t1_s, '.1f')} s{also}; ghost: the predicted handle path<br>"
                f"{_img(d, v.file, f'replay around {c.name}', 'video')}</td></tr>"
            )
    rows.append("</tbody></table>")
    return "\n".join(rows)


# -- the timeline -------------------------------------------------------------------------------

_STATE_COLOURS = {
    "Boot": "#bbbbbb",
    "Idle": "#d9d9d9",
    "Setup": "#9ecae1",
    "Ready": "#a1d99b",
    "Running": "#31a354",
    "Stopping": "#fdae6b",
    "Fault": "#de2d26",
    "EStopLatched": "#756bb1",
}


@dataclass(frozen=True)
class _Entry:
    t_s: float
    lane: str  # state, hmi, event, failure
    label: str
    detail: str = ""


def timeline_entries(
    result: ScenarioResult, record: Any, scan: LogScan | None
) -> tuple[list[tuple[float, float, str, str]], list[_Entry]]:
    """State segments (t0, t1, state, detail) and point entries, from the record and the log."""
    segments: list[tuple[float, float, str, str]] = []
    points: list[_Entry] = []
    end = float(result.sim_time_s)
    if record is not None:
        if len(record.t_s):
            end = max(end, float(record.t_s[-1]))
        tl = record.timeline
        key_prev: tuple[int, int, int] | None = None
        for k in range(len(tl)):
            key = (int(tl.state[k]), int(tl.mode[k]), int(tl.fault[k]))
            if key == key_prev:
                continue
            key_prev = key
            name = choice_name("controller.state.state", key[0])
            mode = choice_name("controller.state.mode", key[1])
            fault = choice_name("controller.state.fault", key[2])
            detail = f"mode {mode}" + (f", fault {fault}" if key[2] else "")
            t = float(tl.t_s[k])
            if segments:
                segments[-1] = (segments[-1][0], t, segments[-1][2], segments[-1][3])
            segments.append((t, end, name, detail))
        for e in record.events:
            points.append(_Entry(float(e.t_s), "event", str(e.kind), str(e.detail)))
        for r in record.refusals:
            cmd = choice_name("controller.reply.command", r.command)
            why = choice_name("controller.reply.reason", r.reason)
            points.append(_Entry(float(r.t_s), "hmi", f"{cmd} refused", why))
    if scan is not None:
        for cmd_edge in scan.commands:
            points.append(_Entry(cmd_edge.t_s, "hmi", cmd_edge.command, cmd_edge.detail))
    for c in result.failed_checks:
        if c.t_s is not None and math.isfinite(c.t_s):
            points.append(_Entry(float(c.t_s), "failure", c.name, c.summary()))
    points.sort(key=lambda e: e.t_s)
    return segments, points


_LANES = (("state", "controller"), ("hmi", "HMI"), ("event", "events"), ("failure", "failures"))


def _timeline(result: ScenarioResult, record: Any, scan: LogScan | None, record_error: str) -> str:
    segments, points = timeline_entries(result, record, scan)
    out = ["<h3>Timeline</h3>"]
    if record_error:
        out.append(f"<p class='error'>{esc(record_error)}</p>")
    if not segments and not points:
        out.append("<p>no run record or CAN log to draw a timeline from</p>")
        return "\n".join(out)
    end = max([result.sim_time_s, *(s[1] for s in segments), *(p.t_s for p in points), 1e-3])
    width, left, lane_h = 1000, 80, 26
    scale = (width - left - 10) / end

    def x(t: float) -> float:
        return left + max(0.0, t) * scale

    height = lane_h * len(_LANES) + 24
    svg = [
        f"<svg class='timeline' viewBox='0 0 {width} {height}' width='{width}' "
        f"height='{height}' xmlns='http://www.w3.org/2000/svg' font-size='11'>"
    ]
    lane_y = {lane: 4 + i * lane_h for i, (lane, _) in enumerate(_LANES)}
    for lane, label in _LANES:
        y = lane_y[lane]
        svg.append(f"<text x='4' y='{y + 15}'>{esc(label)}</text>")
        svg.append(
            f"<line x1='{left}' x2='{width - 10}' y1='{y + 11}' y2='{y + 11}' stroke='#ddd'/>"
        )
    y = lane_y["state"]
    for t0, t1, name, detail in segments:
        w = max(1.0, (t1 - t0) * scale)
        colour = _STATE_COLOURS.get(name, "#cccccc")
        svg.append(
            f"<rect x='{x(t0):.1f}' y='{y}' width='{w:.1f}' height='20' fill='{colour}'>"
            f"<title>{esc(f'{t0:.3f}-{t1:.3f} s: {name} ({detail})')}</title></rect>"
        )
        if w > 7 * len(name):
            svg.append(f"<text x='{x(t0) + 3:.1f}' y='{y + 14}'>{esc(name)}</text>")
    colours = {"hmi": "#3182bd", "event": "#e6550d", "failure": "#cb181d"}
    for p in points:
        y = lane_y[p.lane]
        cx = x(p.t_s)
        tip = esc(f"{p.t_s:.3f} s: {p.label} {p.detail}".strip())
        fill = colours[p.lane]
        if p.lane == "failure":
            svg.append(f"<path d='M{cx:.1f},{y + 2} l6,16 l-12,0 z' fill='{fill}'>")
            svg.append(f"<title>{tip}</title></path>")
        else:
            svg.append(f"<circle cx='{cx:.1f}' cy='{y + 11}' r='5' fill='{fill}'>")
            svg.append(f"<title>{tip}</title></circle>")
    ty = height - 6
    n_ticks = 10
    step = _nice_step(end / n_ticks)
    t = 0.0
    while t <= end + 1e-9:
        svg.append(f"<text x='{x(t):.1f}' y='{ty}' text-anchor='middle'>{t:g}</text>")
        t += step
    svg.append("</svg>")
    out.append("".join(svg))
    rows = ["<table class='events'><thead><tr><th>t (s)</th><th>what</th><th></th><th>detail</th>"]
    rows.append("</tr></thead><tbody>")
    merged = [_Entry(s[0], "state", s[2], s[3]) for s in segments] + points
    merged.sort(key=lambda e: e.t_s)
    names = dict(_LANES)
    for e in merged:
        rows.append(
            f"<tr class='lane-{e.lane}'><td class='num'>{e.t_s:.3f}</td><td>{esc(names[e.lane])}"
            f"</td><td>{esc(e.label)}</td><td>{esc(e.detail)}</td></tr>"
        )
    rows.append("</tbody></table>")
    out.append("<details><summary>timeline as a table ({} entries)</summary>{}</details>".format(
        len(merged), "\n".join(rows)))  # fmt: skip
    return "\n".join(out)


def _nice_step(raw: float) -> float:
    if raw <= 0:
        return 1.0
    mag = 10.0 ** math.floor(math.log10(raw))
    for m in (1.0, 2.0, 5.0, 10.0):
        if raw <= m * mag:
            return m * mag
    return 10.0 * mag


# -- the frame window ---------------------------------------------------------------------------


def _frames(scan: LogScan) -> str:
    out = []
    if scan.error:
        out.append(f"<p class='error'>{esc(scan.error)}</p>")
    w = scan.window
    if w is None:
        return "\n".join(out)
    out.append(
        f"<h3>CAN frames {w.t_lo_s:.3f}-{w.t_hi_s:.3f} s, around the first failure at "
        f"{w.t_center_s:.3f} s</h3>"
    )
    shown = len(w.frames)
    note = f"{w.total} frames in the window, {w.bad} failed a check"
    if shown < w.total:
        note += f"; showing {shown}: every failed one and the nearest to {w.t_center_s:.3f} s"
    out.append(f"<p>{esc(note)}. E2E as the bench's port checks it: DLC, CRC, ranges, "
               "rolling counter (primed from the frames just before the window).</p>")  # fmt: skip
    rows = [
        "<table class='frames'><thead><tr><th>t (s)</th><th>dir</th><th>id</th>"
        "<th>message</th><th>data</th><th>E2E</th><th>signals</th></tr></thead><tbody>"
    ]
    for f in w.frames:
        cls = "ok" if f.ok else "bad"
        sig = ", ".join(f"{k}={v}" for k, v in f.signals.items())
        verdict = "ok" if f.ok else f"FAIL {f.e2e}: {f.detail}"
        if f.ok and not f.protection:
            verdict = "ok (no counter/CRC)"
        mark = " now" if abs(f.t_s - w.t_center_s) < 1e-9 else ""
        rows.append(
            f"<tr class='{cls}{mark}'><td class='num'>{f.t_s:.6f}</td>"
            f"<td>{'Rx' if f.rx else 'Tx'}</td><td>0x{f.frame_id:03X}</td><td>{esc(f.name)}</td>"
            f"<td class='hex'>{f.data.hex(' ').upper()}</td><td class='e2e'>{esc(verdict)}</td>"
            f"<td class='sig'>{esc(sig)}</td></tr>"
        )
    rows.append("</tbody></table>")
    out.append("\n".join(rows))
    return "\n".join(out)


def _files(d: Path, base: str, plots: Sequence[str], videos: Sequence[Clip]) -> str:
    names = [
        f"{base}{LOG_SUFFIX}",
        f"{base}.npz",
        f"{base}.json",
        *plots,
        *(v.file for v in videos),
    ]
    links = [f"<li><a href='{esc(_href(n))}'>{esc(n)}</a></li>" for n in names if (d / n).is_file()]
    if not links:
        return ""
    return "<h3>Files</h3><ul class='files'>" + "".join(links) + "</ul>"


# -- the page -----------------------------------------------------------------------------------


def load_requirements(path: str | Path | None = None) -> dict[str, str]:
    """``id -> statement`` from ``assets/requirements.yaml`` (empty when there is none).

    Accepts a list of ``{id, statement}`` mappings, or such a list under ``requirements``.
    """
    import yaml

    if path is None:
        from bench.device import assets_dir

        path = assets_dir() / REQUIREMENTS_FILE
    p = Path(path)
    if not p.is_file():
        return {}
    try:
        data = yaml.safe_load(p.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as exc:
        log.warning("%s: cannot read the requirements: %s", p, exc)
        return {}
    if isinstance(data, Mapping):
        data = data.get("requirements", [])
    out: dict[str, str] = {}
    for item in data if isinstance(data, list) else []:
        if isinstance(item, Mapping) and "id" in item:
            out[str(item["id"])] = str(item.get("statement", "") or "")
    return out


def trace_table(results: Sequence[ScenarioResult], statements: Mapping[str, str]) -> str:
    """Requirement -> the checks that verify it -> PASS when every one of them passed."""
    by_req: dict[str, list[tuple[int, ScenarioResult, int, CheckResult]]] = {}
    for si, r in enumerate(results):
        for ci, c in enumerate(r.checks):
            for req in c.requirements:
                by_req.setdefault(req, []).append((si, r, ci, c))
    if not by_req:
        return ""
    rows = [
        "<section id='trace'><h2>Traceability</h2><table class='trace'><thead><tr>"
        "<th>requirement</th><th>statement</th><th>verdict</th><th>checks</th></tr></thead><tbody>"
    ]
    for req in sorted(by_req):
        checks = by_req[req]
        ok = all(c.passed for _, _, _, c in checks)
        items = "<br>".join(
            f"<a href='#s{si}c{ci}'>{esc(r.name)}: {esc(c.name)}</a> "
            f"({'PASS' if c.passed else 'FAIL'}, {esc(_where(r, c.line))})"
            for si, r, ci, c in checks
        )
        verdict = "PASS" if ok else "FAIL"
        rows.append(
            f"<tr class='{verdict.lower()}'><td class='req'>{esc(req)}</td>"
            f"<td>{esc(statements.get(req, ''))}</td><td>{verdict}</td><td>{items}</td></tr>"
        )
    rows.append("</tbody></table></section>")
    return "\n".join(rows)


def summary_table(results: Sequence[ScenarioResult]) -> str:
    rows = [
        "<table class='summary'><thead><tr><th>scenario</th><th>verdict</th><th>checks</th>"
        "<th>sim s</th><th>wall s</th><th>frames</th><th>bus %</th><th>seed</th></tr></thead>"
        "<tbody>"
    ]
    for i, r in enumerate(results):
        st = status(r)
        ok = sum(c.passed for c in r.checks)
        rows.append(
            f"<tr class='{st.lower()}'><td><a href='#s{i}'>{esc(r.name)}</a></td><td>{st}</td>"
            f"<td class='num'>{ok}/{len(r.checks)}</td>"
            f"<td class='num'>{_fmt(r.sim_time_s, '.2f')}</td>"
            f"<td class='num'>{_fmt(r.wall_time_s, '.2f')}</td><td class='num'>{r.frames}</td>"
            f"<td class='num'>{_fmt(r.bus_load_pct, '.1f')}</td><td class='num'>{r.seed}</td></tr>"
        )
    rows.append("</tbody></table>")
    return "\n".join(rows)


_CSS = """
body{font-family:system-ui,sans-serif;margin:1em 2em;color:#222;max-width:1400px}
table{border-collapse:collapse;margin:.5em 0;font-size:13px}
th,td{border:1px solid #ccc;padding:2px 6px;text-align:left;vertical-align:top}
th{background:#f0f0f0}td.num{text-align:right;font-variant-numeric:tabular-nums}
tr.fail td,tr.error td,tr.interrupted td,tr.bad td,tr.pending td,tr.unknown td{background:#fde0dd}
tr.pass td:nth-child(2){color:#1a7f37}tr.fail td:nth-child(2){color:#b00;font-weight:bold}
.badge{padding:1px 8px;border-radius:4px;color:#fff;font-size:14px}
.badge.pass{background:#1a7f37}.badge.fail,.badge.error{background:#b00}
.badge.interrupted,.badge.pending,.badge.unknown{background:#a60}
.where,.desc{color:#555;margin:.2em 0}.error{color:#b00;font-weight:bold}
.plots img{max-width:100%;margin:4px;border:1px solid #eee}
img.video{max-width:100%;border:1px solid #888}
td.hex,td.sig,td.yaml{font-family:monospace;font-size:12px}td.msg{font-size:12px}
tr.now td{outline:2px solid #b00}span.req{background:#eef;padding:0 4px;margin-right:3px}
section.scenario{border-top:2px solid #888;margin-top:2em}
svg.timeline{border:1px solid #ddd;max-width:100%;height:auto}
"""

# counts the images that decoded, for a test (and for a human: a broken page says so)
_SCRIPT = """
<script>
window.addEventListener('load', function () {
  var imgs = document.images, ok = 0;
  for (var i = 0; i < imgs.length; i++) { if (imgs[i].complete && imgs[i].naturalWidth > 0) ok++; }
  var el = document.getElementById('images-loaded');
  el.textContent = ok + '/' + imgs.length;
  el.setAttribute('data-loaded', ok); el.setAttribute('data-total', imgs.length);
});
</script>
"""


def page(
    results: Sequence[ScenarioResult],
    sections: Sequence[str],
    *,
    finished: bool,
    started_utc: str = "",
    updated_utc: str = "",
    meta: Mapping[str, Any] | None = None,
    statements: Mapping[str, str] | None = None,
) -> str:
    """The whole page from the scenario sections (:func:`scenario_section`)."""
    passed = sum(r.passed for r in results)
    state = "finished" if finished else "not finished: the report may be partial"
    meta_txt = ", ".join(f"{k}={v}" for k, v in (meta or {}).items())
    statements = load_requirements() if statements is None else statements
    head = [
        "<!DOCTYPE html>",
        "<html lang='en'><head><meta charset='utf-8'>",
        f"<title>crawl-bench: {passed}/{len(results)} passed</title>",
        f"<style>{_CSS}</style></head><body>",
        "<h1>crawl-bench report</h1>",
        f"<p class='run'>{passed}/{len(results)} scenarios passed &middot; run {esc(state)}"
        f" &middot; started {esc(started_utc or '-')} &middot; updated {esc(updated_utc or '-')}"
        + (f" &middot; {esc(meta_txt)}" if meta_txt else "")
        + "</p>",
        "<p class='loaded'>images loaded: <span id='images-loaded'>?</span></p>",
        summary_table(results),
    ]
    tail = [trace_table(results, statements), _SCRIPT, "</body></html>"]
    return "\n".join([*head, *sections, *tail]) + "\n"


def write_index(directory: str | Path) -> Path:
    """Build ``index.html`` from a report directory as it is (``bench show DIR --html``)."""
    from bench.report.json_report import read_report

    d = Path(directory)
    report = read_report(d)
    d = report.path.parent
    sections = []
    for i, r in enumerate(report.results):
        sections.append(
            scenario_section(
                i,
                r,
                d,
                plots=report.plots.get(r.name, ()),
                videos=find_videos(d, r),
            )
        )
    text = page(
        report.results,
        sections,
        finished=report.finished,
        started_utc=report.started_utc,
        updated_utc=report.updated_utc,
        meta=report.meta,
    )
    return atomic_write_text(d / INDEX_HTML, text)


def find_videos(directory: Path, result: ScenarioResult) -> list[Clip]:
    """The replays beside the page for ``result`` (see :func:`bench.report.video.clip_name`)."""
    base = result.file_stem
    out = []
    for p in sorted(directory.glob(f"{base}_replay_*.gif")):
        v = parse_clip_name(base, p.name)
        if v is not None and all(c < len(result.checks) for c in v.checks):
            out.append(v)
    return out


def scenario_log(directory: Path, base: str, result: ScenarioResult, record: Any) -> LogScan | None:
    """The scenario's CAN log read once, with the frame window round its first failure."""
    p = directory / f"{base}{LOG_SUFFIX}"
    return scan_log(p, failure_time(result, record)) if p.is_file() else None


def setup_track(scan: LogScan | None) -> SetupTrack | None:
    """The setup-axis positions the log's setup status frames report (None: none)."""
    if scan is None or not scan.setup_t_s:
        return None
    return SetupTrack(np.asarray(scan.setup_t_s), np.asarray(scan.setup_m, dtype=np.float64))


def state_label(state: int, mode: int, fault: int) -> str:
    """``Running (PassiveSync)``, ``Fault (fault ForceCap)``: the DBC's names."""
    name = choice_name("controller.state.state", state)
    if fault:
        return f"{name} (fault {choice_name('controller.state.fault', fault)})"
    if mode:
        return f"{name} ({choice_name('controller.state.mode', mode)})"
    return name
