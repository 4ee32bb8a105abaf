"""Bad commands saturate and are flagged, NaN/inf fault the drive, and nothing makes the plant
raise mid-run; the e-stop cuts power; readings, switches, registry and lifecycle."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bench.device import load_device
from bench.errors import PlantError
from bench.plant import make_plant
from bench.plant.api import ALL_AXES, DriveFault, DriveStatus, Plant
from bench.plant.pybullet_plant import PybulletPlant


def _finite_state(plant: PybulletPlant) -> bool:
    t = plant.ground_truth()
    return all(math.isfinite(v) for v in t.joint_positions.values()) and all(
        math.isfinite(v) for v in t.joint_velocities.values()
    )


def test_setpoint_beyond_travel_is_clamped_and_flagged(plant: PybulletPlant) -> None:
    travel = plant.device.machine.handle.travel_x_m
    plant.command("left.handle_x", travel.max + 0.5)
    assert plant.read("left.handle_x").status & DriveStatus.POSITION_LIMIT
    seen = DriveStatus.OK
    for _ in range(300):
        plant.step(10)
        seen |= plant.read("left.handle_x").status
    r = plant.read("left.handle_x")
    assert seen & DriveStatus.VELOCITY_LIMIT  # a 0.5 m jump runs at the speed limit
    assert seen & DriveStatus.TORQUE_LIMIT  # and starts at the torque limit
    assert abs(r.position - travel.max) < 1e-4
    assert plant.limit_switches()["left.handle_x.max"]
    assert r.status & DriveStatus.LIMIT_SWITCH
    assert not plant.limit_switches()["right.handle_x.max"]
    assert plant.ground_truth().joint_positions["left_handle_x"] <= travel.max + 1e-3
    # a velocity feed-forward beyond the limit is clamped too
    plant.command("left.handle_phi", plant.read("left.handle_phi").position, 1e6)
    plant.step()
    assert abs(plant.read("left.handle_phi").velocity) < 10.0


def test_a_drive_at_its_limits_is_powered_and_one_off_or_in_fault_is_not(
    plant: PybulletPlant,
) -> None:
    # REQ-ROM-002 judges joint speeds "while the drives are powered": a drive saturating at its
    # speed or torque limit is driving the arm at its fastest, and must count as powered
    plant.command("left.handle_x", plant.device.machine.handle.travel_x_m.max + 0.5)
    saturated = []
    for _ in range(300):
        plant.step(10)
        r = plant.read("left.handle_x")
        if r.status & (DriveStatus.VELOCITY_LIMIT | DriveStatus.TORQUE_LIMIT):
            saturated.append(r)
    assert saturated and all(r.powered for r in saturated)
    assert max(abs(r.velocity) for r in saturated) > 0.1
    plant.enable("left.handle_x", False)
    assert not plant.read("left.handle_x").powered
    assert plant.read("right.handle_x").powered
    plant.set_estop(True)
    plant.step()
    assert not plant.read("right.handle_x").powered  # safe torque off: FAULT


@pytest.mark.parametrize("bad", [None, "left", [1.0], object()])
def test_a_command_that_is_no_number_faults_the_drive(plant: PybulletPlant, bad: object) -> None:
    """Compiled or not, a value that is no number reaches the plant's own check."""
    plant.command("left.handle_x", bad)  # type: ignore[arg-type]
    assert plant.read("left.handle_x").fault_code == DriveFault.INVALID_COMMAND
    plant.step(10)
    assert _finite_state(plant)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_command_faults_the_drive(plant: PybulletPlant, bad: float) -> None:
    before = plant.read("right.handle_z").position
    plant.command("right.handle_z", bad)
    plant.step(200)
    r = plant.read("right.handle_z")
    assert r.status & DriveStatus.FAULT and r.status & DriveStatus.DISABLED
    assert r.fault_code == DriveFault.INVALID_COMMAND
    assert abs(r.position - before) < 2e-3  # the brake holds the axis
    assert plant.read("left.handle_z").status == DriveStatus.OK  # the others carry on
    plant.enable("right.handle_z")  # refused while faulted
    assert plant.read("right.handle_z").status & DriveStatus.FAULT
    plant.reset_fault("right.handle_z")
    plant.enable("right.handle_z")
    plant.command("right.handle_z", before)
    plant.step(300)
    r = plant.read("right.handle_z")
    assert r.status == DriveStatus.OK and r.fault_code == DriveFault.NONE
    assert abs(r.position - before) < 1e-4
    plant.command("tail.bend", bad)
    plant.step(10)
    assert plant.read("tail.bend").fault_code == DriveFault.INVALID_COMMAND
    assert _finite_state(plant)


def test_unknown_axis_is_a_plant_error_naming_it(plant: PybulletPlant) -> None:
    with pytest.raises(PlantError, match="left.handle_y"):
        plant.command("left.handle_y", 0.0)
    with pytest.raises(PlantError, match="middle"):
        plant.force("middle")


def test_estop_cuts_every_drive_until_reset(plant: PybulletPlant) -> None:
    plant.set_estop(True)
    assert plant.estop_pressed
    plant.step(300)
    for axis in ALL_AXES:
        r = plant.read(axis)
        assert r.status & DriveStatus.FAULT and r.fault_code == DriveFault.ESTOP, axis
    z = plant.ground_truth().joint_positions["left_handle_z"]
    plant.step(500)
    assert abs(plant.ground_truth().joint_positions["left_handle_z"] - z) < 1e-3  # brakes hold
    plant.reset_fault("left.handle_x")  # refused while the button is pressed
    assert plant.read("left.handle_x").fault_code == DriveFault.ESTOP
    plant.set_estop(False)
    for axis in ALL_AXES:
        plant.reset_fault(axis)
    plant.enable_all()
    plant.step(100)
    assert all(plant.read(a).fault_code == DriveFault.NONE for a in ALL_AXES)
    assert all(not plant.read(a).status & DriveStatus.DISABLED for a in ALL_AXES)


def test_drives_power_up_disabled_with_brakes_holding() -> None:
    with PybulletPlant() as p:
        assert all(p.read(a).status & DriveStatus.DISABLED for a in ALL_AXES)
        before = p.ground_truth()
        p.step(500)
        after = p.ground_truth()
        for j in ("left_handle_x", "left_handle_z", "bed_lift", "support_height"):
            assert abs(after.joint_positions[j] - before.joint_positions[j]) < 2e-3, j


def test_setup_axes_ramp_at_their_speed_limit(plant: PybulletPlant) -> None:
    sa = plant.device.machine.setup_axes.support_height
    start = plant.read("setup.support_height").position
    plant.command("setup.support_height", start - 0.05)
    plant.step(1000)
    moved = start - plant.read("setup.support_height").position
    assert plant.read("setup.support_height").status & DriveStatus.VELOCITY_LIMIT
    assert moved == pytest.approx(sa.max_speed_m_s * 1.0, abs=2e-3)
    plant.step(5000)
    r = plant.read("setup.support_height")
    assert abs(r.position - (start - 0.05)) <= sa.resolution_m
    assert r.counts == round(r.position / sa.resolution_m)
    # the patient's trunk went down with the support: the chain origin follows
    assert plant.ground_truth().chain_origin_m[2] == pytest.approx(
        plant.device.machine.bed.lift_default_m
        + start
        - 0.05
        + plant.device.machine.abdominal_support.pivot_offset_m,
        abs=1e-3,
    )


def test_force_sensor_reads_the_hanging_arm_and_noise_is_seeded() -> None:
    dev = load_device()
    arm_weight = 9.81 * sum(
        dev.patient.segment_mass_kg(s) for s in ("upper_arm", "forearm", "hand")
    )
    readings = []
    for _ in range(2):
        with PybulletPlant(dev, seed=7, noise=True) as p:
            p.enable_all()
            p.step(300)
            readings.append([p.force("left") for _ in range(5)])
            quiet = PybulletPlant(dev)
            quiet.enable_all()
            quiet.step(300)
            f = quiet.force("left")
            quiet.close()
    assert readings[0] == readings[1]
    assert len({r.fz_N for r in readings[0]}) > 1  # noisy
    assert -arm_weight < f.fz_N < 0.0  # the hand pulls down on the grip, the shoulder carries some


def test_garbage_commands_never_make_the_plant_raise() -> None:
    values = st.one_of(
        st.floats(allow_nan=True, allow_infinity=True),
        st.floats(min_value=-10.0, max_value=10.0),
    )
    ops = st.one_of(
        st.tuples(st.just("command"), st.sampled_from(ALL_AXES), values, values),
        st.tuples(st.just("enable"), st.sampled_from(ALL_AXES), st.booleans(), st.just(0.0)),
        st.tuples(st.just("reset_fault"), st.sampled_from(ALL_AXES), st.just(0.0), st.just(0.0)),
        st.tuples(st.just("estop"), st.just(""), st.booleans(), st.just(0.0)),
        st.tuples(st.just("load"), st.sampled_from(ALL_AXES), values, st.just(0.0)),
    )

    with PybulletPlant() as p:
        p.enable_all()

        @settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
        @given(st.lists(ops, max_size=10))
        def run(seq: list[tuple[str, str, object, float]]) -> None:
            for op, axis, a, b in seq:
                if op == "command":
                    p.command(axis, a, b)  # type: ignore[arg-type]
                elif op == "enable":
                    p.enable(axis, bool(a))
                elif op == "reset_fault":
                    p.reset_fault(axis)
                elif op == "estop":
                    p.set_estop(bool(a))
                else:
                    p.set_disturbance(axis, a)  # type: ignore[arg-type]
                p.step(5)
            for axis in ALL_AXES:
                p.read(axis)
            p.force("left")
            p.limit_switches()
            assert _finite_state(p)

        run()


def test_registry_lifecycle_and_protocol() -> None:
    p = make_plant("pybullet", dt_s=1e-3)
    assert isinstance(p, Plant) and isinstance(p, PybulletPlant)
    p.step(3)
    assert p.time_s == pytest.approx(0.003)
    p.reset()
    assert p.time_s == 0.0
    p.close()
    p.close()  # idempotent
    with pytest.raises(PlantError):
        p.step()
    with pytest.raises(PlantError, match="unknown plant"):
        make_plant("mujoco")
    with pytest.raises(PlantError, match="dt_s"):
        PybulletPlant(dt_s=0.0)


def test_patient_files_change_the_model() -> None:
    q_home = load_device().trajectory.offsets_rad
    seen = set()
    for name in ("female_p05", "male_p95"):
        dev = load_device(patient=name)
        with PybulletPlant(dev) as p:
            t = p.ground_truth()
            for s in ("left", "right"):
                np.testing.assert_allclose(t.arms[s].q_rad, q_home, atol=1e-5)
                assert abs(p.layout.handle_plane_y[s]) == dev.patient.half_shoulder_width_m
            seen.add(round(t.left.handle_pose[0], 6))
    assert len(seen) == 2
