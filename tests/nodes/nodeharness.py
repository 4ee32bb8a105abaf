"""A controller-side stand-in for node tests: sends commands, keeps the last decoded frames."""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable

from bench.canbus import BenchClock, CanPort, FaultInjector, FaultSpec, RxFrame, open_bus
from bench.nodes import NodeConfig, NodeHost
from bench.protocol import DriveCommand
from bench.testing import FakePlant

SETPOINT = {"left.handle_x": "LeftHandleX_Setpoint", "right.handle_phi": "RightHandlePhi_Setpoint"}


class Bench:
    def __init__(
        self, spec: str, config: NodeConfig | None = None, ctrl_faults: Iterable[FaultSpec] = ()
    ) -> None:
        self.clock = BenchClock()
        self.plant = FakePlant()
        self.host = NodeHost(open_bus(spec), self.plant, self.clock, config=config)
        self.codec = self.host.codec
        self.ctrl = CanPort(
            open_bus(spec),
            self.codec,
            self.clock,
            name="ctrl",
            injector=FaultInjector(self.codec, ctrl_faults),
        )
        self.last: dict[str, dict[str, float]] = {}
        self.seen: Counter[str] = Counter()
        self.frames: list[RxFrame] = []
        self.periodic: dict[str, dict[str, float]] = {}
        self._due: dict[str, float] = {}

    def every(self, message: str, signals: dict[str, float]) -> None:
        """Send ``message`` at its DBC cycle time from now on (replacing earlier values)."""
        self.periodic[message] = dict(signals)
        self._due.setdefault(message, self.clock.now_s)

    def stop(self, message: str) -> None:
        self.periodic.pop(message, None)
        self._due.pop(message, None)

    def drive(
        self, cmd: DriveCommand, position: float = 1.25, message: str = "LeftHandleX_Setpoint"
    ) -> None:
        self.every(message, {"Command": int(cmd), "Position": position})

    def step(self, n: int = 1, dt_s: float = 0.001) -> None:
        for _ in range(n):
            now = self.clock.now_s
            for msg, values in self.periodic.items():
                if now >= self._due[msg] - 1e-9:
                    cyc = self.codec.spec(msg).cycle_s or 0.1
                    self._due[msg] += cyc
                    self.ctrl.send(msg, values)
            self.host.step(dt_s)
            for f in self.ctrl.poll():
                self.frames.append(f)
                if f.ok and f.name and f.decoded:
                    self.last[f.name] = f.decoded.values
                    self.seen[f.name] += 1

    def run(self, seconds: float) -> None:
        self.step(round(seconds / 0.001))

    def status(self, message: str = "LeftHandleX_Status") -> dict[str, float]:
        return self.last[message]

    def close(self) -> None:
        self.host.close()
        self.ctrl.close()
