"""Plain result data the runner fills in and the report writers read.

Values in a :class:`CheckResult` are in the report's units (deg, mm, ms, %, s), named by
``unit``: reports are an edge of the bench, like the YAML.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
JOINT_NAMES = ("shoulder", "elbow", "wrist")


class Ending(str, enum.Enum):
    """How a scenario run ended."""

    COMPLETED = "completed"  # every step ran; the checks say whether it passed
    INTERRUPTED = "interrupted"  # stopped from outside (Ctrl-C, a runner timeout)
    ERROR = "error"  # the bench itself failed (plant, bus, firmware crash)
    NOT_APPLICABLE = "not_applicable"  # the firmware lacks a feature the scenario needs
    PENDING = "pending"  # not run: listed when the run started, never reached (or killed)


@dataclass(frozen=True)
class CheckResult:
    """One check of one scenario; ``line`` is the scenario line that asked for it."""

    name: str
    value: float | None
    limit: float | None
    unit: str
    passed: bool
    message: str = ""
    line: int | None = None
    #: the requirement ids (``assets/requirements.yaml``) this check verifies
    requirements: tuple[str, ...] = ()
    #: bench time the verdict is about (the worst sample, the first violation), None: the run
    t_s: float | None = None
    #: False: the check had nothing to judge (it did not pass: reports say "not judged")
    judged: bool = True
    #: which patient the check compares against: "entered" (the chain the therapist entered,
    #: which the firmware is told), "true" (the patient in the plant), "" (no patient involved)
    basis: str = ""

    @property
    def verdict(self) -> str:
        """``pass``, ``fail`` or ``not judged``."""
        if not self.judged:
            return "not judged"
        return "pass" if self.passed else "fail"

    def summary(self) -> str:
        """``3.41 deg (limit 3 deg)``, with the message after it when there is one."""
        parts = []
        if self.value is not None:
            lim = "" if self.limit is None else f" (limit {self.limit:.6g} {self.unit})"
            parts.append(f"{self.value:.6g} {self.unit}".rstrip() + lim.replace("  ", " "))
        if self.message:
            parts.append(self.message)
        return "; ".join(parts) or ("passed" if self.passed else "failed")

    def describe(self) -> str:
        """``tracking: 3.41 deg (limit 3 deg)``."""
        return f"{self.name}: {self.summary()}"

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "value": _num(self.value),
            "limit": _num(self.limit),
            "unit": self.unit,
            "passed": self.passed,
            "message": self.message,
            "line": self.line,
            "requirements": list(self.requirements),
            "t_s": _num(self.t_s),
            "verdict": self.verdict,
            "basis": self.basis,
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> CheckResult:
        return cls(
            name=str(d["name"]),
            value=d.get("value"),
            limit=d.get("limit"),
            unit=str(d.get("unit", "")),
            passed=bool(d["passed"]),
            message=str(d.get("message", "")),
            line=d.get("line"),
            requirements=tuple(str(r) for r in d.get("requirements") or ()),
            t_s=d.get("t_s"),
            judged=d.get("verdict", "pass") != "not judged",
            basis=str(d.get("basis") or ""),
        )


@dataclass(frozen=True)
class ScenarioResult:
    """One scenario run: its checks, its figures and how it ended."""

    name: str  # the scenario's full id, e.g. "patient_sweep[patient=male_p95-speed=0.5]"
    checks: tuple[CheckResult, ...] = ()
    sim_time_s: float = 0.0
    wall_time_s: float = 0.0
    frames: int = 0
    bus_load_pct: float | None = None
    seed: int = 0
    ended: Ending = Ending.COMPLETED
    error: str = ""  # what went wrong when ``ended`` is not COMPLETED
    path: str = ""  # the scenario file
    line: int | None = None  # the scenario's ``name:`` line
    description: str = ""
    params: Mapping[str, Any] = field(default_factory=dict)
    #: the stem of the scenario's files in the report directory (``STEM.log``, ``STEM.npz``,
    #: ``STEM_joints.png``); empty: :func:`bench.report.files.file_stem` of the name
    stem: str = ""
    #: False when a report read back gave no verdict (or one its checks contradict)
    verdict_known: bool = True

    @property
    def file_stem(self) -> str:
        from bench.report.files import file_stem

        return self.stem or file_stem(self.name)

    def files(self) -> dict[str, Any]:
        """The scenario's files in the report directory, by what they are."""
        from bench.report.files import LOG_SUFFIX

        st = self.file_stem
        return {"stem": st, "log": st + LOG_SUFFIX, "record": [st + ".npz", st + ".json"]}

    @classmethod
    def of(cls, scenario: Any, **fields: Any) -> ScenarioResult:
        """A result for a :class:`bench.scenario.Scenario`: id, file, line, description,
        parameter values and seed taken from it; ``fields`` give the rest."""
        base: dict[str, Any] = {
            "name": scenario.full_id,
            "path": str(scenario.path),
            "line": scenario.line,
            "description": scenario.description,
            "params": dict(scenario.values),
            "seed": scenario.seed,
        }
        base.update(fields)
        return cls(**base)

    @property
    def passed(self) -> bool:
        return (
            self.verdict_known
            and self.ended is Ending.COMPLETED
            and all(c.passed for c in self.checks)
        )

    @property
    def failed_checks(self) -> tuple[CheckResult, ...]:
        return tuple(c for c in self.checks if not c.passed)

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "passed": self.passed,
            "ended": self.ended.value,
            "error": self.error,
            "path": self.path,
            "line": self.line,
            "description": self.description,
            "params": {k: _jsonable(v) for k, v in self.params.items()},
            "checks": [c.to_dict() for c in self.checks],
            "sim_time_s": _num(self.sim_time_s),
            "wall_time_s": _num(self.wall_time_s),
            "frames": self.frames,
            "bus_load_pct": _num(self.bus_load_pct),
            "seed": self.seed,
            "files": self.files(),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> ScenarioResult:
        """Read back :meth:`to_dict`; an entry whose ``passed`` is missing, not a boolean or
        not what its checks and ending say has no known verdict (it never reads as passed)."""
        files = d.get("files")
        if isinstance(files, Mapping) and isinstance(files.get("stem"), str):
            from bench.report.files import file_stem

            stem = _safe_stem(files["stem"])
            stem = "" if stem == file_stem(str(d["name"])) else stem
        else:  # a report written before the files were mapped: the old slug names
            from bench.report.writer import slug

            stem = slug(str(d["name"]))
        r = cls(
            name=str(d["name"]),
            checks=tuple(CheckResult.from_dict(c) for c in d.get("checks", [])),
            sim_time_s=float(d.get("sim_time_s") or 0.0),
            wall_time_s=float(d.get("wall_time_s") or 0.0),
            frames=int(d.get("frames") or 0),
            bus_load_pct=d.get("bus_load_pct"),
            seed=int(d.get("seed") or 0),
            ended=Ending(d.get("ended", "completed")),
            error=str(d.get("error", "")),
            path=str(d.get("path", "")),
            line=d.get("line"),
            description=str(d.get("description", "")),
            params=dict(d.get("params") or {}),
            stem=stem,
        )
        given = d.get("passed")
        if not isinstance(given, bool) or given != r.passed or "ended" not in d:
            import dataclasses

            r = dataclasses.replace(r, verdict_known=False)
        return r


def _safe_stem(stem: str) -> str:
    """A stem read from a report names a file in the report directory, never a path."""
    if not stem or "/" in stem or "\\" in stem or stem.strip(".") == "":
        raise ValueError(f"bad file stem {stem!r}")
    return stem


@dataclass(frozen=True)
class SideSeries:
    """One side's time series, SI units: joint angles (n, 3) in rad, handle (n, 2) in m.

    ``predicted``: what the kinematics says (IK of the commanded handle pose, or the planned
    joint trajectory); ``measured``: what the plant's physics says the patient's arm did.
    Handle positions are (px, py) in the chain frame P of ``assets/device.yaml``.
    """

    joints_predicted_rad: FloatArray
    joints_measured_rad: FloatArray
    handle_predicted_m: FloatArray | None = None
    handle_measured_m: FloatArray | None = None


@dataclass(frozen=True)
class Timeseries:
    """What the plots of one scenario need: a time axis and a :class:`SideSeries` per side."""

    t_s: FloatArray
    sides: Mapping[str, SideSeries]

    def __post_init__(self) -> None:
        n = len(self.t_s)
        for side, s in self.sides.items():
            for name in ("joints_predicted_rad", "joints_measured_rad"):
                a = getattr(s, name)
                if a.shape != (n, 3):
                    raise ValueError(f"{side}.{name} has shape {a.shape}, expected ({n}, 3)")
            for name in ("handle_predicted_m", "handle_measured_m"):
                a = getattr(s, name)
                if a is not None and (a.ndim != 2 or a.shape[1] != 2):
                    raise ValueError(f"{side}.{name} has shape {a.shape}, expected (m, 2)")


def _num(v: float | None) -> float | None:
    """JSON has no NaN or infinity: those become None."""
    if v is None:
        return None
    f = float(v)
    return f if math.isfinite(f) else None


def _jsonable(v: Any) -> Any:
    if isinstance(v, str | bool | int) or v is None:
        return v
    if isinstance(v, float):
        return _num(v)
    if isinstance(v, list | tuple):
        return [_jsonable(x) for x in v]
    return str(v)
