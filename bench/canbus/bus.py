"""Open a python-can bus from one spec string.

=================================  ============================================================
``virtual`` / ``virtual:NAME``     in-process bus (python-can ``virtual``, with cheaper copies:
                                   :mod:`bench.canbus.virtual`); frames keep the sender's
                                   timestamp, so bench time survives the trip
``socketcan:vcan0``                Linux SocketCAN; see :mod:`bench.canbus.vcan` to bring vcan0 up
``remote:ws://127.0.0.1:PORT``     python-can-remote client: the cross-process bus (start the
                                   server with :func:`bench.canbus.remote.start_server`)
``INTERFACE:CHANNEL[@BITRATE]``    any other python-can interface, e.g. ``pcan:PCAN_USBBUS1@500000``
=================================  ============================================================

Backends are picked from a small registry and python-can imports the interface module lazily,
so a missing vendor library only matters to the spec that needs it.
"""

from __future__ import annotations

import difflib
import logging
import os
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import can

from bench.errors import BusError

log = logging.getLogger(__name__)

DEFAULT_VIRTUAL_CHANNEL = "crawl-bench"
DEFAULT_BITRATE = 1_000_000


@dataclass(frozen=True)
class BusSpec:
    interface: str
    channel: str | None
    bitrate: int | None
    text: str


def spec_problem(spec: str) -> str | None:
    """What is wrong with a bus spec string, or None: the one grammar of the forms above
    (the scenario loader and the CLI check specs with it before anything opens a bus)."""
    text = spec.strip()
    iface, sep, rest = text.partition(":")
    if not re.fullmatch(r"[a-z][a-z0-9_]*", iface):
        return f"bus spec '{spec}': '{iface}' is not an interface (try virtual, socketcan:vcan0)"
    if iface == "virtual":
        if sep and not re.fullmatch(r"[^\s:@]+", rest):
            return f"bus spec '{spec}': expected virtual or virtual:NAME"
        return None
    if iface == "remote":
        if not re.fullmatch(r"wss?://[^\s/:]+:\d+(/\S*)?", rest):
            return f"bus spec '{spec}': expected remote:ws://HOST:PORT"
        return None
    if iface != "socketcan" and iface not in can.VALID_INTERFACES:
        known = sorted({*can.VALID_INTERFACES, "virtual", "socketcan", "remote"})
        hint = difflib.get_close_matches(iface, known, n=1)
        sugg = f"; did you mean '{hint[0]}'?" if hint else ""
        return (
            f"bus spec '{spec}': unknown interface '{iface}'{sugg} "
            "(try virtual, socketcan:vcan0, remote:ws://HOST:PORT)"
        )
    if not sep or not rest:
        return f"bus spec '{spec}': '{iface}' needs a channel, e.g. {iface}:CHANNEL[@BITRATE]"
    channel, at, rate = rest.rpartition("@") if "@" in rest else (rest, "", "")
    if not channel or re.search(r"\s", channel):
        return f"bus spec '{spec}': bad channel '{channel}'"
    if at and not (rate.isdigit() and int(rate) > 0):
        return f"bus spec '{spec}': bitrate '{rate}' is not a positive integer"
    return None


def parse_spec(spec: str) -> BusSpec:
    """``"pcan:PCAN_USBBUS1@500000"`` -> BusSpec("pcan", "PCAN_USBBUS1", 500000)."""
    text = spec.strip()
    if not text:
        raise BusError("empty bus spec (try 'virtual', 'socketcan:vcan0', 'remote:ws://...')")
    problem = spec_problem(text)
    if problem:
        raise BusError(problem)
    iface, sep, rest = text.partition(":")
    channel: str | None = rest if sep else None
    bitrate: int | None = None
    if channel and iface != "remote" and "@" in channel:
        channel, _, rate = channel.rpartition("@")
        try:
            bitrate = int(float(rate))
        except ValueError:
            raise BusError(f"bus spec '{spec}': bitrate '{rate}' is not a number") from None
    if channel == "":
        channel = None
    return BusSpec(iface, channel, bitrate, text)


def _open_virtual(s: BusSpec, **kw: Any) -> can.BusABC:
    from bench.canbus.virtual import FastVirtualBus  # python-can's VirtualBus, cheaper copies

    kw.setdefault("preserve_timestamps", True)
    return FastVirtualBus(channel=s.channel or DEFAULT_VIRTUAL_CHANNEL, **kw)


def _open_socketcan(s: BusSpec, **kw: Any) -> can.BusABC:
    channel = s.channel or "vcan0"
    if not os.path.exists(f"/sys/class/net/{channel}"):
        raise BusError(
            f"bus spec '{s.text}': no network interface '{channel}' "
            f"(for a virtual one run 'bench vcan-up {channel}', see bench/canbus/README.md)"
        )
    return can.Bus(interface="socketcan", channel=channel, **kw)


def _open_remote(s: BusSpec, **kw: Any) -> can.BusABC:
    if not s.channel:
        raise BusError(f"bus spec '{s.text}': give the server, e.g. remote:ws://127.0.0.1:54701")
    try:
        import can_remote  # noqa: F401  (python-can finds it through its entry point)
    except ImportError:
        raise BusError(
            f"bus spec '{s.text}': python-can-remote is not installed"
            " (pip install python-can-remote)"
        ) from None
    url = s.channel if "://" in s.channel else f"ws://{s.channel}"
    return can.Bus(interface="remote", channel=url, **kw)


def _open_generic(s: BusSpec, **kw: Any) -> can.BusABC:
    if s.interface not in can.VALID_INTERFACES:
        import difflib

        known = sorted(set(can.VALID_INTERFACES) | set(BACKENDS))
        hint = difflib.get_close_matches(s.interface, known, n=1)
        sugg = f"; did you mean '{hint[0]}'?" if hint else ""
        raise BusError(f"bus spec '{s.text}': unknown interface '{s.interface}'{sugg}")
    if s.bitrate is not None:
        kw["bitrate"] = s.bitrate
    return can.Bus(interface=s.interface, channel=s.channel, **kw)


BACKENDS: dict[str, Callable[..., can.BusABC]] = {
    "virtual": _open_virtual,
    "socketcan": _open_socketcan,
    "remote": _open_remote,
}


def open_bus(spec: str = "virtual", **kwargs: Any) -> can.BusABC:
    """A python-can bus for ``spec``; extra keyword arguments go to the interface.

    The result is python-can's own bus object: a context manager with an idempotent
    ``shutdown()``. Every failure is a :class:`~bench.errors.BusError` naming the spec.
    """
    s = parse_spec(spec)
    opener = BACKENDS.get(s.interface, _open_generic)
    if s.bitrate is not None and s.interface in BACKENDS and s.interface != "virtual":
        kwargs.setdefault("bitrate", s.bitrate)
    try:
        bus = opener(s, **kwargs)
    except BusError:
        raise
    except (can.CanError, OSError, ImportError, ValueError, TypeError, NotImplementedError) as exc:
        raise BusError(f"bus spec '{spec}': cannot open: {exc}") from exc
    except Exception as exc:  # third-party backends raise their own types (e.g. RemoteError)
        raise BusError(f"bus spec '{spec}': cannot open: {type(exc).__name__}: {exc}") from exc
    log.debug("opened bus %s: %s", spec, getattr(bus, "channel_info", ""))
    return bus
