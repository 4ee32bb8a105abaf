"""The emulated handle force/torque sensor of one side."""

from __future__ import annotations

from typing import TYPE_CHECKING

from bench.nodes.base import Node, NodeConfig
from bench.protocol import ForceStatus

if TYPE_CHECKING:
    from bench.canbus.binding import Binding
    from bench.plant.api import Plant


class ForceSensorNode(Node):
    """Sends the plant's handle force; OverRange when a value saturates the signal range."""

    def __init__(
        self, side: str, plant: Plant, binding: Binding, config: NodeConfig | None = None
    ) -> None:
        super().__init__(f"{side}.force", plant, binding, config)
        self.side = side
        self._msg = binding.message(f"{side}.force.reading.fx")
        self.name = binding.codec.spec(self._msg).senders[0]

    def tx_prefixes(self) -> list[str]:
        return [f"{self.side}.force.reading", *super().tx_prefixes()]

    def tx(self, prefix: str, t_s: float) -> dict[str, float]:
        if prefix != f"{self.side}.force.reading":
            return super().tx(prefix, t_s)
        f = self.plant.force(self.side)
        p = prefix + "."
        raw = {p + "fx": f.fx_N, p + "fz": f.fz_N, p + "torque": f.torque_Nm}
        status = ForceStatus.OK
        for role, v in raw.items():
            msg, sig = self.binding.where(role)
            spec = self.binding.codec.spec(msg).signals[sig]
            if not spec.minimum <= v <= spec.maximum:
                status = ForceStatus.OVER_RANGE
        return {**raw, p + "status": int(status)}
