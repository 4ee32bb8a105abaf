"""General modified (Craig) Denavit-Hartenberg transforms and their chain product.

Link transform ``T(i-1 -> i) = RotX(alpha) TransX(a) RotZ(theta) TransZ(d)`` (DEVICE.md A.2).
This is the slow, general reference that the closed-form :func:`bench.kinematics.fk` is tested
against.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from bench.device.model import ArmModel
from bench.kinematics._arrays import FloatArray, trailing


def dh_transform(a: ArrayLike, alpha: ArrayLike, d: ArrayLike, theta: ArrayLike) -> FloatArray:
    """Homogeneous transforms (..., 4, 4) of modified-DH rows, broadcasting all four arguments."""
    a_, al, d_, th = np.broadcast_arrays(
        *(np.asarray(v, dtype=np.float64) for v in (a, alpha, d, theta))
    )
    ct, st = np.cos(th), np.sin(th)
    ca, sa = np.cos(al), np.sin(al)
    t = np.zeros((*th.shape, 4, 4))
    t[..., 0, 0] = ct
    t[..., 0, 1] = -st
    t[..., 0, 3] = a_
    t[..., 1, 0] = st * ca
    t[..., 1, 1] = ct * ca
    t[..., 1, 2] = -sa
    t[..., 1, 3] = -d_ * sa
    t[..., 2, 0] = st * sa
    t[..., 2, 1] = ct * sa
    t[..., 2, 2] = ca
    t[..., 2, 3] = d_ * ca
    t[..., 3, 3] = 1.0
    return t


def chain(arm: ArmModel, q: ArrayLike) -> FloatArray:
    """Base-to-handle transform (..., 4, 4): the product of ``arm.dh`` rows at joint angles ``q``.

    Each revolute row takes the next joint angle (plus its ``theta_offset``); a non-revolute row
    is a fixed frame (the handle) and takes none.
    """
    rows = arm.dh
    n = sum(link.revolute for link in rows)
    qa = trailing("q", q, n)
    out = np.broadcast_to(np.eye(4), (*qa.shape[:-1], 4, 4))
    j = 0
    for link in rows:
        theta: FloatArray | float = link.theta_offset
        if link.revolute:
            theta = qa[..., j] + link.theta_offset
            j += 1
        out = out @ dh_transform(link.a, link.alpha, link.d, theta)
    return np.array(out)
