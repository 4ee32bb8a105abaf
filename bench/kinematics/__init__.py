"""Kinematics of the paper's planar upper-limb chain: pure numpy, vectorised over leading axes.

Poses are ``[px, py, phi]`` (m, m, rad) in the chain frame P of ``assets/device.yaml``; joint
angles are ``[shoulder, elbow, wrist]`` in radians.
"""

from bench.kinematics.dh import chain, dh_transform
from bench.kinematics.forward import fk, jacobian, manipulability
from bench.kinematics.inverse import REASONS, IKResult, ik

__all__ = [
    "REASONS",
    "IKResult",
    "chain",
    "dh_transform",
    "fk",
    "ik",
    "jacobian",
    "manipulability",
]
