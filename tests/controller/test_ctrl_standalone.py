"""`bench firmware` in its own process drives the emulated machine in another, over the remote
bus on loopback, through a passive synchronous session (on the wall clock)."""

from __future__ import annotations

import numpy as np
import pytest
from firmware_process import FirmwareProcess

from bench.canbus.remote import RemoteServer
from bench.controller.states import Command, Mode, State
from bench.nodes.base import NodeConfig
from bench.rig import BenchRig

# the emulated drives' command timeout, 0.5 s instead of 50 ms, for the same reason as the
# firmware's status deadline (see FirmwareProcess)
SLACK = NodeConfig(command_timeout_s=0.5)


@pytest.mark.realtime
def test_standalone_firmware_runs_a_session_over_the_remote_bus() -> None:
    with (
        RemoteServer(start_timeout_s=15) as server,
        FirmwareProcess(server.spec) as firmware,
        BenchRig(bus=server.spec, firmware="external", clock="realtime", node_config=SLACK) as rig,
    ):
        view = rig.hmi.view

        def state() -> State:
            return State(view.state)

        rig.run_until(lambda: view.state_t is not None and state() is State.IDLE, 20.0,
                      "firmware booted")  # fmt: skip
        rig.send_hmi(Command.SETUP)
        rig.run_until(lambda: state() is State.READY, 30.0, "setup done")
        q0 = np.array(rig.plant.ground_truth().left.q_rad)  # type: ignore[attr-defined]
        rig.send_hmi(Command.START, mode=int(Mode.PASSIVE_SYNC), speed_percent=200,
                     repetitions=1)  # fmt: skip
        rig.run_until(lambda: state() is State.RUNNING, 2.0, "running")
        rig.run_for(4.0)
        q1 = np.array(rig.plant.ground_truth().left.q_rad)  # type: ignore[attr-defined]
        rig.run_until(lambda: state() is State.READY, 30.0, "session complete")
        cycles = view.cycle_count
        rejected = rig.host.port.stats.rejected_total
    out = firmware.output
    moved = float(np.degrees(np.abs(q1 - q0)).max())
    print(f"\nstandalone firmware: shoulder moved {moved:.1f} deg, {cycles} cycle(s), "
          f"{rejected} rejected frames")  # fmt: skip
    assert moved > 5.0, out
    assert rejected == 0, out
    assert cycles == 1, out
    assert "firmware reference on remote:" in out
