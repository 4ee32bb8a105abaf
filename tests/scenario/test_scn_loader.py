"""The shipped scenarios validate; the loader gives typed, SI, line-marked objects."""

from __future__ import annotations

import dataclasses
import json
import math
from importlib import resources
from pathlib import Path

import pytest

from bench.cli import EXIT_OK, main
from bench.errors import ScenarioError
from bench.plant.api import ALL_AXES
from bench.protocol import Command, FaultCode, Mode, Reject, State
from bench.scenario import (
    BusFaultStep,
    EstopStep,
    ExpectStep,
    HeartbeatLossStep,
    HmiStep,
    ScenarioSemanticError,
    WaitStep,
    bus_spec_problem,
    find_scenarios,
    load_scenario,
    si,
    validate_paths,
)
from bench.scenario.loader import dbc_names

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
SHIPPED = sorted(SCENARIOS.glob("*.yaml"))
REQUIRED = {
    "passive_sync",
    "passive_alternating",
    "lateral_bend",
    "active",
    "paper_validation",
    "estop_during_motion",
    "heartbeat_loss",
    "force_cap",
    "patient_sweep",
    "patient_sweep_realistic",
    "patient_mismatch",
    "forearm_entered_too_long",
}
SCHEMA_LINE = "# yaml-language-server: $schema=../bench/schemas/scenario.schema.json"


def _schema() -> dict:
    text = resources.files("bench.schemas").joinpath("scenario.schema.json").read_text()
    return json.loads(text)


def _line_of(path: Path, needle: str) -> int:
    for i, line in enumerate(path.read_text().splitlines(), start=1):
        if needle in line:
            return i
    raise AssertionError(f"{needle!r} not in {path}")


def _write(tmp_path: Path, body: str, name: str = "s.yaml") -> Path:
    p = tmp_path / name
    p.write_text(body)
    return p


BASE = """name: t
description: a test scenario
steps:
  - hmi: {command: setup}
  - wait: {until: ready, timeout_s: 30}
"""


# -- the shipped library ------------------------------------------------------------------------


def test_the_library_has_the_required_scenarios() -> None:
    assert {p.stem for p in SHIPPED} >= REQUIRED


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_shipped_scenario_validates_and_says_what_it_proves(path: Path) -> None:
    lines = path.read_text().splitlines()
    assert lines[0] == SCHEMA_LINE
    header = [ln for ln in lines[1:8] if ln.startswith("# ") and "Proves" in ln]
    assert header, "a comment header saying what the scenario proves"
    scenarios = load_scenario(path)
    assert scenarios
    for s in scenarios:
        assert s.name == path.stem
        assert s.description and "${" not in s.description
        assert s.checks or any(isinstance(st, ExpectStep) for st in s.steps)


def test_bench_validate_accepts_the_library(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["validate", str(SCENARIOS)]) == EXIT_OK
    assert "scenario(s) valid" in capsys.readouterr().out


def test_patient_sweep_expands_over_patients_and_speeds() -> None:
    scenarios = load_scenario(SCENARIOS / "patient_sweep.yaml")
    ids = [s.id for s in scenarios]
    assert len(ids) == 8 == len(set(ids))
    assert ids[0] == "patient=female_p05-speed=0.5"
    assert "patient=male_p95-speed=1.0" in ids
    by_id = {s.id: s for s in scenarios}
    assert by_id["patient=default-speed=0.5"].patient is None
    assert by_id["patient=male_p95-speed=0.5"].device.patient.name == "male_p95"
    steps = by_id["patient=male_p95-speed=0.5"].steps
    start = next(st for st in steps if isinstance(st, HmiStep) and st.command is Command.START)
    assert start.speed == 0.5
    full = by_id["patient=male_p95-speed=0.5"].full_id
    assert full == "patient_sweep[patient=male_p95-speed=0.5]"
    assert "male_p95 at speed 0.5" in by_id["patient=male_p95-speed=0.5"].description


def test_paper_validation_holds_the_papers_jtraj_case() -> None:
    (s,) = load_scenario(SCENARIOS / "paper_validation.yaml")
    case = s.check("jtraj_case")
    assert case.params["qa_rad"] == pytest.approx((0, 0, math.pi / 2, math.pi / 7, math.pi / 6, 0))
    assert case.params["qb_rad"] == pytest.approx((0, 0, math.pi / 2, math.pi / 8, 0, 0))
    assert case.params["samples"] == 21
    assert case.params["arm_joints"] == (3, 4, 5)
    # on the realistic patient the paper's anchor: at most 3 deg
    assert s.patient_model == "realistic"
    assert s.check("ik_consistency").params["max_rad"] == pytest.approx(math.radians(3))
    assert s.check("period").params["expected_s"] == 24


# -- the schema stays in step with the code -----------------------------------------------------


def test_schema_id_and_enums_match_the_code() -> None:
    schema = _schema()
    assert schema["$id"] == "urn:crawl-bench:scenario"
    defs = schema["$defs"]
    assert defs["state"]["enum"] == [s.name.lower() for s in State]
    assert defs["fault"]["enum"] == [f.name.lower() for f in FaultCode]
    assert defs["mode"]["enum"] == [m.name.lower() for m in Mode if m is not Mode.NONE]
    assert defs["reject"]["enum"] == [r.name.lower() for r in Reject]
    commands = [c.name.lower() for c in Command if c is not Command.NONE]
    assert defs["hmi"]["properties"]["command"]["enum"] == commands
    assert defs["axis"]["enum"] == list(ALL_AXES)


def test_schema_bus_fault_kinds_match_the_can_layer() -> None:
    from bench.canbus import faults

    assert _schema()["$defs"]["bus_fault"]["properties"]["kind"]["enum"] == list(faults.KINDS)


def test_bus_fault_becomes_a_fault_spec(tmp_path: Path) -> None:
    p = _write(
        tmp_path,
        BASE + "  - inject:\n      bus_fault: {kind: delay, message: HMI_Heartbeat, "
        "for_s: 0.5, delay_ms: 20}\n  - expect: {state: ready}\n",
    )
    (s,) = load_scenario(p)
    step = s.steps[2]
    assert isinstance(step, BusFaultStep)
    assert step.fault.delay_s == pytest.approx(0.02)
    spec = step.fault.fault_spec(start_s=3.0)
    assert (spec.kind, spec.start_s, spec.end_s) == ("delay", 3.0, 3.5)


# -- typed objects, SI units, lines ---------------------------------------------------------------


def test_objects_are_typed_frozen_si_and_line_marked() -> None:
    path = SCENARIOS / "passive_alternating.yaml"
    (s,) = load_scenario(path)
    start = s.steps[4]
    assert isinstance(start, HmiStep)
    assert start.command is Command.START and start.mode is Mode.PASSIVE_ALTERNATING
    assert start.rom is not None and start.rom.shoulder is not None
    assert start.rom.shoulder.min == pytest.approx(math.radians(60))
    assert start.rom.wrist is not None and start.rom.wrist.max == pytest.approx(math.radians(40))
    assert start.line == _line_of(path, "command: start") - 1
    assert s.steps[0].line == _line_of(path, "- setup:")
    expect = s.steps[7]
    assert isinstance(expect, ExpectStep) and expect.within_s == pytest.approx(0.1)
    assert expect.state is State.STOPPING
    height = s.steps[3]
    assert isinstance(height, ExpectStep) and height.position is not None
    assert height.position.axis == "setup.support_height"
    assert height.position.position == pytest.approx(0.22)
    assert height.position.tol == pytest.approx(0.001)
    wait = s.steps[5]
    assert isinstance(wait, WaitStep) and wait.until is not None and wait.until.cycles == 1
    assert [c.name for c in s.checks][:2] == ["ik_consistency.left", "ik_consistency.right"]
    assert s.checks[0].line == _line_of(path, "side: left")
    assert "tol_rad" not in s.check("range_of_motion").params  # the requirement's limit
    assert s.check("range_of_motion").requirements == ("REQ-ROM-001",)
    assert s.check("phase").params["expected_rad"] == pytest.approx(math.pi)
    implicit = {c.name for c in s.checks if c.implicit}
    assert {"tracking", "conformance", "cycle_times", "stop_ramp", "setup"} <= implicit
    assert s.check("final_state").params["state"] is State.READY
    assert (s.firmware, s.clock, s.bus, s.seed, s.timeout_s) == (
        "reference",
        "virtual",
        "virtual",
        0,
        120.0,
    )
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.steps[0].line = 1  # type: ignore[misc]
    with pytest.raises(TypeError):
        s.checks[0].params["max_rad"] = 1.0  # type: ignore[index]


def test_rotary_axis_positions_are_in_radians() -> None:
    left, right = load_scenario(SCENARIOS / "lateral_bend.yaml")  # bend: [10, -10]
    for s, deg in ((left, 10), (right, -10)):
        bend = next(st for st in s.steps if isinstance(st, ExpectStep) and st.position is not None)
        assert bend.position is not None and bend.position.axis == "tail.bend"
        assert bend.position.position == pytest.approx(math.radians(deg))
    assert bend.position.tol == pytest.approx(math.radians(0.5))
    assert bend.within_s == pytest.approx(10.0)


def test_inject_steps(tmp_path: Path) -> None:
    p = _write(
        tmp_path,
        BASE + "  - inject: {estop: press}\n  - inject: {heartbeat_loss: hmi, for_s: 1}\n"
        "  - expect: {state: estop_latched, fault: estop, within_ms: 50}\n",
    )
    (s,) = load_scenario(p)
    estop, hb, expect = s.steps[2:]
    assert isinstance(estop, EstopStep) and estop.pressed
    assert isinstance(hb, HeartbeatLossStep) and hb.for_s == 1.0
    if dbc_names() is not None:
        assert hb.node == "HMI"
    assert isinstance(expect, ExpectStep) and expect.fault is FaultCode.ESTOP


def test_si_converts_edge_units_in_one_place() -> None:
    out = si({"max_deg": 3, "max_mm": 2, "within_ms": 50, "tol_pct": 10, "rom_deg": {"a": [0, 90]}})
    assert out["max_rad"] == pytest.approx(math.radians(3))
    assert out["max_m"] == pytest.approx(0.002)
    assert out["within_s"] == pytest.approx(0.05)
    assert out["tol_pct"] == 10
    assert out["rom_rad"]["a"][1] == pytest.approx(math.pi / 2)


# -- semantic checks that need the DBC, overrides, paths ----------------------------------------


@pytest.mark.skipif(dbc_names() is None, reason="no readable DBC in assets/")
@pytest.mark.parametrize(
    ("step", "line", "fragment"),
    [
        (
            "  - inject:\n      bus_fault: {kind: drop, message: LeftHandleX_Stats}",
            7,
            "unknown message 'LeftHandleX_Stats' in the DBC; did you mean 'LeftHandleX_Status'?",
        ),
        ("  - inject: {heartbeat_loss: LeftHandlX}", 6, "unknown node 'LeftHandlX'; did you mean"),
    ],
)
def test_names_are_checked_against_the_dbc(
    tmp_path: Path, step: str, line: int, fragment: str
) -> None:
    p = _write(tmp_path, BASE + step + "\n  - expect: {state: ready}\n")
    with pytest.raises(ScenarioSemanticError) as info:
        load_scenario(p)
    assert fragment in str(info.value)
    assert info.value.line == line


def test_overrides_pin_axes_and_replace_params() -> None:
    path = SCENARIOS / "patient_sweep.yaml"
    pinned = load_scenario(path, {"patient": "male_p50"})
    assert [s.id for s in pinned] == ["patient=male_p50-speed=0.5", "patient=male_p50-speed=1.0"]
    (s,) = load_scenario(SCENARIOS / "passive_sync.yaml", {"repetitions": 3})
    assert s.values["repetitions"] == 3
    wait = s.steps[5]
    assert isinstance(wait, WaitStep) and wait.until is not None and wait.until.cycles == 3
    with pytest.raises(ScenarioError, match="unknown parameter 'sped'"):
        load_scenario(SCENARIOS / "passive_sync.yaml", {"sped": 1})


def test_relative_device_and_patient_files(tmp_path: Path) -> None:
    assets = ROOT / "assets"
    p = _write(
        tmp_path,
        f"device: {assets / 'device.yaml'}\npatient: {assets / 'patients' / 'male_p50.yaml'}\n"
        + BASE
        + "  - expect: {state: ready}\n",
    )
    (s,) = load_scenario(p)
    assert s.device.patient.name == "male_p50"
    assert s.device_path == assets / "device.yaml"


def test_a_broken_device_file_is_reported_at_the_device_key(tmp_path: Path) -> None:
    bad = tmp_path / "device.yaml"
    bad.write_text("name: x\n")
    p = _write(tmp_path, "device: device.yaml\n" + BASE + "  - expect: {state: ready}\n")
    with pytest.raises(ScenarioSemanticError) as info:
        load_scenario(p)
    assert info.value.line == 1 and info.value.key == "device"
    assert "cannot load the device" in str(info.value) and str(bad) in str(info.value)


def test_validate_paths_finds_missing_paths_and_duplicate_ids(tmp_path: Path) -> None:
    body = BASE + "  - expect: {state: ready}\n"
    _write(tmp_path, body, "a.yaml")
    _write(tmp_path, body, "b.yaml")
    v = validate_paths([tmp_path, tmp_path / "nope"])
    assert not v.ok
    msgs = [str(e) for e in v.errors]
    assert any("nope: no such file or directory" in m for m in msgs)
    assert any(m.startswith(f"{tmp_path / 'b.yaml'}:1: name: scenario id 't'") for m in msgs)
    assert [s.name for s in v.scenarios] == ["t"]
    files, errors = find_scenarios([tmp_path])
    assert [f.name for f in files] == ["a.yaml", "b.yaml"] and not errors


@pytest.mark.parametrize(
    "spec",
    [
        "virtual",
        "virtual:bench1",
        "socketcan:vcan0",
        "socketcan:can0@500000",
        "remote:ws://127.0.0.1:54701",
        "pcan:PCAN_USBBUS1@1000000",
    ],
)
def test_good_bus_specs(spec: str) -> None:
    assert bus_spec_problem(spec) is None


@pytest.mark.parametrize(
    ("spec", "fragment"),
    [
        ("socketcan", "needs a channel"),
        ("remote:127.0.0.1", "expected remote:ws://HOST:PORT"),
        ("pcan:X@0", "not a positive integer"),
        ("Virtual Bus", "is not an interface"),
        ("virtual:a b", "expected virtual or virtual:NAME"),
    ],
)
def test_bad_bus_specs(spec: str, fragment: str) -> None:
    problem = bus_spec_problem(spec)
    assert problem is not None and fragment in problem
