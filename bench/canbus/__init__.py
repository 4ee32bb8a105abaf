"""The CAN side of the bench: protocol codec, buses, binding, recording, load, fault injection.

Named ``canbus`` (never ``can``) so it cannot shadow python-can. Public API::

    from bench.canbus import Codec, open_bus, load_binding, CanPort, Recorder, FaultSpec
"""

from __future__ import annotations

from bench.canbus.binding import ROLES, Binding, load_binding
from bench.canbus.bus import BusSpec, open_bus, parse_spec
from bench.canbus.clock import BenchClock
from bench.canbus.codec import Codec, Decoded, E2ESignals, E2EState, MessageSpec, default_codec
from bench.canbus.crc import crc8_j1850, e2e_crc
from bench.canbus.errors import (
    CodecError,
    CounterError,
    CrcError,
    DlcError,
    FrameError,
    RangeError,
    UnknownFrameError,
)
from bench.canbus.faults import FaultInjector, FaultSpec
from bench.canbus.load import BusLoadMeter, frame_bits
from bench.canbus.port import CanPort, RxFrame, RxStats
from bench.canbus.recorder import Recorder

__all__ = [
    "ROLES",
    "BenchClock",
    "Binding",
    "BusLoadMeter",
    "BusSpec",
    "CanPort",
    "Codec",
    "CodecError",
    "CounterError",
    "CrcError",
    "Decoded",
    "DlcError",
    "E2ESignals",
    "E2EState",
    "FaultInjector",
    "FaultSpec",
    "FrameError",
    "MessageSpec",
    "RangeError",
    "Recorder",
    "RxFrame",
    "RxStats",
    "UnknownFrameError",
    "crc8_j1850",
    "default_codec",
    "e2e_crc",
    "frame_bits",
    "load_binding",
    "open_bus",
    "parse_spec",
]
