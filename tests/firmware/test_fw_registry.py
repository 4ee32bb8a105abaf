"""One registry of firmware specs: what each form makes, and the message a bad spec gets."""

from __future__ import annotations

import pytest

from bench.canbus import BenchClock
from bench.canbus.binding import load_binding
from bench.device import load_device
from bench.firmware import (
    FEATURES,
    Firmware,
    FirmwareContext,
    FirmwareError,
    firmware_names,
    make_firmware,
    spec_problem,
)
from bench.rig import BenchRig, unique_virtual_channel


def _ctx() -> FirmwareContext:
    spec = unique_virtual_channel("fw")
    return FirmwareContext(spec, BenchClock(), load_binding(), load_device())


@pytest.mark.parametrize(
    "spec",
    ["reference", "external", "faulty:ignores_estop", "python:pkg.mod:make", "sil:build/lib.so"],
)
def test_every_documented_form_is_a_valid_spec(spec: str) -> None:
    assert spec_problem(spec) is None


@pytest.mark.parametrize(
    ("spec", "says"),
    [
        ("", "is empty"),
        ("refrence", "did you mean 'reference'?"),
        ("faulty:nope", "unknown faulty firmware 'nope' (kinds:"),
        ("faulty:", "write it as faulty:KIND"),
        ("sil:", "write it as sil:PATH"),
        ("python:module_only", "write it as python:package.module:factory"),
        ("reference:x", "'reference' takes no argument"),
    ],
)
def test_a_bad_spec_says_what_is_wrong(spec: str, says: str) -> None:
    problem = spec_problem(spec)
    assert problem is not None and says in problem


def test_the_names_list_every_faulty_kind_and_the_open_forms() -> None:
    names = firmware_names()
    assert {"reference", "external", "faulty:wrong_crc"} <= set(names)
    assert "sil:PATH" in names and "python:package.module:factory" in names


def test_the_reference_is_a_lockstep_firmware_with_every_feature() -> None:
    fw = make_firmware("reference", _ctx())
    try:
        assert isinstance(fw, Firmware)
        assert fw.lockstep and fw.period_s == pytest.approx(0.005)
        assert fw.features == frozenset(FEATURES) and fw.died() is None
    finally:
        fw.close()
        fw.close()  # idempotent


class _Counting:
    """A Python firmware model of a team's own: it only counts its steps."""

    period_s = 0.01
    features = ("passive_sync",)

    def __init__(self) -> None:
        self.steps = 0

    def step(self) -> None:
        self.steps += 1


made: list[_Counting] = []


def make_counting(ctx: FirmwareContext) -> _Counting:
    made.append(_Counting())
    return made[-1]


def make_nothing(ctx: FirmwareContext) -> object:
    return object()


def test_a_python_firmware_is_stepped_every_period_of_its_own() -> None:
    made.clear()
    with BenchRig(firmware=f"python:{__name__}:make_counting") as rig:
        assert rig.firmware.features == frozenset({"passive_sync"})
        rig.run_for(0.1)
    assert made[0].steps == 10  # 0.1 s at a 10 ms period


def test_a_python_factory_without_step_is_refused_by_name() -> None:
    with pytest.raises(FirmwareError, match="make_nothing.*has no step"):
        make_firmware(f"python:{__name__}:make_nothing", _ctx())


def test_a_python_module_that_does_not_import_is_named() -> None:
    with pytest.raises(FirmwareError, match="cannot import no_such_pkg"):
        make_firmware("python:no_such_pkg.mod:make", _ctx())


def test_an_external_firmware_needs_the_wall_clock() -> None:
    from bench.errors import BenchError

    with pytest.raises(BenchError, match="runs on the wall clock: use --clock realtime"):
        BenchRig(firmware="external")


def test_a_stalled_wall_clock_firmware_skips_the_cycles_it_missed() -> None:
    """After a stall the standalone loop goes on from the cycle due now: replaying the missed
    cycles back to back would flood the bus with setpoints at several times their cycle."""
    import time

    from bench.canbus import BenchClock
    from bench.firmware.api import run_on_wall_clock

    class Stalls:
        period_s = 0.005

        def __init__(self, clock: BenchClock) -> None:
            self.clock = clock
            self.times: list[float] = []
            self.wall: list[float] = []

        def step(self) -> None:
            self.times.append(self.clock.now_s)
            self.wall.append(time.monotonic())
            if len(self.times) == 1:
                time.sleep(0.1)  # twenty cycles blocked (a bus send that waited, a busy host)

    clock = BenchClock()
    fw = Stalls(clock)
    late: list[tuple[float, float]] = []
    steps = run_on_wall_clock(
        fw,
        clock,
        duration_s=0.2,
        on_late=lambda t, s: late.append((t, s)),  # type: ignore[arg-type]
    )
    assert steps == len(fw.times)
    # the stall is told: the step due at 5 ms ran about 95 ms late (its frames went out so late)
    assert late and late[0][0] == pytest.approx(0.005) and 0.09 < late[0][1] < 0.2, late
    assert steps < 30, f"{steps} steps for 0.2 s of 5 ms cycles: the missed ones were replayed"
    assert fw.times[1] >= 0.1, f"the step after the stall is at {fw.times[1]} s, not the due one"
    bursts = sum(1 for a, b in zip(fw.wall[1:], fw.wall[2:], strict=False) if b - a < 0.001)
    assert bursts <= 2, f"{bursts} steps less than 1 ms apart after the stall"
