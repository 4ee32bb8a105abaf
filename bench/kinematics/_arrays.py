"""Input checks shared by the kinematics functions: float arrays with a named trailing shape."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def trailing(name: str, value: ArrayLike, *tail: int) -> FloatArray:
    """``value`` as a float64 array whose last axes are ``tail``, else a ValueError naming both."""
    arr = np.asarray(value, dtype=np.float64)
    k = len(tail)
    if arr.ndim < k or arr.shape[arr.ndim - k :] != tail:
        want = ", ".join(("...", *map(str, tail)))
        raise ValueError(f"{name} must have shape ({want}), got {arr.shape}")
    return arr
