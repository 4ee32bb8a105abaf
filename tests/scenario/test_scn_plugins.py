"""Step kinds and check kinds are plug-ins: one module each, found by name, each with a schema
fragment, requirement ids and a test; adding one touches one file (plus its test)."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import pytest

from bench.scenario import oracles, steps
from bench.scenario.schema import build

ROOT = Path(__file__).resolve().parents[2]
TESTS = ROOT / "tests"


def _test_text() -> str:
    return "\n".join(p.read_text(encoding="utf-8") for p in TESTS.rglob("*.py")) + "\n".join(
        p.read_text(encoding="utf-8") for p in TESTS.rglob("*.yaml")
    )


def test_every_step_kind_has_a_module_a_schema_fragment_and_a_test() -> None:
    text = _test_text()
    schema = build()
    for name, kind in steps.load_all().items():
        assert kind.run.__module__ == f"bench.scenario.steps.{name}", name
        assert kind.schema.get("type") == "object" and kind.schema.get("properties"), name
        assert schema["$defs"]["step"]["properties"][name] == {"$ref": f"#/$defs/{name}"}
        assert re.search(rf"- {name}:", text), f"no test uses the step kind '{name}'"


def test_every_check_kind_has_a_schema_fragment_requirements_and_a_test() -> None:
    from bench.requirements import shipped

    text = _test_text()
    schema = build()
    known = {r.id for r in shipped()}
    for name, kind in oracles.load_all().items():
        assert f"check_{name}" in schema["$defs"], name
        props = kind.schema.get("properties")
        assert isinstance(props, dict), f"{name}: a schema fragment with properties"
        params = {"event": "estop"} if name == "reaction" else {}
        ids = kind.requirements(params)
        assert (ids or kind.of_bench) and set(ids) <= known, f"{name} verifies {ids}"
        assert re.search(rf"\b{name}\b", text), f"no test names the check kind '{name}'"


def test_the_shipped_schema_is_the_generated_one() -> None:
    shipped = json.loads((ROOT / "bench" / "schemas" / "scenario.schema.json").read_text())
    assert shipped == build(), "run python -m bench.scenario.schema"


NEW_FAMILY = """
from bench.scenario.oracles import CheckKind, register
from bench.scenario.oracles.common import result


def always_ten(record, check):
    return result(check, 10.0, 20.0, "ms", True, "always_ten: 10 ms")


register(CheckKind("always_ten", {"type": "object", "additionalProperties": False,
                                  "properties": {}}, always_ten, lambda p: ("REQ-PROT-004",)))
"""


def test_a_new_check_family_is_one_module(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "extra_family.py").write_text(NEW_FAMILY)
    monkeypatch.setattr(oracles, "__path__", [*oracles.__path__, str(tmp_path)])
    monkeypatch.setattr(oracles, "CHECK_KINDS", dict(oracles.CHECK_KINDS))
    try:
        kinds = oracles.load_all()
        assert "always_ten" in kinds
        assert "check_always_ten" in build()["$defs"]
    finally:
        sys.modules.pop("bench.scenario.oracles.extra_family", None)


def test_the_safety_matrix_files_are_the_written_ones() -> None:
    from bench.scenario import matrix

    assert matrix.main(["--check"]) == 0, "run python -m bench.scenario.matrix"


def test_the_safety_matrix_covers_every_event_in_every_mode_and_on_each_side() -> None:
    from bench.scenario import matrix, validate_paths

    v = validate_paths([matrix.OUT])
    assert not v.errors, v.errors
    ids = {s.full_id for s in v.scenarios}
    for mode in ("sync", "alternating", "bend", "active"):
        for event in matrix.EVENTS:
            assert any(i.startswith(f"{event}_{mode}") for i in ids), (event, mode)
        assert {f"force_cap_{mode}[side=left]", f"force_cap_{mode}[side=right]"} <= ids
        kinds = [i for i in ids if i.startswith(f"node_heartbeat_{mode}")]
        assert len(kinds) == 6, kinds  # two drives, stepper, setup, force sensor, safety node
