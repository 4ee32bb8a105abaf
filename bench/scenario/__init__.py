"""Scenarios: YAML files that say what to do to the machine and what must hold.

``load_scenario(path)`` gives one typed :class:`Scenario` per parametrisation of a file;
``validate_paths(paths)`` loads every file under some paths and collects one error per bad file;
``run_scenario(scenario)`` runs one and returns its result; ``judge(record, scenario)`` judges a
saved :class:`RunRecord` again. The format is ``bench/schemas/scenario.schema.json``
(``urn:crawl-bench:scenario``), generated from the step kinds (:mod:`bench.scenario.steps`)
and check kinds (:mod:`bench.scenario.oracles`).
"""

from typing import Any

from bench.scenario.errors import (
    ScenarioParamError,
    ScenarioSchemaError,
    ScenarioSemanticError,
    ScenarioYamlError,
    phase_of,
)
from bench.scenario.loader import (
    Validation,
    bus_spec_problem,
    find_scenarios,
    load_scenario,
    validate_paths,
)
from bench.scenario.model import Check, RangeOfMotion, Scenario, Step
from bench.scenario.params import Variant, combination_id, expand
from bench.scenario.parsing import si
from bench.scenario.steps.effort import EffortStep
from bench.scenario.steps.expect import AxisTarget, ExpectStep
from bench.scenario.steps.hmi import HmiStep
from bench.scenario.steps.inject import (
    BusFault,
    BusFaultStep,
    DriveFaultStep,
    EstopStep,
    HeartbeatLossStep,
    InjectStep,
)
from bench.scenario.steps.setup import SetupStep
from bench.scenario.steps.wait import Until, WaitStep

#: names imported on first use (the runner brings the plant and the bus with it)
_LAZY = {
    "run_scenario": ("bench.scenario.runner", "run_scenario"),
    "ScenarioRun": ("bench.scenario.runner", "ScenarioRun"),
    "judge": ("bench.scenario.oracles", "judge"),
    "RunRecord": ("bench.scenario.record", "RunRecord"),
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        return getattr(importlib.import_module(module), attr)
    raise AttributeError(f"module 'bench.scenario' has no attribute '{name}'")


__all__ = [
    "AxisTarget",
    "BusFault",
    "BusFaultStep",
    "Check",
    "DriveFaultStep",
    "EffortStep",
    "EstopStep",
    "ExpectStep",
    "HeartbeatLossStep",
    "HmiStep",
    "InjectStep",
    "RangeOfMotion",
    "RunRecord",
    "Scenario",
    "ScenarioParamError",
    "ScenarioRun",
    "ScenarioSchemaError",
    "ScenarioSemanticError",
    "ScenarioYamlError",
    "SetupStep",
    "Step",
    "Until",
    "Validation",
    "Variant",
    "WaitStep",
    "bus_spec_problem",
    "combination_id",
    "expand",
    "find_scenarios",
    "judge",
    "load_scenario",
    "phase_of",
    "run_scenario",
    "si",
    "validate_paths",
]
