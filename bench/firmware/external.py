"""An external firmware: a process of its own on the bus, on the wall clock.

The rig does not step it; the bench only plays the machine and the console and judges the
frames the firmware sends. Whether it is alive is judged from its ``Controller_Heartbeat`` by
the scenario runner, as for any firmware.
"""

from __future__ import annotations

from bench.firmware.api import FEATURES, Firmware, FirmwareContext


class ExternalFirmware:
    spec = "external"
    lockstep = False
    features = frozenset(FEATURES)  # not knowable from here: the user asserts it by choosing it

    def __init__(self, period_s: float) -> None:
        self.period_s = period_s

    def step(self) -> None:  # runs on its own
        return None

    def died(self) -> str | None:
        return None

    def close(self) -> None:
        return None


def make_external(arg: str, ctx: FirmwareContext) -> Firmware:
    """The external firmware's cycle, as far as the bench knows it: its state message's."""
    spec = None
    if ctx.binding is not None:
        from bench.protocol.views import Views

        spec = ctx.binding.codec.spec(Views(ctx.binding).message("controller", "state"))
    return ExternalFirmware(float(getattr(spec, "cycle_s", None) or 0.005))
