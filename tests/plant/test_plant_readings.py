"""Readings are kept for the current physics step: every change of state must show at once."""

from __future__ import annotations

import math

from bench.plant.api import ALL_AXES, DriveFault, DriveStatus
from bench.plant.pybullet_plant import PybulletPlant


def test_a_reading_is_the_same_within_a_step_and_new_after_one(plant: PybulletPlant) -> None:
    plant.command("left.handle_x", plant.read("left.handle_x").position + 0.01)
    plant.step(1)
    first = plant.read("left.handle_x")
    assert plant.read("left.handle_x") == first
    plant.step(5)
    assert plant.read("left.handle_x") != first


def test_command_enable_and_reset_fault_show_in_the_next_reading(plant: PybulletPlant) -> None:
    for axis in ("left.handle_z", "setup.bed_lift", "tail.bend"):
        assert not plant.read(axis).status & DriveStatus.POSITION_LIMIT
        plant.command(axis, 1e3)
        assert plant.read(axis).status & DriveStatus.POSITION_LIMIT, axis
        plant.enable(axis, False)
        assert plant.read(axis).status & DriveStatus.DISABLED, axis
        plant.command(axis, math.nan)
        r = plant.read(axis)
        assert r.status & DriveStatus.FAULT and r.fault_code is DriveFault.INVALID_COMMAND, axis
        plant.reset_fault(axis)
        assert plant.read(axis).fault_code is DriveFault.NONE, axis


def test_estop_and_reset_show_in_every_reading(plant: PybulletPlant) -> None:
    before = {a: plant.read(a) for a in ALL_AXES}
    plant.set_estop(True)
    for a in ALL_AXES:
        r = plant.read(a)
        assert r.status & DriveStatus.DISABLED and r.fault_code is DriveFault.ESTOP, a
    plant.set_estop(False)
    plant.reset()
    assert all(plant.read(a).status & DriveStatus.DISABLED for a in ALL_AXES)
    assert plant.read("left.handle_x") != before["left.handle_x"]
