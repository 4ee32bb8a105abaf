"""``${name}`` substitution, the cartesian product and its ids, and ``bench list``."""

from __future__ import annotations

from pathlib import Path

import pytest

from bench.cli import EXIT_INVALID, EXIT_OK, main
from bench.scenario import ScenarioParamError, combination_id, expand
from bench.scenario.params import check_references, references
from bench.yamlio import parse_yaml

ROOT = Path(__file__).resolve().parents[2]

TEXT = """name: p
description: speed ${speed} for ${patient}
params:
  reps: 2
parametrize:
  patient: [female_p05, male_p95]
  speed: [0.5, 1.0, 1.5]
steps:
  - hmi: {command: start, mode: passive_sync, speed: "${speed}", repetitions: "${reps}"}
  - wait: {until: "cycles >= ${reps}"}
"""


def test_cartesian_product_in_file_order_with_typed_values() -> None:
    doc = parse_yaml(TEXT, "p.yaml")
    check_references(doc)
    variants = expand(doc)
    assert [v.id for v in variants] == [
        f"patient={p}-speed={s}" for p in ("female_p05", "male_p95") for s in (0.5, 1.0, 1.5)
    ]
    v = variants[4]
    hmi = v.data["steps"][0]["hmi"]
    assert hmi["speed"] == 1.0 and isinstance(hmi["speed"], float)
    assert hmi["repetitions"] == 2 and isinstance(hmi["repetitions"], int)
    assert v.data["steps"][1]["wait"]["until"] == "cycles >= 2"
    assert v.data["description"] == "speed 1.0 for male_p95"
    assert v.sources[("steps", 0, "hmi", "speed")] == ("parametrize", "speed", 1)
    assert v.sources[("steps", 0, "hmi", "repetitions")] == ("params", "reps")
    # the document itself is not changed
    assert doc.data["steps"][0]["hmi"]["speed"] == "${speed}"


def test_no_parametrize_is_one_variant_with_an_empty_id() -> None:
    doc = parse_yaml("name: a\nparams: {x: 1}\nsteps: [{wait: {for_s: '${x}'}}]\n", "a.yaml")
    check_references(doc)
    (v,) = expand(doc)
    assert v.id == "" and v.data["steps"][0]["wait"]["for_s"] == 1


def test_references_skip_the_parameter_sections() -> None:
    doc = parse_yaml(TEXT, "p.yaml")
    names = {name for _, name in references(doc.data)}
    assert names == {"speed", "patient", "reps"}


def test_parameters_cannot_use_parameters() -> None:
    doc = parse_yaml("name: a\nparams:\n  x: 1\n  y: '${x}'\nsteps: []\n", "a.yaml")
    with pytest.raises(ScenarioParamError) as info:
        check_references(doc)
    assert info.value.line == 4 and info.value.key == "params.y"


def test_combination_id() -> None:
    assert combination_id({"patient": "male_p95", "speed": 0.5}) == "patient=male_p95-speed=0.5"
    assert combination_id({"on": True, "n": 3}) == "on=true-n=3"


def test_bench_list_expands_parametrisations(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["list", str(ROOT / "scenarios")]) == EXIT_OK
    out = capsys.readouterr().out.splitlines()
    assert out[0].split() == ["id", "name", "file", "proves"]
    ids = [line.split()[0] for line in out[1:]]
    assert "patient_sweep[patient=male_p95-speed=0.5]" in ids
    assert "paper_validation" in ids
    assert len([i for i in ids if i.startswith("patient_sweep[")]) == 8
    row = next(line for line in out if line.startswith("estop_during_motion "))
    assert "E-stop during motion" in row


def test_bench_list_of_a_broken_file_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    bad = ROOT / "tests" / "scenario" / "broken" / "unknown_patient.yaml"
    assert main(["list", str(bad)]) == EXIT_INVALID
    assert f"{bad}:5: patient: unknown patient" in capsys.readouterr().err


def test_bench_list_with_an_override(capsys: pytest.CaptureFixture[str]) -> None:
    path = ROOT / "scenarios" / "patient_sweep.yaml"
    assert main(["list", "-p", "speed=0.5", str(path)]) == EXIT_OK
    ids = [line.split()[0] for line in capsys.readouterr().out.splitlines()[1:]]
    assert len(ids) == 4 and all(i.endswith("speed=0.5]") for i in ids)


def test_a_semantic_error_in_a_substituted_value_points_at_its_definition(tmp_path: Path) -> None:
    from bench.scenario import ScenarioSemanticError, load_scenario

    p = tmp_path / "s.yaml"
    p.write_text(
        "name: s\ndescription: d\npatient: ${patient}\nparametrize:\n"
        "  patient:\n    - male_p50\n    - male_p96\n"
        "steps:\n  - expect: {state: idle}\n"
    )
    with pytest.raises(ScenarioSemanticError) as info:
        load_scenario(p)
    err = info.value
    assert (err.line, err.key) == (7, "parametrize.patient[1]")
    assert "unknown patient 'male_p96'" in str(err) and "(used at patient, line 3)" in str(err)


def test_parametrising_over_modes(tmp_path: Path) -> None:
    from bench.controller.states import Mode
    from bench.scenario import HmiStep, load_scenario

    p = tmp_path / "m.yaml"
    p.write_text(
        "name: m\ndescription: d\nparametrize:\n  mode: [passive_sync, passive_alternating]\n"
        "steps:\n  - hmi: {command: start, mode: '${mode}'}\n  - expect: {mode: '${mode}'}\n"
    )
    scenarios = load_scenario(p)
    assert [s.full_id for s in scenarios] == ["m[mode=passive_sync]", "m[mode=passive_alternating]"]
    modes = [s.steps[0].mode for s in scenarios if isinstance(s.steps[0], HmiStep)]
    assert modes == [Mode.PASSIVE_SYNC, Mode.PASSIVE_ALTERNATING]
