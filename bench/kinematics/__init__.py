"""Kinematics of the paper's planar upper-limb chain: pure numpy, vectorised over leading axes.

Poses are ``[px, py, phi]`` (m, m, rad) in the chain frame P of ``assets/device.yaml``; joint
angles are ``[shoulder, elbow, wrist]`` in radians.
"""

from bench.kinematics.crawl import crawl, max_amplitude_scale
from bench.kinematics.dh import chain, dh_transform
from bench.kinematics.forward import fk, jacobian, manipulability
from bench.kinematics.inverse import REASONS, IKResult, ik
from bench.kinematics.trajectory import jtraj

__all__ = [
    "REASONS",
    "IKResult",
    "chain",
    "crawl",
    "dh_transform",
    "fk",
    "ik",
    "jacobian",
    "jtraj",
    "manipulability",
    "max_amplitude_scale",
]
