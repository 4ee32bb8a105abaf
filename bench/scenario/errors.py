"""Scenario errors by phase: the fixture tests assert which phase rejects a broken file.

``yaml``: the text is not one YAML document (or repeats a key); ``schema``: the data breaks
``bench/schemas/scenario.schema.json``; ``params``: a ``${name}`` is undefined or an override
names no parameter; ``semantic``: what a schema cannot say (files exist, ranges inside the
device's, one event per inject step, ...).
"""

from __future__ import annotations

from typing import ClassVar

from bench.errors import ScenarioError


class ScenarioYamlError(ScenarioError):
    phase: ClassVar[str] = "yaml"


class ScenarioSchemaError(ScenarioError):
    phase: ClassVar[str] = "schema"


class ScenarioParamError(ScenarioError):
    phase: ClassVar[str] = "params"


class ScenarioSemanticError(ScenarioError):
    phase: ClassVar[str] = "semantic"


def phase_of(exc: ScenarioError) -> str:
    return str(getattr(exc, "phase", "semantic"))
