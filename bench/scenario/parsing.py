"""Small helpers the loader and the step and check kinds share to read YAML values."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

_UNIT = {"_deg": ("_rad", math.pi / 180.0), "_mm": ("_m", 1e-3), "_ms": ("_s", 1e-3)}


def si(data: Mapping[str, Any]) -> dict[str, Any]:
    """Edge units to SI: key ``x_deg`` -> ``x_rad``, ``x_mm`` -> ``x_m``, ``x_ms`` -> ``x_s``.

    Numbers, lists and ``{joint: [min, max]}`` tables under such a key are scaled whole.
    """
    out: dict[str, Any] = {}
    for key, value in data.items():
        for suffix, (new, scale) in _UNIT.items():
            if key.endswith(suffix):
                out[key[: -len(suffix)] + new] = _scaled(value, scale)
                break
        else:
            out[key] = value
    return out


def _scaled(value: Any, scale: float) -> Any:
    if isinstance(value, bool):
        return value
    if isinstance(value, int | float):
        return float(value) * scale
    if isinstance(value, list):
        return [_scaled(v, scale) for v in value]
    if isinstance(value, dict):
        return {k: _scaled(v, scale) for k, v in value.items()}
    return value


def enum_value(cls: Any, value: Any) -> Any:
    """``"passive_sync"`` -> ``Mode.PASSIVE_SYNC``; None stays None."""
    return None if value is None else cls[str(value).upper()]


def opt_float(value: Any) -> float | None:
    return None if value is None else float(value)


def non_finite(data: Any, path: tuple[str | int, ...] = ()) -> tuple[str | int, ...] | None:
    """The key path of the first NaN or infinity in ``data`` (None: every number is finite)."""
    if isinstance(data, bool):
        return None
    if isinstance(data, float):
        return None if math.isfinite(data) else path
    if isinstance(data, Mapping):
        for k, v in data.items():
            found = non_finite(v, (*path, k))
            if found is not None:
                return found
    elif isinstance(data, list | tuple):
        for i, v in enumerate(data):
            found = non_finite(v, (*path, i))
            if found is not None:
                return found
    return None
