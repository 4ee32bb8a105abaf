"""The protocol binding: the bench's roles mapped to ``Message.Signal`` of a DBC.

The emulated nodes never name a CAN message: they read and write *roles*
(``left.handle_x.setpoint.position``) and the binding file says where each role lives in the
DBC. A firmware team whose DBC differs writes its own binding (and its own DBC) and the bench
speaks their protocol without a code change. ``assets/bindings/default.yaml`` binds the shipped
``assets/trainer.dbc``.

Checks, each naming ``file:line``: the schema (keys, types, ``Message.Signal`` form), unknown
roles (with the nearest valid one), missing required roles, unknown messages and signals,
E2E signals that do not exist, two roles bound to one signal.

Enumerated values (drive commands and states, modes) keep the numeric codes of the shipped DBC's
value tables; a DBC with other codes needs them translated outside the binding.
"""

from __future__ import annotations

import difflib
import logging
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

from bench.canbus.codec import Codec, E2ESignals, default_dbc_path
from bench.canbus.errors import CodecError
from bench.device.axes import SERVO_AXES, SIDES
from bench.errors import BusError
from bench.yamlio import Document, load_schema, load_yaml, validate

log = logging.getLogger(__name__)

HEARTBEAT_FIELDS = ("state", "fault", "protocol_major", "protocol_minor")


def _heartbeat(prefix: str, required: bool) -> dict[str, bool]:
    return {f"{prefix}.heartbeat.{f}": required for f in HEARTBEAT_FIELDS}


def _build_roles() -> dict[str, bool]:
    """Every role the bench knows, with whether a binding must bind it."""
    r: dict[str, bool] = {}
    for axis in SERVO_AXES:
        for f in ("command", "position", "velocity", "torque_limit"):
            r[f"{axis}.setpoint.{f}"] = f != "torque_limit"
        for f in ("state", "position", "velocity", "torque", "fault"):
            r[f"{axis}.status.{f}"] = True
        r.update(_heartbeat(axis, True))
    for f in ("command", "target", "max_velocity"):
        r[f"tail.bend.command.{f}"] = f != "max_velocity"
    for f in ("state", "position", "steps", "lost_steps", "at_target", "fault"):
        r[f"tail.bend.status.{f}"] = f in ("state", "position", "fault")
    r.update(_heartbeat("tail.bend", True))
    for f in ("command", "bed_lift", "support_height", "support_fore_aft"):
        r[f"setup.command.{f}"] = True
    for f in ("state", "bed_lift", "support_height", "support_fore_aft"):
        r[f"setup.status.{f}"] = True
    r.update(_heartbeat("setup", True))
    for side in SIDES:
        for f in ("status", "fx", "fz", "torque"):
            r[f"{side}.force.reading.{f}"] = True
        r.update(_heartbeat(f"{side}.force", True))
    for f in ("state", "estop_pressed", "estop_latched", "sto_active", "reason", "limit_switches"):
        r[f"safety.status.{f}"] = f in ("state", "estop_pressed", "estop_latched")
    r.update(_heartbeat("safety", True))
    r["hmi.session.command"] = True  # the safety node resets its latch on Reset
    for f in ("mode", "resistance", "speed_percent", "repetitions", "bend_angle", "hold_time"):
        r[f"hmi.session.{f}"] = False
    for f in ("abdomen_to_shoulder", "upper_arm", "forearm", "wrist_to_grip"):
        r[f"hmi.patient.{f}"] = False
    for f in ("bed_lift", "support_height", "support_fore_aft"):
        r[f"hmi.setup.{f}"] = False
    for joint in ("shoulder", "elbow", "wrist"):
        r[f"hmi.rom.{joint}.min"] = False
        r[f"hmi.rom.{joint}.max"] = False
    r.update(_heartbeat("hmi", False))
    for f in ("state", "mode", "phase", "cycle_count", "fault"):
        r[f"controller.state.{f}"] = False
    for f in ("command", "accepted", "reason", "sequence"):
        r[f"controller.reply.{f}"] = False
    for f in ("tracking_error_left", "tracking_error_right", "peak_force"):
        r[f"controller.telemetry.{f}"] = False
    for f in ("major", "minor", "patch"):
        r[f"controller.protocol.{f}"] = f == "major"
    r.update(_heartbeat("controller", False))
    return r


ROLES: Mapping[str, bool] = _build_roles()


@dataclass(frozen=True)
class Binding:
    """Roles bound to (message, signal) of ``codec``'s DBC."""

    name: str
    path: str
    codec: Codec
    roles: Mapping[str, tuple[str, str]]
    _by_message: dict[str, tuple[tuple[str, str], ...]] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        by_msg: dict[str, list[tuple[str, str]]] = {}
        for role, (msg, sig) in self.roles.items():
            by_msg.setdefault(msg, []).append((sig, role))
        self._by_message.update({m: tuple(v) for m, v in by_msg.items()})

    def has(self, role: str) -> bool:
        return role in self.roles

    def where(self, role: str) -> tuple[str, str]:
        try:
            return self.roles[role]
        except KeyError:
            raise BusError(f"binding {self.path}: role '{role}' is not bound") from None

    def message(self, role: str) -> str:
        return self.where(role)[0]

    def messages(self, prefix: str) -> list[str]:
        """Messages holding any role under ``prefix`` (e.g. ``left.handle_x.status``)."""
        p = prefix + "."
        out = []
        for role, (msg, _) in self.roles.items():
            if role.startswith(p) and msg not in out:
                out.append(msg)
        return out

    def to_signals(self, values: Mapping[str, float]) -> dict[str, dict[str, float]]:
        """``{role: value}`` -> ``{message: {signal: value}}``."""
        out: dict[str, dict[str, float]] = {}
        for role, v in values.items():
            msg, sig = self.where(role)
            out.setdefault(msg, {})[sig] = v
        return out

    def to_roles(self, message: str, values: Mapping[str, float]) -> dict[str, float]:
        """Decoded signals of ``message`` -> ``{role: value}`` for the bound ones."""
        pairs = self._by_message.get(message, ())
        return {role: values[sig] for sig, role in pairs if sig in values}

    def roles_in(self, message: str) -> list[str]:
        return [role for _, role in self._by_message.get(message, ())]


def default_binding_path() -> Path:
    here = Path(__file__).resolve().parents[2] / "assets" / "bindings" / "default.yaml"
    if here.is_file():
        return here
    from importlib import resources

    return Path(str(resources.files("bench._assets").joinpath("bindings/default.yaml")))


def load_binding(path: str | Path | None = None) -> Binding:
    """Load and check a binding file (default: the shipped one for ``assets/trainer.dbc``)."""
    p = str(path) if path is not None else str(default_binding_path())
    try:
        st = Path(p).stat()
        stamp = (str(Path(p).absolute()), st.st_mtime_ns, st.st_size)
    except OSError:
        stamp = (str(Path(p).absolute()), 0, -1)  # load_yaml reports the missing file
    return _load(p, stamp)


@cache
def _load(path: str, _stamp: tuple[str, int, int]) -> Binding:
    doc = load_yaml(path)
    validate(doc, load_schema("binding.schema.json"))
    data = doc.data
    dbc = data.get("dbc")
    if dbc is not None:
        dbc_path = (Path(path).parent / dbc).resolve()
        if not dbc_path.is_file():
            raise doc.error(f"DBC file not found: {dbc_path}", ("dbc",))
    else:
        dbc_path = default_dbc_path()
    e2e = {}
    for msg, cfg in (data.get("e2e") or {}).items():
        e2e[msg] = E2ESignals(counter=cfg.get("counter", "Counter"), crc=cfg.get("crc", "CRC"))
    try:
        codec = Codec(dbc_path, e2e)
    except CodecError as exc:
        bad = exc.message
        key = ("e2e", bad) if bad is not None and bad in e2e else ("dbc",)
        raise doc.error(str(exc), key) from None
    except BusError as exc:
        raise doc.error(str(exc), ("dbc",)) from None
    roles = _check_roles(doc, codec, data["roles"])
    return Binding(str(data["name"]), path, codec, roles)


def _check_roles(
    doc: Document, codec: Codec, roles: Mapping[str, str]
) -> dict[str, tuple[str, str]]:
    out: dict[str, tuple[str, str]] = {}
    taken: dict[tuple[str, str], str] = {}
    names = [m.name for m in codec.messages]
    for role, target in roles.items():
        kp = ("roles", role)
        if role not in ROLES:
            raise doc.error(f"unknown role '{role}'{_hint(role, ROLES)}", kp)
        msg, dot, sig = target.partition(".")
        if not dot or not msg or not sig or "." in sig:
            raise doc.error(f"expected 'Message.Signal', got {target!r}", kp)
        try:
            spec = codec.spec(msg)
        except CodecError:
            text = f"unknown message '{msg}' in {codec.path}{_hint(msg, names)}"
            raise doc.error(text, kp) from None
        if sig not in spec.signals:
            raise doc.error(
                f"message '{msg}' has no signal '{sig}'{_hint(sig, spec.signals)} "
                f"(signals: {', '.join(spec.signals)})",
                kp,
            )
        if sig in (spec.counter, spec.crc):
            what = "CRC" if sig == spec.crc else "counter"
            raise doc.error(
                f"'{target}' is the message's E2E {what}; it is filled by the codec,"
                " not bound to a role",
                kp,
            )
        other = taken.get((msg, sig))
        if other is not None:
            raise doc.error(
                f"'{target}' is already bound to role '{other}' (line {doc.line(('roles', other))})"
                ": one signal carries one role",
                kp,
            )
        taken[(msg, sig)] = role
        out[role] = (msg, sig)
    missing = [r for r, req in ROLES.items() if req and r not in out]
    if missing:
        more = f" (and {len(missing) - 1} more)" if len(missing) > 1 else ""
        raise doc.error(f"required role '{missing[0]}' is not bound{more}", ("roles",))
    return out


def _hint(word: str, options: Iterable[str]) -> str:
    close = difflib.get_close_matches(word, list(options), n=1, cutoff=0.6)
    return f"; did you mean '{close[0]}'?" if close else ""
