"""Closed-form forward kinematics of the planar arm (paper eq. 3), its Jacobian and a
singularity measure. Poses are ``[px, py, phi]`` in the chain frame P, phi = q1 + q2 + q3.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from bench.device.model import ArmModel
from bench.kinematics._arrays import FloatArray, trailing


def fk(arm: ArmModel, q: ArrayLike) -> FloatArray:
    """Handle poses (..., 3) ``[px, py, phi]`` for joint angles ``q`` (..., 3)."""
    qa = trailing("q", q, 3)
    q1, q2, q3 = qa[..., 0], qa[..., 1], qa[..., 2]
    a12 = q1 + q2
    phi = a12 + q3
    out = np.empty(qa.shape)
    out[..., 0] = arm.l1 + arm.l2 * np.cos(q1) + arm.l3 * np.cos(a12) + arm.l4 * np.cos(phi)
    out[..., 1] = arm.l2 * np.sin(q1) + arm.l3 * np.sin(a12) + arm.l4 * np.sin(phi)
    out[..., 2] = phi
    return out


def jacobian(arm: ArmModel, q: ArrayLike) -> FloatArray:
    """d[px, py, phi]/dq as (..., 3, 3): row = pose component, column = joint."""
    qa = trailing("q", q, 3)
    q1 = qa[..., 0]
    a12 = q1 + qa[..., 1]
    a123 = a12 + qa[..., 2]
    # tip-ward partial sums: joint j moves every link from j outwards
    s3, c3 = arm.l4 * np.sin(a123), arm.l4 * np.cos(a123)
    s2, c2 = arm.l3 * np.sin(a12) + s3, arm.l3 * np.cos(a12) + c3
    s1, c1 = arm.l2 * np.sin(q1) + s2, arm.l2 * np.cos(q1) + c2
    jac = np.empty((*qa.shape[:-1], 3, 3))
    jac[..., 0, 0], jac[..., 0, 1], jac[..., 0, 2] = -s1, -s2, -s3
    jac[..., 1, 0], jac[..., 1, 1], jac[..., 1, 2] = c1, c2, c3
    jac[..., 2, :] = 1.0
    return jac


def manipulability(arm: ArmModel, q: ArrayLike) -> FloatArray:
    """|det J| (...): zero at a singularity; for this chain it equals l2 l3 |sin q2|."""
    return np.abs(np.linalg.det(jacobian(arm, q)))
