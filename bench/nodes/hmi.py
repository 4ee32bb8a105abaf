"""The emulated therapist console (HMI): the scenario's hand on the session.

It sends the session command, the range of motion, the patient's arm chain and the setup targets
at their DBC cycle times, and reads the controller's state and its answers to commands. A
command is held in the cyclic frames for ``hold_frames`` frames, then the field returns to
``None``, so the controller sees one edge per command even when a frame is lost.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from bench.device.model import JOINTS
from bench.nodes.base import Node, NodeConfig

if TYPE_CHECKING:
    from bench.canbus.binding import Binding
    from bench.device.model import Device, JointRanges
    from bench.plant.api import Plant


@dataclass
class ControllerView:
    """What the console last saw of the controller."""

    state: int = 0
    mode: int = 0
    phase: float = 0.0
    cycle_count: int = 0
    fault: int = 0
    state_t: float | None = None
    reply_command: int = 0
    reply_accepted: bool = False
    reply_reason: int = 0
    reply_sequence: int = 0
    reply_t: float | None = None


class HmiNode(Node):
    """The console; ``command(...)`` is what the scenario's ``hmi`` steps call."""

    name = "HMI"

    def __init__(
        self,
        plant: Plant,
        binding: Binding,
        device: Device,
        config: NodeConfig | None = None,
        hold_frames: int = 3,
    ) -> None:
        super().__init__("hmi", plant, binding, config)
        self.hold_frames = hold_frames
        self.session: dict[str, float] = {
            "command": 0,
            "mode": 0,
            "resistance": 0,
            "speed_percent": 100,
            "repetitions": 0,  # 0: until STOP
            "bend_angle": 0.0,
            "hold_time": 0,
        }
        self._hold = 0
        self.rom: dict[str, tuple[float, float]] = {
            j: (r.min, r.max)
            for j, r in zip(JOINTS, device.kinematics.joint_ranges_rad.as_tuple(), strict=True)
        }
        arm = device.arm
        self.patient = {
            "abdomen_to_shoulder": arm.l1,
            "upper_arm": arm.l2,
            "forearm": arm.l3,
            "wrist_to_grip": arm.l4,
        }
        m = device.machine
        self.setup = {
            "bed_lift": m.bed.lift_default_m,
            "support_height": m.abdominal_support.height_default_m,
            "support_fore_aft": m.abdominal_support.fore_aft_default_m,
        }
        self.view = ControllerView()
        self.commands_sent = 0

    # -- what scenarios call ----------------------------------------------------------------
    def command(self, command: int, **params: float) -> None:
        """Queue a session command with its parameters (keys of ``self.session``)."""
        for k, v in params.items():
            if k not in self.session:
                raise KeyError(f"unknown session parameter '{k}'")
            self.session[k] = v
        self.session["command"] = int(command)
        self._hold = self.hold_frames
        self.commands_sent += 1

    def holding(self, command: int) -> bool:
        """Whether the session frames still carry ``command`` from the last ``command()``."""
        return self._hold > 0 and int(self.session["command"]) == command

    def set_rom(self, rom: JointRanges) -> None:
        for j, r in zip(JOINTS, rom.as_tuple(), strict=True):
            self.rom[j] = (r.min, r.max)

    def set_setup(self, **targets: float) -> None:
        for k, v in targets.items():
            if k not in self.setup:
                raise KeyError(f"unknown setup target '{k}'")
            self.setup[k] = v

    # -- node interface ----------------------------------------------------------------------
    def rx_prefixes(self) -> list[str]:
        return [p for p in ("controller.state", "controller.reply") if self.binding.messages(p)]

    def tx_prefixes(self) -> list[str]:
        out = ["hmi.session"]
        out += [p for p in ("hmi.rom", "hmi.patient", "hmi.setup") if self.binding.messages(p)]
        return [*out, *super().tx_prefixes()]

    def on_rx(self, message: str, roles: dict[str, float], t_s: float) -> None:
        v = self.view
        if "controller.state.state" in roles:
            v.state = int(roles["controller.state.state"])
            v.mode = int(roles.get("controller.state.mode", 0))
            v.phase = roles.get("controller.state.phase", 0.0)
            v.cycle_count = int(roles.get("controller.state.cycle_count", 0))
            v.fault = int(roles.get("controller.state.fault", 0))
            v.state_t = t_s
        if "controller.reply.sequence" in roles:
            seq = int(roles["controller.reply.sequence"])
            if seq != v.reply_sequence or v.reply_t is None:
                v.reply_sequence = seq
                v.reply_command = int(roles.get("controller.reply.command", 0))
                v.reply_accepted = bool(roles.get("controller.reply.accepted", 0))
                v.reply_reason = int(roles.get("controller.reply.reason", 0))
                v.reply_t = t_s

    def tx(self, prefix: str, t_s: float) -> dict[str, float]:
        if prefix == "hmi.session":
            out = {f"hmi.session.{k}": v for k, v in self.session.items()}
            out = {k: v for k, v in out.items() if self.binding.has(k)}
            if self._hold > 0:
                self._hold -= 1
                if self._hold == 0:
                    self.session["command"] = 0
            return out
        if prefix == "hmi.rom":
            out = {}
            for j, (lo, hi) in self.rom.items():
                out[f"hmi.rom.{j}.min"], out[f"hmi.rom.{j}.max"] = lo, hi
            return {k: v for k, v in out.items() if self.binding.has(k)}
        if prefix == "hmi.patient":
            return {f"hmi.patient.{k}": v for k, v in self.patient.items()}
        if prefix == "hmi.setup":
            return {f"hmi.setup.{k}": v for k, v in self.setup.items()}
        return super().tx(prefix, t_s)
