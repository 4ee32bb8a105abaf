"""``bench perf can``: sustained frames per second through the codec and the emulated nodes.

A controller-side port sends every command message at its DBC cycle time (six drive setpoints
every 5 ms, stepper, setup, session, protocol version) and decodes everything the nodes send
back; the node host runs all eleven emulated nodes on an ideal plant (axes follow their command
at once, so the figure is the CAN layer's, not the physics'). Bench time runs as fast as the
machine can; the figure is frames (encoded, sent, received and decoded, both directions) per
second of wall time. A frame is lost when it was sent and the other side did not accept it.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import uuid
from dataclasses import dataclass

from bench.canbus.binding import load_binding
from bench.canbus.bus import open_bus
from bench.canbus.clock import BenchClock, to_ns
from bench.canbus.port import CanPort
from bench.nodes.drive import DriveNode
from bench.nodes.host import NodeHost
from bench.plant.api import ALL_AXES, SERVO_AXES, AxisReading, DriveFault, DriveStatus, ForceReading
from bench.protocol import DriveCommand, DriveState, SetupCommand, StepperCommand

TARGET_FPS = 9000.0


@dataclass
class _Tx:
    message: str
    period_ns: int
    due_ns: int
    signals: dict[str, float]


class IdealPlant:
    """Axes that are where they were told to be: the cheapest Plant, for throughput runs."""

    dt_s = 0.001

    def __init__(self) -> None:
        self._pos = dict.fromkeys(ALL_AXES, 0.0)
        self._pos.update({a: 1.2 for a in SERVO_AXES if a.endswith("_x")})
        self._pos.update({a: 0.5 for a in SERVO_AXES if a.endswith("_z")})
        self._pos.update({a: 3.0 for a in SERVO_AXES if a.endswith("_phi")})
        self._pos.update(
            {"setup.bed_lift": 0.55, "setup.support_height": 0.2, "setup.support_fore_aft": 0.9}
        )
        self._on = dict.fromkeys(ALL_AXES, False)
        self._steps = 0

    @property
    def time_s(self) -> float:
        return self._steps * self.dt_s

    def step(self, n: int = 1) -> None:
        self._steps += n

    def command(self, axis: str, position: float, velocity: float = 0.0) -> None:
        if self._on[axis] and math.isfinite(position):
            self._pos[axis] = position

    def enable(self, axis: str, on: bool = True) -> None:
        self._on[axis] = on

    def reset_fault(self, axis: str) -> None:
        pass

    def read(self, axis: str) -> AxisReading:
        p = self._pos[axis]
        status = DriveStatus.OK if self._on[axis] else DriveStatus.DISABLED
        return AxisReading(p, 0.0, 0.0, round(p * 1e5), status, DriveFault.NONE)

    def fault(self, axis: str) -> DriveFault:
        return DriveFault.NONE

    def force(self, side: str) -> ForceReading:
        return ForceReading(0.0, 0.0, 0.0)

    def limit_switches(self) -> dict[str, bool]:
        return {}

    def set_estop(self, pressed: bool) -> None:
        pass

    @property
    def estop_pressed(self) -> bool:
        return False

    def reset(self) -> None:
        pass

    def close(self) -> None:
        pass


def run(
    duration_s: float = 5.0, dt_s: float = 0.001, bus_spec: str | None = None
) -> dict[str, float]:
    """Run the benchmark; returns its figures."""
    spec = bus_spec or f"virtual:perf-{uuid.uuid4().hex}"
    binding = load_binding()
    codec = binding.codec
    clock = BenchClock()
    plant = IdealPlant()
    host = NodeHost(open_bus(spec), plant, clock, binding)
    ctrl = CanPort(open_bus(spec), codec, clock, name="controller")
    major, minor, patch = codec.protocol_version
    # what the controller sends: message -> (period, values by role)
    plan: list[tuple[str, int, dict[str, float]]] = []
    for axis in SERVO_AXES:
        pos = plant.read(axis).position
        plan.append(
            (
                binding.message(f"{axis}.setpoint.position"),
                0,
                {
                    f"{axis}.setpoint.command": DriveCommand.SHUTDOWN,
                    f"{axis}.setpoint.position": pos,
                    f"{axis}.setpoint.velocity": 0.0,
                },
            )
        )
    plan.append(
        (
            binding.message("tail.bend.command.target"),
            0,
            {"tail.bend.command.command": StepperCommand.ENABLE, "tail.bend.command.target": 0.05},
        )
    )
    plan.append(
        (
            binding.message("setup.command.command"),
            0,
            {
                "setup.command.command": SetupCommand.MOVE,
                "setup.command.bed_lift": 0.6,
                "setup.command.support_height": 0.2,
                "setup.command.support_fore_aft": 0.9,
            },
        )
    )
    plan.append((binding.message("hmi.session.command"), 0, {"hmi.session.command": 0}))
    plan.append(
        (
            binding.message("controller.protocol.major"),
            0,
            {
                "controller.protocol.major": major,
                "controller.protocol.minor": minor,
                "controller.protocol.patch": patch,
            },
        )
    )
    schedule = [
        _Tx(msg, to_ns(codec.spec(msg).cycle_s or 0.1), 0, binding.to_signals(roles)[msg])
        for msg, _, roles in plan
    ]
    #: a drive's setpoint message -> its command signal
    commands = dict(binding.where(f"{a}.setpoint.command") for a in SERVO_AXES)
    steps = round(duration_s / dt_s)
    t0 = time.perf_counter()
    for i in range(steps):
        now = clock.now_ns
        if i == 20:  # after boot: enable every drive
            for tx in schedule:
                if tx.message in commands:
                    tx.signals[commands[tx.message]] = DriveCommand.ENABLE_OPERATION
        for tx in schedule:
            if now >= tx.due_ns:
                tx.due_ns += tx.period_ns
                ctrl.send(tx.message, tx.signals)
        host.step(dt_s)
        ctrl.poll()
    host.step(dt_s)  # deliver the last commands
    ctrl.poll()
    wall = time.perf_counter() - t0
    frames = ctrl.stats.sent + host.port.stats.sent
    lost = (ctrl.stats.sent - host.port.stats.accepted) + (
        host.port.stats.sent - ctrl.stats.accepted
    )
    rejected = ctrl.stats.rejected_total + host.port.stats.rejected_total
    drives = [n for n in host.nodes if isinstance(n, DriveNode)]
    enabled = sum(1 for n in drives if n.state == DriveState.OPERATION_ENABLED)
    host.close()
    ctrl.close()
    return {
        "frames": frames,
        "wall_s": wall,
        "fps": frames / wall if wall > 0 else 0.0,
        "lost": lost,
        "rejected": rejected,
        "bench_s": clock.now_s,
        "realtime_factor": clock.now_s / wall if wall > 0 else 0.0,
        "drives_enabled": enabled,
        "node_errors": sum(host.node_errors.values()),
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="bench perf can", description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=5.0, help="bench seconds to run (default 5)")
    p.add_argument("--dt", type=float, default=0.001, help="host step in s (default 0.001)")
    p.add_argument("--bus", default=None, help="bus spec (default: a fresh virtual channel)")
    p.add_argument("--target", type=float, default=TARGET_FPS, help="frames/s to reach")
    args = p.parse_args(argv)
    r = run(args.duration, args.dt, args.bus)
    print(
        f"frames {r['frames']:.0f} in {r['wall_s']:.3f} s wall for {r['bench_s']:.3f} s "
        f"bench time ({r['realtime_factor']:.1f}x real time)"
    )
    print(f"sustained {r['fps']:.0f} frames/s through codec + nodes (target {args.target:.0f})")
    print(
        f"lost {r['lost']:.0f}, rejected {r['rejected']:.0f}, "
        f"node errors {r['node_errors']:.0f}, "
        f"drives enabled {r['drives_enabled']:.0f}/{len(SERVO_AXES)}"
    )
    ok = r["fps"] >= args.target and r["lost"] == 0 and r["rejected"] == 0
    print("OK" if ok else "BELOW TARGET" if r["lost"] == 0 else "FRAMES LOST")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
