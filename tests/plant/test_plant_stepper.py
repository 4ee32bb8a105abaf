"""The tail stepper keeps its steps under a load below its pull-out torque and loses them above."""

from __future__ import annotations

import math

from bench.plant.api import DriveStatus
from bench.plant.pybullet_plant import PybulletPlant

TARGET_RAD = math.radians(10.0)


def _move(plant: PybulletPlant, load_Nm: float, seconds: float = 3.0) -> None:
    plant.set_disturbance("tail.bend", load_Nm)
    plant.command("tail.bend", TARGET_RAD)
    plant.step(int(seconds / plant.dt_s))


def _stage_torque(plant: PybulletPlant, motor_torque_Nm: float) -> float:
    return motor_torque_Nm * plant.device.machine.tail.gear_ratio


def test_stepper_keeps_its_steps_below_the_pull_out_torque(plant: PybulletPlant) -> None:
    st = plant.device.machine.stepper
    load = -_stage_torque(plant, 0.8 * st.pull_out_torque_Nm)  # opposing the motion
    _move(plant, load)
    r = plant.read("tail.bend")
    truth = plant.ground_truth()
    usteps = st.steps_per_rev * st.microsteps
    gear = plant.device.machine.tail.gear_ratio
    expected_count = round(TARGET_RAD * gear / (2 * math.pi) * usteps)
    print(
        f"\nstepper at 80 % pull-out load: count {r.counts} (target {expected_count}), "
        f"slip {truth.stepper_slip_steps:+.3f} full steps, "
        f"stage {math.degrees(truth.tail_bend_rad):.4f} deg"
    )
    assert r.counts == expected_count
    assert not r.status & DriveStatus.LOST_STEPS
    assert abs(truth.stepper_slip_steps) < 1.0  # the rotor lags by its load angle only
    assert abs(truth.tail_bend_rad - r.position) < 2 * math.pi / st.steps_per_rev / gear


def test_stepper_loses_steps_when_overloaded(plant: PybulletPlant) -> None:
    st = plant.device.machine.stepper
    load = -_stage_torque(plant, 1.3 * st.holding_torque_Nm)  # beyond any torque it can make
    _move(plant, load, seconds=1.0)
    r = plant.read("tail.bend")
    truth = plant.ground_truth()
    print(
        f"\nstepper at 130 % holding-torque load: count {r.counts}, reported "
        f"{math.degrees(r.position):.3f} deg, true {math.degrees(truth.tail_bend_rad):.3f} deg, "
        f"slip {truth.stepper_slip_steps:+.1f} full steps"
    )
    assert r.status & DriveStatus.LOST_STEPS
    assert abs(truth.stepper_slip_steps) >= 4.0  # at least one electrical cycle
    assert abs(truth.tail_bend_rad - r.position) > math.radians(0.1)
    # the count is what was commanded: the open-loop drive cannot know where the rotor went
    assert r.position > 0.0 and truth.tail_bend_rad < r.position
    # removing the load does not bring the steps back
    plant.set_disturbance("tail.bend", 0.0)
    plant.step(500)
    assert plant.read("tail.bend").status & DriveStatus.LOST_STEPS
    assert abs(plant.ground_truth().stepper_slip_steps) >= 4.0 - 1e-6


def test_stepper_respects_rate_and_acceleration_limits(plant: PybulletPlant) -> None:
    st = plant.device.machine.stepper
    plant.command("tail.bend", TARGET_RAD)
    counts = []
    for _ in range(400):
        plant.step()
        counts.append(plant.read("tail.bend").counts)
    rates = [(b - a) / plant.dt_s for a, b in zip(counts, counts[1:], strict=False)]
    assert max(abs(v) for v in rates) <= st.max_step_rate_hz + 1.0 / plant.dt_s
    # accelerating from rest: after 0.1 s it cannot exceed a t^2 / 2
    assert counts[99] <= 0.5 * st.max_accel_hz_s * 0.1**2 + 2
