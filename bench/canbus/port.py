"""One endpoint on a bus: encode and send with counter and CRC, poll and check what arrives.

The path of a frame the bench sends: codec (values checked, counter, CRC) -> fault injector ->
bus, recorder, load meter. The path of a frame that arrives: bus (``recv(timeout=0)``, never
blocking) -> recorder, load meter -> fault injector (``rx`` faults) -> checks: error frame,
remote frame, unknown id, DLC, CRC, ranges, rolling counter. Every rejected frame is counted by
kind and by message and logged; nothing raises out of :meth:`CanPort.poll`.
"""

from __future__ import annotations

import logging
from collections import Counter
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from types import TracebackType
from typing import Any

import can

from bench.canbus.clock import BenchClock
from bench.canbus.codec import Codec, Decoded, E2EState, default_codec
from bench.canbus.errors import CodecError, CounterError
from bench.canbus.faults import FaultInjector
from bench.canbus.load import BusLoadMeter
from bench.canbus.recorder import Recorder
from bench.canbus.virtual import FastVirtualBus

log = logging.getLogger(__name__)

#: kinds of rejected frames, as counted in :attr:`RxStats.rejected`
REJECT_KINDS = (
    "error_frame",
    "remote_frame",
    "unknown_id",
    "dlc",
    "crc",
    "range",
    "counter_repeated",
    "counter_skipped",
    "codec",
)


@dataclass
class RxFrame:
    """A frame that arrived: decoded values, or the reason it was rejected."""

    msg: can.Message
    time_s: float
    decoded: Decoded | None = None
    error: CodecError | None = None
    kind: str = "ok"  # "ok" or one of REJECT_KINDS
    name: str | None = None  # message name when the id is known

    @property
    def ok(self) -> bool:
        return self.decoded is not None


@dataclass
class RxStats:
    received: int = 0
    accepted: int = 0
    rejected: Counter[str] = field(default_factory=Counter)
    by_message: Counter[tuple[str, str]] = field(default_factory=Counter)
    sent: int = 0
    send_errors: int = 0
    looped_back: int = 0  # own frames handed to this port's users (see CanPort.loopback)

    @property
    def rejected_total(self) -> int:
        return sum(self.rejected.values())


class CanPort:
    """Codec + bus + optional fault injector, recorder and load meter, on bench time."""

    def __init__(
        self,
        bus: can.BusABC,
        codec: Codec | None = None,
        clock: BenchClock | None = None,
        *,
        injector: FaultInjector | None = None,
        recorder: Recorder | None = None,
        meter: BusLoadMeter | None = None,
        name: str = "port",
        max_poll: int = 10_000,
    ) -> None:
        self.bus = bus
        self.codec = codec or default_codec()
        self.clock = clock or BenchClock()
        self.injector = injector
        self.recorder = recorder
        self.meter = meter
        self.name = name
        self.max_poll = max_poll
        self.e2e = E2EState()
        self.stats = RxStats()
        #: ids of frames this port sends that its own users also consume: a CAN controller does
        #: not receive its own frames, but the other nodes on one host must hear each other
        self.loopback: set[int] = set()
        self._echo: list[can.Message] = []
        #: a bus that hands over its waiting frames in one call (FastVirtualBus.drain)
        self._drain: Callable[[int], list[can.Message] | None] | None = (
            bus.drain if isinstance(bus, FastVirtualBus) else None
        )
        #: called with every frame :meth:`poll` returns, accepted or rejected, in order (a run
        #: record, a trace): what this port's users see, without wrapping its methods
        self.rx_taps: list[Callable[[RxFrame], None]] = []
        #: called with every frame this port put on the bus and its bench time (after the fault
        #: injector: a dropped frame is not seen)
        self.tx_taps: list[Callable[[can.Message, float], None]] = []
        self._closed = False

    # -- send -----------------------------------------------------------------------------
    def send(self, name: str, values: Mapping[str, Any]) -> can.Message:
        """Encode ``name`` (next counter, CRC) and send it; encoding errors raise."""
        spec = self.codec.spec(name)
        counter = self.e2e.next_tx(name) if spec.counter is not None else None
        msg = self.codec.frame(name, values, counter, timestamp=self.clock.now_s)
        self.send_frame(msg)
        return msg

    def send_frame(self, msg: can.Message) -> None:
        """Send a ready frame through the fault injector."""
        now = self.clock.now_s
        inj = self.injector
        if inj is None or not inj.faults:  # the injector would hand the frame back alone
            self._wire_send(msg, now)
            return
        for f in inj.process(msg, now, "tx"):
            self._wire_send(f, now)

    def _wire_send(self, msg: can.Message, now: float) -> None:
        msg.timestamp = now
        try:
            self.bus.send(msg)
        except Exception as exc:  # CanError, or a backend's own (socket closed, RemoteError)
            self.stats.send_errors += 1
            log.warning("%s: send of 0x%03X failed: %s", self.name, msg.arbitration_id, exc)
            return
        self.stats.sent += 1
        for tap in self.tx_taps:
            tap(msg, now)
        if msg.arbitration_id in self.loopback:
            self._echo.append(msg)
        if self.recorder is not None:
            self.recorder.record(msg, now, is_rx=False)
        if self.meter is not None:
            self.meter.add(msg, now)

    def pump(self) -> None:
        """Send delayed frames that are due (call once per bench step)."""
        if self.injector is not None and self.injector.pending:
            now = self.clock.now_s
            for f in self.injector.due(now, "tx"):
                self._wire_send(f, now)

    # -- receive --------------------------------------------------------------------------
    def poll(self) -> list[RxFrame]:
        """Everything that arrived since the last poll, checked; never blocks, never raises."""
        now = self.clock.now_s
        out: list[RxFrame] = []
        raw: list[can.Message] = []
        stats, recorder, meter, inj = self.stats, self.recorder, self.meter, self.injector
        for msg in self._arrived():
            stats.received += 1
            if recorder is not None:
                recorder.record(msg, now, is_rx=True)
            if meter is not None:
                meter.add(msg, now)
            if inj is not None and inj.faults:
                raw.extend(inj.process(msg, now, "rx"))
            else:  # no injector, or no faults: the injector would hand the frame back alone
                raw.append(msg)
        if inj is not None and inj.pending:
            raw.extend(inj.due(now, "rx"))
        for msg in raw:
            out.append(self._check(msg, now))
        if self._echo:
            echo, self._echo = self._echo, []
            for msg in echo:
                f = self._check(msg, now)
                if f.ok:
                    self.stats.accepted -= 1
                    self.stats.looped_back += 1
                out.append(f)
        if self.recorder is not None:
            self.recorder.flush()
        for tap in self.rx_taps:
            for f in out:
                tap(f)
        return out

    def _arrived(self) -> list[can.Message]:
        """What the bus holds now, up to ``max_poll`` frames, without blocking."""
        drain = self._drain
        if drain is not None:
            try:
                got = drain(self.max_poll)
            except Exception as exc:  # a broken backend must not kill the node loop
                log.warning("%s: recv failed: %s", self.name, exc)
                return []
            if got is not None:
                return got
        out: list[can.Message] = []
        for _ in range(self.max_poll):
            try:
                msg = self.bus.recv(timeout=0)
            except Exception as exc:  # a broken backend must not kill the node loop
                log.warning("%s: recv failed: %s", self.name, exc)
                break
            if msg is None:
                break
            out.append(msg)
        return out

    def _check(self, msg: can.Message, now: float) -> RxFrame:
        if msg.is_error_frame:
            return self._reject(RxFrame(msg, now, kind="error_frame"))
        if msg.is_remote_frame:
            return self._reject(RxFrame(msg, now, kind="remote_frame"))
        spec = None if msg.is_extended_id else self.codec.by_id(msg.arbitration_id)
        if spec is None:
            return self._reject(RxFrame(msg, now, kind="unknown_id"))
        try:
            dec = self.codec.decode(msg.arbitration_id, msg.data)
            self.e2e.check_rx(dec.name, dec.counter)
        except CodecError as exc:
            if not isinstance(exc, CounterError):
                # the frame took a counter slot: the next good one is not a skip
                self.e2e.seen_bad(spec.name)
            return self._reject(RxFrame(msg, now, error=exc, kind=exc.kind, name=spec.name))
        except Exception as exc:  # anything else is a codec bug: count it, keep going
            log.exception("%s: unexpected error decoding 0x%03X", self.name, msg.arbitration_id)
            err = CodecError(f"unexpected {type(exc).__name__}: {exc}", spec.name)
            return self._reject(RxFrame(msg, now, error=err, kind="codec", name=spec.name))
        self.stats.accepted += 1
        return RxFrame(msg, now, decoded=dec, name=dec.name)

    def _reject(self, f: RxFrame) -> RxFrame:
        self.stats.rejected[f.kind] += 1
        self.stats.by_message[(f.name or f"0x{f.msg.arbitration_id:03X}", f.kind)] += 1
        n = self.stats.rejected[f.kind]
        level = logging.WARNING if n <= 10 or n % 1000 == 0 else logging.DEBUG
        log.log(
            level,
            "%s: rejected frame 0x%03X at t=%.6f s (%s, #%d): %s",
            self.name,
            f.msg.arbitration_id,
            f.time_s,
            f.kind,
            n,
            f.error or bytes(f.msg.data).hex(),
        )
        return f

    # -- lifetime -------------------------------------------------------------------------
    def close(self, shutdown_bus: bool = True) -> None:
        """Flush the recorder and shut the bus down (idempotent)."""
        if self._closed:
            return
        self._closed = True
        if self.recorder is not None:
            self.recorder.flush()
        if shutdown_bus:
            self.bus.shutdown()

    def __enter__(self) -> CanPort:
        return self

    def __exit__(
        self, et: type[BaseException] | None, ev: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
