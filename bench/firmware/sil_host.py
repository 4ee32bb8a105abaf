"""The child process of a ``sil:`` firmware: loads the C library with cffi and steps it.

    python sil_host.py LIBRARY HEADER REQUEST_FD REPLY_FD PHASE_FD

It is started by :mod:`bench.firmware.sil` (never by hand) and imports nothing of the bench, so
that the library's crash, sanitizer report or endless loop only ever takes this process down.
The library is loaded in cffi's ABI mode with a ``cdef`` read from ``bench_fw.h`` itself.

The pipes carry a compact binary protocol (all little-endian):

* bench -> host, one request per step: ``<BQI`` (``OP_STEP``, now_us, n) then n frames of 16
  bytes in ``struct bench_can_frame`` layout, then the n arrival times as ``<nQ``;
  or the same header with ``OP_QUIT``.
* host -> bench, one reply per request: ``<BI`` (kind, length) and ``length`` bytes:
  ``REPLY_HELLO`` (once, after loading: ``<II`` api version and period, then the name and the
  features, each NUL-terminated), ``REPLY_FRAMES`` (``<d``, the seconds of wall time the step
  spent in the library, for benchmarks, then the frames the step queued, 16 bytes each) or
  ``REPLY_ERROR`` (one line of UTF-8; the host then exits).

Before each call into the library the host writes the call's number into the first byte of
the shared phase file, so that the bench can say where the library died.
"""

from __future__ import annotations

import mmap
import os
import re
import struct
import sys
import time
from typing import Any

OP_STEP, OP_QUIT = 1, 2
REPLY_HELLO, REPLY_FRAMES, REPLY_ERROR = 1, 2, 3
#: what the phase byte means (the bench names the call in a crash report)
PHASES = ("waiting", "loading", "bench_fw_info", "bench_fw_init", "bench_fw_rx",
          "bench_fw_step", "bench_fw_tx")  # fmt: skip
P_WAIT, P_LOAD, P_INFO, P_INIT, P_RX, P_STEP, P_TX = range(len(PHASES))
FRAME_SIZE = 16
MAX_TX = 4096  # frames one step may queue (more: a runaway firmware)
SYMBOLS = ("bench_fw_info", "bench_fw_init", "bench_fw_rx", "bench_fw_step", "bench_fw_tx")
STEP_HEAD = struct.Struct("<BQI")
REPLY_HEAD = struct.Struct("<BI")


def cdef_of(header_text: str) -> str:
    """The declarations of ``bench_fw.h`` in the C subset cffi's ``cdef`` reads.

    Comments, C++ guards, preprocessor lines other than integer ``#define`` constants, and
    attributes are dropped; a ``U`` suffix is dropped from the constants.
    """
    text = re.sub(r"/\*.*?\*/", " ", header_text, flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    out: list[str] = []
    skip = 0  # depth inside #ifdef __cplusplus or #if defined(...) blocks
    for line in text.splitlines():
        s = line.strip()
        if s.startswith("#"):
            directive = s[1:].strip()
            if directive.startswith(("if", "ifdef", "ifndef")):
                if skip or "__cplusplus" in directive or "defined(" in directive:
                    skip += 1
                continue
            if directive.startswith("endif"):
                skip = max(0, skip - 1)
                continue
            if skip:
                continue
            m = re.fullmatch(
                r"define\s+(\w+)\s+\(?\s*((?:0x)?[0-9A-Fa-f]+)[uUlL]*\s*\)?", directive
            )
            if m:
                out.append(f"#define {m.group(1)} {m.group(2)}")
            continue
        if not skip and s:
            out.append(line)
    body = "\n".join(out)
    body = re.sub(r"__attribute__\s*\(\((?:[^()]|\([^()]*\))*\)\)", "", body)
    body = re.sub(r"\bBENCH_FW_EXPORT\b", "", body)
    return body


class _Pipe:
    def __init__(self, fd_in: int, fd_out: int) -> None:
        self.fd_in, self.fd_out = fd_in, fd_out

    def read_exact(self, n: int) -> bytes | None:
        chunks = []
        while n > 0:
            b = os.read(self.fd_in, n)
            if not b:
                return None
            chunks.append(b)
            n -= len(b)
        return b"".join(chunks)

    def reply(self, kind: int, payload: bytes | memoryview = b"") -> None:
        data = REPLY_HEAD.pack(kind, len(payload)) + bytes(payload)
        view = memoryview(data)
        while view:
            n = os.write(self.fd_out, view)
            view = view[n:]


def _die_with_parent() -> None:
    """Linux: be killed when the bench dies, even in the middle of an endless step."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes
        import signal

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL))  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass  # the pipe's end-of-file still ends a host that is waiting


def main(argv: list[str]) -> int:
    _die_with_parent()
    lib_path, header_path = argv[0], argv[1]
    pipe = _Pipe(int(argv[2]), int(argv[3]))
    phase_fd = int(argv[4])
    phase = mmap.mmap(phase_fd, mmap.PAGESIZE)

    def fail(message: str) -> int:
        pipe.reply(REPLY_ERROR, message.encode("utf-8", "replace"))
        return 1

    try:
        return _serve(lib_path, header_path, pipe, phase, fail)
    except BrokenPipeError:  # the bench is gone
        return 0
    except Exception as exc:  # a bug of the host: said in one line, the traceback in the log
        import traceback

        traceback.print_exc()
        return fail(f"the sil host failed: {type(exc).__name__}: {exc}")


def _serve(lib_path: str, header_path: str, pipe: _Pipe, phase: mmap.mmap, fail: Any) -> int:
    phase[0] = P_LOAD
    try:
        import cffi
    except ImportError:
        return fail("cffi is not installed (pip install cffi)")
    ffi = cffi.FFI()
    try:
        with open(header_path, encoding="utf-8") as f:
            ffi.cdef(cdef_of(f.read()))
    except Exception as exc:  # the bench's own header: a bench bug, said plainly
        return fail(f"cannot read the API header {header_path}: {exc}")
    try:
        lib = ffi.dlopen(lib_path)
    except OSError as exc:
        return fail(f"cannot load the library: {exc}")
    missing = []
    for name in SYMBOLS:
        try:
            getattr(lib, name)
        except (AttributeError, OSError, cffi.FFIError):
            missing.append(name)
    if missing:
        return fail(f"the library does not export {', '.join(missing)} (see bench_fw.h)")
    phase[0] = P_INFO
    info = lib.bench_fw_info()
    if info == ffi.NULL:
        return fail("bench_fw_info() returned NULL")
    api, period = int(info.api_version), int(info.period_us)
    name = ffi.string(info.name).decode("utf-8", "replace") if info.name != ffi.NULL else ""
    feats = (
        ffi.string(info.features).decode("utf-8", "replace") if info.features != ffi.NULL else ""
    )
    if api != int(lib.BENCH_FW_API_VERSION):
        # report before init: code built for another API is not run at all
        pipe.reply(REPLY_HELLO, struct.pack("<II", api, period) + b"\0\0")
        return 0
    phase[0] = P_INIT
    rc = int(lib.bench_fw_init())
    if rc != 0:
        return fail(f"bench_fw_init() returned {rc}")
    hello = struct.pack("<II", api, period) + name.encode() + b"\0" + feats.encode() + b"\0"
    pipe.reply(REPLY_HELLO, hello)

    rx = ffi.new("struct bench_can_frame[]", 1024)
    rx_cap = 1024
    tx = ffi.new("struct bench_can_frame[]", MAX_TX + 1)
    tx_buf = ffi.buffer(tx)
    fw_rx, fw_step, fw_tx = lib.bench_fw_rx, lib.bench_fw_step, lib.bench_fw_tx
    clock = time.perf_counter
    while True:
        phase[0] = P_WAIT
        head = pipe.read_exact(STEP_HEAD.size)
        if head is None:
            return 0
        op, now_us, n = STEP_HEAD.unpack(head)
        if op != OP_STEP:
            return 0
        body = pipe.read_exact(n * (FRAME_SIZE + 8)) if n else b""
        if body is None:
            return 0
        if n > rx_cap:
            rx_cap = n
            rx = ffi.new("struct bench_can_frame[]", rx_cap)
        t0 = clock()
        if n:
            ffi.memmove(rx, body, n * FRAME_SIZE)
            times = struct.unpack_from(f"<{n}Q", body, n * FRAME_SIZE)
            phase[0] = P_RX
            for i in range(n):
                fw_rx(rx + i, times[i])
        phase[0] = P_STEP
        fw_step(now_us)
        phase[0] = P_TX
        k = 0
        while fw_tx(tx + k):
            k += 1
            if k > MAX_TX:
                return fail(f"bench_fw_tx gave more than {MAX_TX} frames after one step")
        inside = struct.pack("<d", clock() - t0)
        pipe.reply(REPLY_FRAMES, inside + tx_buf[: k * FRAME_SIZE])


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
