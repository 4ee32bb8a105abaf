"""The model behaves like the machine: belts, supports, encoders, the stepper's reading."""

from __future__ import annotations

import math

import pytest

from bench.plant.api import ALL_AXES, DriveStatus
from bench.plant.pybullet_plant import PybulletPlant


def test_knee_pads_follow_the_contralateral_handle_through_the_belt(plant: PybulletPlant) -> None:
    kp = plant.device.machine.knee_pad
    assert kp.coupling == "contralateral"
    x0 = plant.read("right.handle_x").position
    plant.command("right.handle_x", x0 + 0.2)
    plant.step(1500)
    t = plant.ground_truth().joint_positions
    expected = kp.home_x_m + kp.belt_ratio * (t["right_handle_x"] - kp.handle_home_x_m)
    assert t["left_knee_pad"] == pytest.approx(expected, abs=1e-3)
    other = kp.home_x_m + kp.belt_ratio * (t["left_handle_x"] - kp.handle_home_x_m)
    assert t["right_knee_pad"] == pytest.approx(other, abs=1e-3)


def test_the_support_carries_the_trunk(plant: PybulletPlant) -> None:
    p = plant.device.patient
    limbs = sum(p.segment_mass_kg(s) for s in ("upper_arm", "forearm", "hand", "thigh", "shank"))
    trunk_weight = 9.81 * (p.body_mass_kg - 2 * limbs)  # head, thorax, abdomen and pelvis
    f = plant.ground_truth().support_force_N
    # the support carries the upper body (and part of the arms); the tail stage the pelvis
    assert (
        0.5 * trunk_weight
        < f
        < 1.2 * trunk_weight + 9.81 * plant.device.machine.abdominal_support.mass_kg
    )


def test_encoder_readings_are_quantised_counts(plant: PybulletPlant) -> None:
    drv = plant.device.machine.drives.handle_x
    per_m = drv.encoder_counts_per_rev / drv.transmission_per_rev
    r = plant.read("left.handle_x")
    assert r.position == pytest.approx(r.counts / per_m, abs=1e-12)
    assert abs(r.position - plant.ground_truth().joint_positions["left_handle_x"]) <= 1.0 / per_m
    res = plant.device.machine.setup_axes.bed_lift.resolution_m
    r = plant.read("setup.bed_lift")
    assert r.position == pytest.approx(r.counts * res, abs=1e-12)
    st = plant.device.machine.stepper
    r = plant.read("tail.bend")
    usteps = st.steps_per_rev * st.microsteps
    assert r.position == pytest.approx(
        r.counts * 2 * math.pi / usteps / plant.device.machine.tail.gear_ratio
    )
    for axis in ALL_AXES:
        assert math.isfinite(plant.read(axis).velocity)


def test_velocity_reading_follows_a_ramp(plant: PybulletPlant) -> None:
    x0 = plant.read("left.handle_z").position
    v = 0.05
    for k in range(400):
        plant.command("left.handle_z", x0 + v * k * plant.dt_s, v)
        plant.step()
    assert plant.read("left.handle_z").velocity == pytest.approx(v, rel=0.05)


def test_end_stops_hold_a_free_axis_pushed_past_its_travel(plant: PybulletPlant) -> None:
    bend = plant.device.machine.tail.bend_rad
    plant.enable("tail.bend", False)  # the stepper lets go: nothing but the stop holds the stage
    plant.set_disturbance("tail.bend", 100.0)
    plant.step(2000)
    t = plant.ground_truth()
    assert t.tail_bend_rad == pytest.approx(bend.max, abs=math.radians(0.5))
    assert plant.limit_switches()["tail.bend.max"]
    assert plant.read("tail.bend").status & DriveStatus.LOST_STEPS  # the count no longer holds
