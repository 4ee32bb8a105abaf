"""The protocol's messages by role: what a frame is, whatever the DBC calls it.

A binding (``assets/bindings/*.yaml``) maps every role the bench knows
(``left.handle_x.setpoint.position``, ``controller.state.fault``, ...) to ``Message.Signal`` of a
DBC. A role reads ``<device>.<group>.<field>``: the device (a servo axis, ``tail.bend``,
``setup``, ``left.force``, ``safety``, ``hmi``, ``controller``), the message group (``setpoint``,
``status``, ``heartbeat``, ``state``, ``reply``, ...) and the field. :class:`Views` turns a
decoded frame into its device, group and ``{field: value}``, so the run record, the oracles and
the runner never name a DBC message: another team's DBC with its own binding needs no code
change.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from dataclasses import field as dc_field
from typing import TYPE_CHECKING

from bench.canbus.binding import ROLES
from bench.device.axes import SERVO_AXES

if TYPE_CHECKING:
    from bench.canbus.binding import Binding

#: every device of the roles, longest first where one is a prefix of another
DEVICES = (
    *SERVO_AXES,
    "tail.bend",
    "left.force",
    "right.force",
    "setup",
    "safety",
    "hmi",
    "controller",
)


@dataclass(frozen=True)
class MessageView:
    """One DBC message as the roles bound into it: ``fields`` pairs a signal with its field."""

    message: str
    device: str
    group: str
    fields: tuple[tuple[str, str], ...]
    _signal_of: dict[str, str] = dc_field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_signal_of", {f: s for s, f in self.fields})

    def values(self, signals: Mapping[str, float]) -> dict[str, float]:
        """Decoded ``{signal: value}`` -> ``{field: value}`` for the bound signals."""
        return {f: signals[s] for s, f in self.fields if s in signals}

    def signal(self, field: str) -> str:
        """The DBC signal bound to ``field`` (KeyError naming the role when none is)."""
        try:
            return self._signal_of[field]
        except KeyError:
            raise KeyError(
                f"the binding binds no role {self.device}.{self.group}.{field}"
            ) from None

    def has(self, field: str) -> bool:
        """Whether a signal of this message is bound to ``field``."""
        return field in self._signal_of

    def signals(self, values: Mapping[str, float]) -> dict[str, float]:
        """``{field: value}`` -> ``{signal: value}``, to encode; a field the binding leaves
        out (an optional role, a torque limit say) is not sent, a field that is no role at
        all (a typo) is a KeyError."""
        sig = self._signal_of
        out: dict[str, float] = {}
        for f, v in values.items():
            s = sig.get(f)
            if s is not None:
                out[s] = v
            elif f"{self.device}.{self.group}.{f}" not in ROLES:
                raise KeyError(
                    f"no role {self.device}.{self.group}.{f} (known: bench.canbus.ROLES)"
                )
        return out


def split_role(role: str) -> tuple[str, str, str]:
    """``left.handle_x.setpoint.position`` -> ("left.handle_x", "setpoint", "position")."""
    for dev in DEVICES:
        if role.startswith(dev + "."):
            group, _, field = role[len(dev) + 1 :].partition(".")
            return dev, group, field
    raise ValueError(f"role '{role}' names no known device ({', '.join(DEVICES)})")


class Views:
    """Message views of one binding (see the module docstring)."""

    def __init__(self, binding: Binding) -> None:
        self.binding = binding
        grouped: dict[str, tuple[str, str, list[tuple[str, str]]]] = {}
        for role, (msg, sig) in binding.roles.items():
            dev, group, field = split_role(role)
            entry = grouped.setdefault(msg, (dev, group, []))
            entry[2].append((sig, field))
        self._by_message = {
            msg: MessageView(msg, dev, group, tuple(fields))
            for msg, (dev, group, fields) in grouped.items()
        }
        self._by_device = {(v.device, v.group): v.message for v in self._by_message.values()}
        codec = binding.codec
        self._node_of: dict[str, str] = {}
        for (dev, group), msg in self._by_device.items():
            if group == "heartbeat":
                senders = codec.spec(msg).senders
                if senders:
                    self._node_of[dev] = senders[0]

    def __iter__(self) -> Iterator[MessageView]:
        """Every message with a bound role."""
        return iter(self._by_message.values())

    def view(self, message: str | None) -> MessageView | None:
        """The view of a message, or None when no role is bound into it."""
        return self._by_message.get(message) if message is not None else None

    def message(self, device: str, group: str) -> str:
        """The DBC message of a device's group (e.g. ("hmi", "heartbeat") -> "HMI_Heartbeat")."""
        try:
            return self._by_device[(device, group)]
        except KeyError:
            raise KeyError(f"the binding binds no {group} message of '{device}'") from None

    def out(self, device: str, group: str) -> MessageView:
        """The view of a device's group: the message to send with its field -> signal map."""
        return self._by_message[self.message(device, group)]

    def node_of(self, device: str) -> str:
        """The DBC node sending the device's heartbeat ("left.handle_x" -> "LeftHandleX")."""
        return self._node_of[device]

    def device_of_node(self, node: str) -> str:
        """Inverse of :meth:`node_of`; KeyError for a node with no bound heartbeat."""
        for dev, n in self._node_of.items():
            if n == node:
                return dev
        raise KeyError(f"no device of the binding is DBC node '{node}'")

    @property
    def nodes(self) -> dict[str, str]:
        """Device -> DBC node, for every device with a bound heartbeat."""
        return dict(self._node_of)


__all__ = ["DEVICES", "SERVO_AXES", "MessageView", "Views", "split_role"]
