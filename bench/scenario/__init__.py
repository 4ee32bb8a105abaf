"""Scenarios: YAML files that say what to do to the machine and what must hold.

``load_scenario(path)`` gives one typed :class:`Scenario` per parametrisation of a file;
``validate_paths(paths)`` loads every file under some paths and collects one error per bad file.
The format is ``bench/schemas/scenario.schema.json`` (``urn:crawl-bench:scenario``).
"""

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
    si,
    validate_paths,
)
from bench.scenario.model import (
    AxisTarget,
    BusFault,
    BusFaultStep,
    Check,
    DriveFaultStep,
    EffortStep,
    EstopStep,
    ExpectStep,
    HeartbeatLossStep,
    HmiStep,
    InjectStep,
    RangeOfMotion,
    Scenario,
    SetupStep,
    Step,
    Until,
    WaitStep,
)
from bench.scenario.params import Variant, combination_id, expand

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
    "Scenario",
    "ScenarioParamError",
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
    "load_scenario",
    "phase_of",
    "si",
    "validate_paths",
]
