"""Joint-space quintic trajectory with Robotics Toolbox ``jtraj`` semantics (paper section A.3).

``t`` is either an int number of steps (normalised time 0..1; derivatives per unit normalised
time) or a time vector (normalised by ``max(t)``, so assumed to start at 0; derivatives per
second), as in ``roboticstoolbox.tools.trajectory.jtraj``. The polynomial is written as a blend
of the end points plus Hermite velocity terms, so the first and last samples equal ``q0`` and
``q1`` exactly.
"""

from __future__ import annotations

import numbers

import numpy as np
from numpy.typing import ArrayLike

from bench.kinematics._arrays import FloatArray


def jtraj(
    q0: ArrayLike,
    q1: ArrayLike,
    t: int | ArrayLike,
    qd0: ArrayLike | None = None,
    qd1: ArrayLike | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Quintic from ``q0`` to ``q1`` (n joints): ``(q, qd, qdd)``, each (m, n) for m samples.

    Boundary velocities ``qd0``/``qd1`` default to zero (in the units of ``t``); boundary
    accelerations are always zero.
    """
    a = _joints("q0", q0)
    n = a.shape[0]
    b = _joints("q1", q1, n)
    v0 = np.zeros(n) if qd0 is None else _joints("qd0", qd0, n)
    v1 = np.zeros(n) if qd1 is None else _joints("qd1", qd1, n)
    if isinstance(t, numbers.Integral) and not isinstance(t, bool):
        if t < 2:
            raise ValueError(f"t as a number of steps must be >= 2, got {t}")
        scale = 1.0
        tau = np.linspace(0.0, 1.0, int(t))
    else:
        tv = np.asarray(t, dtype=np.float64)
        if tv.ndim != 1 or tv.size < 2:
            raise ValueError(
                f"t must be an int number of steps or a time vector of shape (m,), m >= 2, "
                f"got shape {tv.shape}"
            )
        scale = float(tv.max())
        if not (np.isfinite(tv).all() and scale > 0.0):
            raise ValueError(f"t must be finite with max(t) > 0, got max {scale}")
        tau = tv / scale
    s = tau[:, None]
    s2 = s * s
    s3 = s2 * s
    s4 = s3 * s
    s5 = s4 * s
    dq = b - a
    u0, u1 = v0 * scale, v1 * scale  # boundary velocities per unit normalised time
    # blend 10s^3 - 15s^4 + 6s^5 and the velocity Hermite terms, each with its two derivatives
    blend = 10 * s3 - 15 * s4 + 6 * s5
    blend_d = 30 * s2 - 60 * s3 + 30 * s4
    blend_dd = 60 * s - 180 * s2 + 120 * s3
    h0 = s - 6 * s3 + 8 * s4 - 3 * s5
    h0_d = 1 - 18 * s2 + 32 * s3 - 15 * s4
    h0_dd = -36 * s + 96 * s2 - 60 * s3
    h1 = -4 * s3 + 7 * s4 - 3 * s5
    h1_d = -12 * s2 + 28 * s3 - 15 * s4
    h1_dd = -24 * s + 84 * s2 - 60 * s3
    q = (1 - blend) * a + blend * b + u0 * h0 + u1 * h1
    qd = (dq * blend_d + u0 * h0_d + u1 * h1_d) / scale
    qdd = (dq * blend_dd + u0 * h0_dd + u1 * h1_dd) / scale**2
    return q, qd, qdd


def _joints(name: str, value: ArrayLike, n: int | None = None) -> FloatArray:
    arr = np.atleast_1d(np.asarray(value, dtype=np.float64))
    want = "(n,)" if n is None else f"({n},)"
    if arr.ndim != 1 or (n is not None and arr.shape[0] != n):
        raise ValueError(f"{name} must have shape {want}, got {np.shape(value)}")
    return arr
