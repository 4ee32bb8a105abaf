"""Write ``bench/schemas/scenario.schema.json`` from the step and check kinds.

Each step kind (:mod:`bench.scenario.steps`) and check kind (:mod:`bench.scenario.oracles`)
carries its schema fragment; the enumerations (states, faults, modes, refusals) come from the
DBC's value tables (:mod:`bench.protocol`). Editors read the file (``# yaml-language-server:
$schema=...``) and the loader validates with it.

    python -m bench.scenario.schema           # rewrite the file
    python -m bench.scenario.schema --check   # exit 1 when it and the kinds disagree
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

OUT = Path(__file__).resolve().parents[1] / "schemas" / "scenario.schema.json"

_NAME_PATTERN = "^[A-Za-z_][A-Za-z0-9_]*$"
FIRMWARE_PATTERN = (
    r"^(reference|external|faulty:[a-z_]+|python:[A-Za-z_][\w.]*:[A-Za-z_]\w*|sil:\S.*)$"
)
_SCALARS = {"type": ["string", "number", "boolean"]}


def _enum(cls: Any, desc: str, skip: tuple[str, ...] = ()) -> dict[str, Any]:
    return {
        "enum": [m.name.lower() for m in cls if m.name.lower() not in skip],
        "description": desc,
    }


def build() -> dict[str, Any]:
    """The whole schema as a dict."""
    from bench.device.axes import ALL_AXES, SIDES
    from bench.firmware import FEATURES
    from bench.protocol import FaultCode, Mode, Reject, State
    from bench.scenario import oracles, steps

    step_kinds = steps.load_all()
    check_kinds = oracles.load_all()
    implicit = sorted(k for k, v in check_kinds.items() if v.implicit)
    defs: dict[str, Any] = {
        "state": _enum(State, "a controller state (bench.protocol.State, lower case)"),
        "fault": _enum(FaultCode, "a fault code (bench.protocol.FaultCode, lower case)"),
        "mode": _enum(Mode, "a training mode (bench.protocol.Mode, lower case)", ("none",)),
        "reject": _enum(
            Reject, "why the HMI's last command was refused (bench.protocol.Reject, lower case)"
        ),
        "axis": {"enum": list(ALL_AXES), "description": "a machine axis (bench.device.axes)"},
        "side": {"enum": [*SIDES, "both"], "description": "which handle (default both)"},
        "deg_range": {
            "type": "array",
            "items": {"type": "number"},
            "minItems": 2,
            "maxItems": 2,
            "description": "[min, max] in degrees",
        },
        "parameters": {
            "description": "the part of a scenario read before ${name} substitution",
            "type": "object",
            "properties": {
                "params": {
                    "type": "object",
                    "propertyNames": {"pattern": _NAME_PATTERN},
                    "additionalProperties": {
                        "anyOf": [_SCALARS, {"type": "array", "items": _SCALARS}]
                    },
                },
                "parametrize": {
                    "type": "object",
                    "propertyNames": {"pattern": _NAME_PATTERN},
                    "additionalProperties": {"type": "array", "items": _SCALARS, "minItems": 1},
                },
            },
        },
    }
    for k in step_kinds.values():
        defs[k.name] = dict(k.schema)
        defs.update({n: dict(v) for n, v in k.defs.items()})
    defs["step"] = {
        "type": "object",
        "additionalProperties": False,
        "description": "one step: a mapping with exactly one key, the step kind",
        "properties": {n: {"$ref": f"#/$defs/{n}"} for n in step_kinds},
        "minProperties": 1,
        "maxProperties": 1,
    }
    for ck in check_kinds.values():
        # a check without parameters may be written with no body at all (``- tracking:``)
        defs[f"check_{ck.name}"] = {**ck.schema, "type": ["object", "null"]}
    defs["check"] = {
        "type": "object",
        "additionalProperties": False,
        "description": "one whole-run check: a mapping with exactly one key, the check kind",
        "properties": {n: {"$ref": f"#/$defs/check_{n}"} for n in check_kinds},
        "minProperties": 1,
        "maxProperties": 1,
    }
    props: dict[str, Any] = {
        "name": {
            "type": "string",
            "minLength": 1,
            "description": "scenario name (letters, digits, _ - .)",
        },
        "description": {
            "type": "string",
            "minLength": 1,
            "description": "what the scenario proves",
        },
        "device": {
            "type": "string",
            "minLength": 1,
            "description": "device description YAML, "
            "relative to this file (default: the reference machine)",
        },
        "patient": {
            "type": "string",
            "minLength": 1,
            "description": "a shipped patient name "
            "(female_p05, male_p50, male_p95, default) or a patient file relative to this file",
        },
        "binding": {
            "type": "string",
            "minLength": 1,
            "description": "protocol binding YAML "
            "(roles to Message.Signal of a DBC), relative to this file (default: the shipped one)",
        },
        "firmware": {
            "type": "string",
            "pattern": FIRMWARE_PATTERN,
            "description": "the controller under test (default reference): reference, "
            "external, faulty:KIND, python:package.module:factory or sil:PATH (see "
            "bench.firmware)",
        },
        "clock": {"enum": ["virtual", "realtime"], "description": "bench clock (default virtual)"},
        "bus": {
            "type": "string",
            "minLength": 1,
            "description": "bus spec: virtual, virtual:NAME, "
            "socketcan:vcan0, remote:ws://HOST:PORT, INTERFACE:CHANNEL[@BITRATE]",
        },
        "seed": {
            "type": "integer",
            "minimum": 0,
            "maximum": 2**32 - 1,
            "description": "random seed (default 0)",
        },
        "timeout_s": {
            "type": "number",
            "exclusiveMinimum": 0,
            "description": "bench-time limit of the run (default 120)",
        },
        "entered": {
            "type": "object",
            "additionalProperties": False,
            "minProperties": 1,
            "description": "the arm chain the therapist enters over Hmi_PatientSetup, when it "
            "differs from the true patient's: an error (_mm) or a value (_m) per link",
            "properties": {
                f"{link}_{unit}": {"type": "number"}
                for link in ("abdomen_to_shoulder", "upper_arm", "forearm", "wrist_to_grip")
                for unit in ("mm", "m")
            },
        },
        "patient_model": {
            "enum": ["rigid", "realistic"],
            "description": "the plant's patient: rigid (the chain the firmware is told, glued "
            "to the grip) or realistic (shoulder girdle, grip compliance, passive joint limits); "
            "default: the patient file's",
        },
        "requires": {
            "type": "array",
            "items": {"enum": list(FEATURES)},
            "uniqueItems": True,
            "description": "firmware features the scenario needs (the modes it starts "
            "are added); a firmware without one reports the scenario not applicable",
        },
        "skip_conformance": {
            "type": "array",
            "items": {"enum": implicit},
            "uniqueItems": True,
            "description": "conformance checks (judged on every run) this "
            "scenario opts out of, by name",
        },
        "params": {"$ref": "#/$defs/parameters/properties/params"},
        "parametrize": {"$ref": "#/$defs/parameters/properties/parametrize"},
        "steps": {"type": "array", "items": {"$ref": "#/$defs/step"}, "minItems": 1},
        "checks": {"type": "array", "items": {"$ref": "#/$defs/check"}},
    }
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "urn:crawl-bench:scenario",
        "title": "crawl-bench scenario",
        "description": "A bench scenario: machine, patient, firmware, steps and whole-run checks. "
        'Units are in the key names; any value outside params/parametrize may be "${name}". '
        "Generated by python -m bench.scenario.schema from the step and check kinds.",
        "type": "object",
        "additionalProperties": False,
        "required": ["name", "description", "steps"],
        "properties": props,
        "$defs": defs,
    }


def render() -> str:
    return json.dumps(build(), indent=1) + "\n"


def main(argv: list[str] | None = None) -> int:
    from bench.generated import main as generated_main

    return generated_main(
        argv,
        "python -m bench.scenario.schema",
        __doc__,
        lambda: {OUT: render()},
        "the step and check kinds",
    )


if __name__ == "__main__":
    sys.exit(main())
