"""The drive bank on its own: the interpolated-position extrapolation and its horizon."""

from __future__ import annotations

import pytest

from bench.plant.drives import EXTRAPOLATION_HORIZON_S, DriveBank, DriveParams

DT = 0.001


def _bank() -> DriveBank:
    servo = DriveParams(
        "x", 10.0, 500.0, 1.0, 1e5, 1e5, 0.0, 0.0, 5.0, -1.0, 1.0, 300.0, 500.0, True
    )
    bank = DriveBank([servo, DriveParams.idle("passive")], DT)
    bank.reset_state([0.0, 0.0])
    bank.enable(0, True, 0.0)
    return bank


def test_a_setpoint_is_extrapolated_with_its_feed_forward_until_the_horizon() -> None:
    bank = _bank()
    bank.command(0, 0.1, 0.2)
    horizon = round(EXTRAPOLATION_HORIZON_S / DT)
    demands = []
    for _ in range(horizon + 10):
        bank.update([0.1, 0.0], [0.2, 0.0])
        demands.append(bank.sp[0])
    assert demands[0] == pytest.approx(0.1 + 0.2 * DT)
    assert demands[horizon - 2] == pytest.approx(0.1 + 0.2 * DT * (horizon - 1))
    assert demands[-1] == demands[horizon]  # the demand stops at the horizon
    assert bank.vff[0] == 0.0 and bank.next_expiry == -1


def test_a_joint_without_a_drive_gets_no_effort_and_a_disabled_drive_brakes() -> None:
    bank = _bank()
    tau = bank.update([0.0, 0.3], [0.0, 1.0])
    assert tau[1] == 0.0
    bank.enable(0, False, 0.0)
    tau = bank.update([0.01, 0.0], [0.0, 0.0])
    assert tau[0] < 0.0  # the brake pulls back to where it engaged
    assert bank.integ[0] == 0.0 and bank.status_bits(0) & 1  # DISABLED
