"""Integration: the emulated nodes driving the PyBullet plant through bench.plant.api."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from bench.canbus import BenchClock, CanPort, open_bus
from bench.nodes import DriveNode, NodeHost
from bench.plant.api import Plant
from bench.protocol import DriveCommand as C
from bench.protocol import DriveState, NodeFault

pytest.importorskip("pybullet", reason="pybullet is not installed")


@pytest.fixture
def plant() -> Iterator[Plant]:
    try:
        from bench.plant import make_plant

        p = make_plant("pybullet")
    except ImportError as exc:  # the backend module is not in this checkout yet
        pytest.skip(f"PyBullet plant not available: {exc}")
    yield p
    p.close()


def test_drives_follow_setpoints_on_the_pybullet_plant(plant: Plant, vspec: str) -> None:
    clock = BenchClock()
    with (
        NodeHost(open_bus(vspec), plant, clock) as host,
        CanPort(open_bus(vspec), host.codec, clock, name="ctrl") as ctrl,
    ):
        x0 = plant.read("left.handle_x").position
        phi0 = plant.read("right.handle_phi").position
        last: dict[str, dict[str, float]] = {}
        for i in range(1000):
            if i % 5 == 0:
                cmd = C.SHUTDOWN if i < 20 else C.ENABLE_OPERATION
                ctrl.send("LeftHandleX_Setpoint", {"Command": cmd, "Position": x0 + 0.02})
                ctrl.send("RightHandlePhi_Setpoint", {"Command": cmd, "Position": phi0 + 0.05})
            host.step(0.001)
            for f in ctrl.poll():
                if f.ok and f.name and f.decoded:
                    last[f.name] = f.decoded.values
        lx, rphi = last["LeftHandleX_Status"], last["RightHandlePhi_Status"]
        assert lx["State"] == rphi["State"] == DriveState.OPERATION_ENABLED
        assert lx["Position"] == pytest.approx(x0 + 0.02, abs=5e-4)
        assert rphi["Position"] == pytest.approx(phi0 + 0.05, abs=5e-3)
        assert host.port.stats.rejected_total == ctrl.stats.rejected_total == 0
        assert not host.node_errors

        plant.set_estop(True)
        host.run(0.03)
        drive = host.node("left.handle_x")
        assert isinstance(drive, DriveNode)
        assert drive.state == DriveState.FAULT and drive.fault_code == NodeFault.ESTOP
