"""``sil:PATH``: a C firmware built as a shared library with ``bench_fw.h``, stepped in lockstep.

The library runs in a child process (:mod:`bench.firmware.sil_host`, cffi in ABI mode), one
round trip over a pipe per control period: the frames that arrived on the bus since the last
step with their arrival times and the step's bench time go in, the frames the step queued come
back and are put on the bus stamped with bench time. The bench side reads and writes raw frames
on its own connection to the run's bus; it never decodes or checks them (the firmware does).

A library that segfaults, aborts, trips a sanitizer, exits or stops returning from a step ends
the scenario with :class:`~bench.firmware.FirmwareDied` naming the cause; the child's whole
output is kept in ``<log stem>.firmware.txt`` next to the CAN log. A library built with
``-fsanitize=address`` gets its runtime preloaded into the child (found from the library's
``DT_NEEDED`` entries), with ``ASAN_OPTIONS=detect_leaks=0:abort_on_error=1`` (the Python host
leaks by design) and ``UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1``; build with
``-fno-sanitize-recover=undefined`` so that undefined behaviour stops the firmware.

``BENCH_SIL_STEP_TIMEOUT_S`` (default 5) is how long a step may take in wall time.
"""

from __future__ import annotations

import contextlib
import logging
import mmap
import os
import re
import select
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

import can

from bench.canbus.virtual import new_message
from bench.firmware.api import FEATURES, Firmware, FirmwareContext, FirmwareDied, FirmwareError

log = logging.getLogger(__name__)

TIMEOUT_ENV = "BENCH_SIL_STEP_TIMEOUT_S"
DEFAULT_STEP_TIMEOUT_S = 5.0
LOAD_TIMEOUT_S = 60.0  # starting Python, loading cffi and the library, bench_fw_init
API_VERSION = 1  # BENCH_FW_API_VERSION of bench_fw.h (a test keeps the two equal)
ASAN_OPTIONS = "detect_leaks=0:abort_on_error=1"
UBSAN_OPTIONS = "halt_on_error=1:print_stacktrace=1"
MAX_RX = 10_000  # frames handed over per step, at most (as CanPort.max_poll)

# the wire protocol (see bench/firmware/sil_host.py)
OP_STEP, OP_QUIT = 1, 2
REPLY_HELLO, REPLY_FRAMES, REPLY_ERROR = 1, 2, 3
PHASES = ("waiting", "loading", "bench_fw_info", "bench_fw_init", "bench_fw_rx",
          "bench_fw_step", "bench_fw_tx")  # fmt: skip
STEP_HEAD = struct.Struct("<BQI")
REPLY_HEAD = struct.Struct("<BI")
FRAME = struct.Struct("<IBBBB8s")
EFF, RTR, ERR = 0x80000000, 0x40000000, 0x20000000


def include_dir() -> Path:
    """The directory that holds ``bench_fw.h``."""
    return Path(__file__).resolve().parent / "include"


def header_path() -> Path:
    return include_dir() / "bench_fw.h"


# ------------------------------------------------------------------------------------ ELF
@dataclass(frozen=True)
class ElfInfo:
    """What the loader checks of a file before it starts a child for it."""

    kind: str  # "shared library", "executable", "relocatable object", ...
    needed: tuple[str, ...]  # DT_NEEDED sonames


_ET = {1: "relocatable object", 2: "executable", 3: "shared library", 4: "core file"}
PT_LOAD, PT_DYNAMIC = 1, 2
DT_NULL, DT_NEEDED, DT_STRTAB, DT_FLAGS_1 = 0, 1, 5, 0x6FFFFFFB
DF_1_PIE = 0x08000000


def read_elf(path: Path) -> ElfInfo:
    """The ELF type and ``DT_NEEDED`` entries of ``path``; ValueError saying what it is not."""
    data = path.read_bytes()
    if data[:4] != b"\x7fELF":
        raise ValueError("not an ELF file (a shared library built with -shared is)")
    if data[4] not in (1, 2) or data[5] not in (1, 2):
        raise ValueError("an ELF file of unknown class or byte order")
    wide = data[4] == 2
    e = "<" if data[5] == 1 else ">"
    try:
        if wide:
            e_type, _, _, _, phoff, _, _, _, phentsize, phnum = struct.unpack_from(
                e + "HHIQQQIHHH", data, 16
            )
        else:
            e_type, _, _, _, phoff, _, _, _, phentsize, phnum = struct.unpack_from(
                e + "HHIIIIIHHH", data, 16
            )
        loads: list[tuple[int, int, int]] = []  # (vaddr, offset, filesz)
        dynamic: tuple[int, int] | None = None
        for i in range(phnum):
            at = phoff + i * phentsize
            if wide:
                p_type, _, off, vaddr, _, filesz = struct.unpack_from(e + "IIQQQQ", data, at)
            else:
                p_type, off, vaddr, _, filesz = struct.unpack_from(e + "IIIII", data, at)
            if p_type == PT_LOAD:
                loads.append((vaddr, off, filesz))
            elif p_type == PT_DYNAMIC:
                dynamic = (off, filesz)
        needed_at: list[int] = []
        strtab = None
        flags1 = 0
        if dynamic is not None:
            fmt = e + ("qQ" if wide else "iI")
            size = struct.calcsize(fmt)
            off, filesz = dynamic
            for at in range(off, off + filesz - size + 1, size):
                tag, val = struct.unpack_from(fmt, data, at)
                if tag == DT_NULL:
                    break
                if tag == DT_NEEDED:
                    needed_at.append(val)
                elif tag == DT_STRTAB:
                    strtab = val
                elif tag == DT_FLAGS_1:
                    flags1 = val
        needed: list[str] = []
        if strtab is not None:
            base = next((o + strtab - v for v, o, n in loads if v <= strtab < v + n), None)
            for rel in needed_at if base is not None else ():
                assert base is not None
                end = data.index(b"\0", base + rel)
                needed.append(data[base + rel : end].decode("utf-8", "replace"))
    except (struct.error, ValueError) as exc:
        raise ValueError(f"a damaged ELF file ({exc})") from None
    kind = _ET.get(e_type, f"ELF type {e_type}")
    if e_type == 3 and flags1 & DF_1_PIE:
        kind = "executable"
    return ElfInfo(kind, tuple(needed))


def asan_runtime(lib: Path, needed: tuple[str, ...]) -> str | None:
    """The AddressSanitizer runtime ``lib`` needs, as a path (or a soname for ld.so to find)."""
    soname = next((n for n in needed if "asan" in n), None)
    if soname is None:
        return None
    ldd = shutil.which("ldd")
    if ldd is not None:
        try:
            out = subprocess.run(
                [ldd, str(lib)], capture_output=True, text=True, timeout=30, check=False
            ).stdout
        except (OSError, subprocess.SubprocessError):
            out = ""
        for line in out.splitlines():
            m = re.match(r"\s*(\S+)\s+=>\s+(.*?)\s*(\(0x[0-9a-f]+\))?$", line)
            if m and m.group(1) == soname:
                if m.group(2) == "not found":
                    raise FirmwareError(
                        f"needs {soname} (the AddressSanitizer runtime), which is not installed"
                    )
                return m.group(2)
    return soname  # ld.so finds a bare soname in LD_PRELOAD as it finds a DT_NEEDED entry


def child_env(lib: Path, needed: tuple[str, ...]) -> dict[str, str]:
    """The environment of the child: the sanitizer runtime and options, nothing else changed."""
    env = dict(os.environ)
    runtime = asan_runtime(lib, needed)
    if runtime is not None:
        env["LD_PRELOAD"] = ":".join(p for p in (runtime, env.get("LD_PRELOAD")) if p)
    # the bench's options first: a user's own ASAN_OPTIONS come after and win
    env["ASAN_OPTIONS"] = ":".join(p for p in (ASAN_OPTIONS, env.get("ASAN_OPTIONS")) if p)
    env["UBSAN_OPTIONS"] = ":".join(p for p in (UBSAN_OPTIONS, env.get("UBSAN_OPTIONS")) if p)
    return env


_SANITIZER = re.compile(r"((?:Address|Leak|Thread|Memory|UndefinedBehavior)Sanitizer): (.*)")
_UBSAN = re.compile(r"(\S+:\d+:\d+): runtime error: (.*)")


def sanitizer_report(text: str) -> str | None:
    """The first line of a sanitizer's report in the child's output, shortened, or None."""
    for line in text.splitlines():
        m = _UBSAN.search(line)
        if m:
            return f"UndefinedBehaviorSanitizer: {m.group(2).strip()} ({m.group(1)})"
        m = _SANITIZER.search(line)
        if m and not line.lstrip().startswith("SUMMARY"):
            what = re.sub(r" at pc 0x[0-9a-f]+.*", "", m.group(2).strip())
            where = re.search(rf"SUMMARY: {m.group(1)}: \S+ (.+)", text)
            return f"{m.group(1)}: {what}" + (f" ({where.group(1).strip()})" if where else "")
    return None


def _signal_text(sig: int) -> str:
    try:
        name = signal.Signals(sig).name
    except ValueError:
        return f"signal {sig}"
    desc = signal.strsignal(sig) or ""
    return f"{name} ({desc.lower()})" if desc else name


def step_timeout_s() -> float:
    """``BENCH_SIL_STEP_TIMEOUT_S`` or the default; FirmwareError when it is not a number > 0."""
    raw = os.environ.get(TIMEOUT_ENV)
    if raw is None or not raw.strip():
        return DEFAULT_STEP_TIMEOUT_S
    try:
        value = float(raw)
    except ValueError:
        value = float("nan")
    if not (value > 0 and value < float("inf")):
        raise FirmwareError(f"{TIMEOUT_ENV}={raw!r}: expected a number of seconds > 0")
    return value


# ----------------------------------------------------------------------------- firmware
class SilFirmware:
    """A C library in a child process, stepped in lockstep (see the module docstring)."""

    lockstep = True

    def __init__(self, spec: str, path: Path, ctx: FirmwareContext, step_timeout: float) -> None:
        self.spec = spec
        self.path = path
        self.clock = ctx.clock
        self.step_timeout_s = step_timeout
        self.name = ""
        self.period_s = 0.0
        self.features: frozenset[str] = frozenset()
        self.steps = 0
        self.step_wall_s = 0.0  # wall time of the steps, bus included (benchmarks read them)
        self.library_wall_s = 0.0  # of which inside the library's rx, step and tx calls
        self._death: str | None = None
        self._closed = False
        self._proc: subprocess.Popen[bytes] | None = None
        self._bus: can.BusABC | None = None
        self._req = self._rep = -1
        self._last_us = 0
        self._drain: Any = None  # FastVirtualBus.drain: the waiting frames in one call
        self.log_path = Path(f"{ctx.log_stem}.firmware.txt") if ctx.log_stem is not None else None
        self._log: IO[bytes] = (
            open(self.log_path, "a+b") if self.log_path is not None else tempfile.TemporaryFile()  # noqa: SIM115
        )
        if self.log_path is not None:
            self._log.truncate(0)
        self._phase_file = tempfile.TemporaryFile()  # noqa: SIM115
        self._phase: mmap.mmap | None = None
        try:
            self._start(ctx)
        except BaseException:
            self.close()
            raise

    # -- start ----------------------------------------------------------------------------
    def _problem(self, text: str) -> FirmwareError:
        return FirmwareError(f"firmware '{self.spec}': {text}")

    def _start(self, ctx: FirmwareContext) -> None:
        try:
            elf = read_elf(self.path)
        except ValueError as exc:
            raise self._problem(str(exc)) from None
        if elf.kind != "shared library":
            article = "an" if elf.kind[0] in "aeiou" else "a"
            raise self._problem(
                f"is {article} {elf.kind}, not a shared library (link it with -shared)"
            )
        try:
            env = child_env(self.path, elf.needed)
        except FirmwareError as exc:
            raise self._problem(str(exc)) from None
        os.ftruncate(self._phase_file.fileno(), mmap.PAGESIZE)
        self._phase = mmap.mmap(self._phase_file.fileno(), mmap.PAGESIZE)
        req_r, req_w = os.pipe()
        rep_r, rep_w = os.pipe()
        host = Path(__file__).resolve().parent / "sil_host.py"
        fds = (req_r, rep_w, self._phase_file.fileno())
        self._log.write(f"bench: loading {self.path}\n".encode())
        self._log.flush()
        try:
            self._proc = subprocess.Popen(
                [sys.executable, str(host), str(self.path), str(header_path()),
                 str(req_r), str(rep_w), str(self._phase_file.fileno())],
                pass_fds=fds,
                stdin=subprocess.DEVNULL,
                stdout=self._log,
                stderr=self._log,
                env=env,
                start_new_session=True,  # Ctrl-C reaches the bench, which closes the child
            )  # fmt: skip
        finally:
            os.close(req_r)
            os.close(rep_w)
        self._req, self._rep = req_w, rep_r
        kind, payload = self._reply(LOAD_TIMEOUT_S, loading=True)
        if kind == REPLY_ERROR:
            raise self._problem(payload.decode("utf-8", "replace"))
        if kind != REPLY_HELLO or len(payload) < 8:
            raise self._problem("the host sent no greeting (a bench bug)")
        api, period_us = struct.unpack_from("<II", payload)
        texts = payload[8:].split(b"\0")
        if api != API_VERSION:
            raise self._problem(
                f"built for bench_fw.h API version {api}, the bench speaks {API_VERSION} "
                '(rebuild it with -I"$(bench include-dir)")'
            )
        if period_us == 0:
            raise self._problem("bench_fw_info()->period_us is 0")
        self.name = texts[0].decode("utf-8", "replace") if texts else ""
        raw = texts[1].decode("utf-8", "replace") if len(texts) > 1 else ""
        feats = [f.strip() for f in raw.split(",") if f.strip()]
        unknown = sorted(set(feats) - set(FEATURES))
        if unknown:
            raise self._problem(
                f"bench_fw_info()->features names unknown features {', '.join(unknown)} "
                f"(known: {', '.join(FEATURES)})"
            )
        self.features = frozenset(feats)
        self.period_s = period_us / 1e6
        self._bus = ctx.open_bus()
        self._drain = getattr(self._bus, "drain", None)
        self._last_us = self.clock.now_ns // 1000

    # -- the pipe -------------------------------------------------------------------------
    def _read(self, n: int, deadline: float, loading: bool) -> bytes:
        chunks: list[bytes] = []
        while n > 0:
            left = deadline - time.monotonic()
            ready = select.select([self._rep], [], [], max(left, 0.0))[0] if left > 0 else []
            if not ready:
                self._hung(loading)
            b = os.read(self._rep, n)
            if not b:
                self._died(loading)
            chunks.append(b)
            n -= len(b)
        return b"".join(chunks)

    def _reply(self, timeout_s: float, loading: bool = False) -> tuple[int, bytes]:
        deadline = time.monotonic() + timeout_s
        kind, length = REPLY_HEAD.unpack(self._read(REPLY_HEAD.size, deadline, loading))
        return kind, self._read(length, deadline, loading) if length else b""

    def _where(self, loading: bool) -> str:
        phase = PHASES[self._phase[0]] if self._phase is not None and self._phase[0] < len(
            PHASES) else "the host"  # fmt: skip
        at = "" if loading else f" at t={self.clock.now_s:.3f} s"
        return f"in {phase}{at}"

    def _output(self) -> str:
        try:
            self._log.flush()
            return os.pread(self._log.fileno(), 1 << 20, 0).decode("utf-8", "replace")
        except OSError:
            return ""

    def _died(self, loading: bool) -> None:
        """The child closed the pipe: it exited or was killed. Raise what a user should read."""
        where = self._where(loading)
        proc = self._proc
        rc = None
        if proc is not None:
            try:
                rc = proc.wait(timeout=10.0)
            except subprocess.TimeoutExpired:
                proc.kill()
                rc = proc.wait()
        report = sanitizer_report(self._output())
        if report is not None:
            reason = f"{report} {where}"
        elif rc is not None and rc < 0:
            reason = f"killed by {_signal_text(-rc)} {where}"
        else:
            reason = f"exited with status {rc} {where}"
        self._end(reason, loading)

    def _hung(self, loading: bool) -> None:
        where = self._where(loading)
        limit = LOAD_TIMEOUT_S if loading else self.step_timeout_s
        what = "loading" if loading else "step"
        if self._proc is not None and self._proc.poll() is None:
            self._proc.kill()
            self._proc.wait()
        self._end(f"{what} did not return within {limit:g} s of wall time ({where}; killed)",
                  loading)  # fmt: skip

    def _end(self, reason: str, loading: bool) -> None:
        self._death = reason
        try:
            self._log.write(f"bench: firmware died: {reason}\n".encode())
            self._log.flush()
        except (OSError, ValueError):
            pass
        if loading:
            raise self._problem(f"died while loading: {reason}")
        raise FirmwareDied(reason)

    # -- the Firmware protocol ------------------------------------------------------------
    def step(self) -> None:
        if self._death is not None:
            raise FirmwareDied(self._death)
        wall0 = time.perf_counter()
        now_us = self.clock.now_ns // 1000
        frames, times = self._arrived(now_us)
        n = len(times)
        request = bytearray(STEP_HEAD.size + n * (FRAME.size + 8))
        STEP_HEAD.pack_into(request, 0, OP_STEP, now_us, n)
        at = STEP_HEAD.size
        for msg in frames:
            can_id = msg.arbitration_id | (EFF if msg.is_extended_id else 0)
            can_id |= (RTR if msg.is_remote_frame else 0) | (ERR if msg.is_error_frame else 0)
            size = msg.dlc if msg.is_remote_frame else len(msg.data)
            FRAME.pack_into(request, at, can_id & 0xFFFFFFFF, min(size, 8), 0, 0, 0,
                            bytes(msg.data[:8]))  # fmt: skip
            at += FRAME.size
        struct.pack_into(f"<{n}Q", request, at, *times)
        try:
            view = memoryview(request)
            while view:
                view = view[os.write(self._req, view) :]
        except OSError:  # a broken pipe: the child is gone
            self._died(False)
        kind, payload = self._reply(self.step_timeout_s)
        if kind == REPLY_ERROR:
            self._end(payload.decode("utf-8", "replace"), False)
        self._last_us = now_us
        (inside,) = struct.unpack_from("<d", payload)
        self.library_wall_s += inside
        self._send(memoryview(payload)[8:], now_us / 1e6)
        self.steps += 1
        self.step_wall_s += time.perf_counter() - wall0

    def _arrived(self, now_us: int) -> tuple[list[can.Message], list[int]]:
        """The frames waiting on the bus, with arrival times within this step's window."""
        bus = self._bus
        assert bus is not None
        got: list[can.Message] | None = self._drain(MAX_RX) if self._drain is not None else None
        if got is None:
            got = []
            for _ in range(MAX_RX):
                try:
                    msg = bus.recv(timeout=0)
                except Exception as exc:  # a broken backend must not stop the run
                    log.warning("%s: recv failed: %s", self.spec, exc)
                    break
                if msg is None:
                    break
                got.append(msg)
        lo = self._last_us
        times = []
        for msg in got:
            t = round(msg.timestamp * 1e6)
            times.append(t if lo <= t <= now_us else now_us)  # wall-clock stamps: now
        return got, times

    def _send(self, payload: bytes | memoryview, now_s: float) -> None:
        bus = self._bus
        assert bus is not None
        for can_id, size, _, _, _, data in FRAME.iter_unpack(payload):
            size = min(size, 8)
            if can_id & (EFF | RTR | ERR) == 0:  # a standard data frame: the fast constructor
                msg = new_message(can_id & 0x7FF, data[:size], now_s)
            elif can_id & ERR:
                continue  # a firmware cannot put an error frame on the bus
            else:
                msg = can.Message(
                    timestamp=now_s,
                    arbitration_id=can_id & (0x1FFFFFFF if can_id & EFF else 0x7FF),
                    is_extended_id=bool(can_id & EFF),
                    is_remote_frame=bool(can_id & RTR),
                    dlc=size,
                    data=None if can_id & RTR else data[:size],
                )
            try:
                bus.send(msg)
            except Exception as exc:  # as CanPort: a failed send is logged, the run goes on
                log.warning("%s: send of 0x%03X failed: %s", self.spec, msg.arbitration_id, exc)

    def died(self) -> str | None:
        return self._death

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        proc = self._proc
        if proc is not None and proc.poll() is None and self._req >= 0:
            with contextlib.suppress(OSError):  # it may be dying already
                os.write(self._req, STEP_HEAD.pack(OP_QUIT, 0, 0))
            try:
                proc.wait(timeout=2.0)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        for fd in (self._req, self._rep):
            if fd >= 0:
                os.close(fd)
        self._req = self._rep = -1
        if self._phase is not None:
            self._phase.close()
        self._phase_file.close()
        self._log.close()
        if self._bus is not None:
            self._bus.shutdown()


def make_sil(arg: str, ctx: FirmwareContext) -> Firmware:
    """``sil:PATH``: the library at PATH (relative to the working directory)."""
    path = Path(arg).expanduser()
    spec = f"sil:{arg}"
    if not path.exists():
        raise FirmwareError(f"firmware '{spec}': no such file {path}")
    if not path.is_file():
        raise FirmwareError(f"firmware '{spec}': {path} is not a file")
    return SilFirmware(spec, path.resolve(), ctx, step_timeout_s())
